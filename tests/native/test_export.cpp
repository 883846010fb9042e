// native/export: a GLB read back with tinygltf (an independent reader) has the
// rig's bones, the mannequin and the props as nodes, one clip named after the
// recording whose keys start at time 0 and end at (frames − 1)/fps, and only
// finite values; a non-finite pose is refused with a message and no file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <tiny_gltf.h>

#include "common/error.h"
#include "export/gltf.h"
#include "ik/ik.h"
#include "rig/rig.h"

namespace {

std::string rig_path(const std::string& name) {
  const std::string here = __FILE__;
  return here.substr(0, here.rfind("/tests/")) + "/rigs/" + name + ".json";
}

a2b::exporter::Clip make_clip(const a2b::rig::Rig& rig, int frames, double fps) {
  a2b::exporter::Clip clip;
  clip.name = "phrase one";
  clip.fps = a2b::motion::frame_rate(fps);
  const a2b::ik::Camera cam = a2b::ik::rest_camera(rig);
  const a2b::ik::Solver solver(rig, cam);
  const a2b::ik::Pose rest = a2b::ik::rest_pose(rig);
  for (int f = 0; f < frames; ++f) {
    std::vector<float> k(100);
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector2d v = cam.project(a2b::ik::keypoint(rig, rest, i));
      k[2 * i] = static_cast<float>(v.x() + 20 * std::sin(0.3 * f + i));
      k[2 * i + 1] = static_cast<float>(v.y() + 10 * std::cos(0.2 * f));
    }
    clip.frames.push_back(solver.solve(k.data()));
  }
  return clip;
}

// Every float of accessor `a`.
std::vector<float> floats(const tinygltf::Model& m, int a) {
  const tinygltf::Accessor& acc = m.accessors[a];
  const tinygltf::BufferView& v = m.bufferViews[acc.bufferView];
  const unsigned char* p = m.buffers[v.buffer].data.data() + v.byteOffset + acc.byteOffset;
  const int comps = tinygltf::GetNumComponentsInType(acc.type);
  std::vector<float> out(acc.count * comps);
  EXPECT_EQ(acc.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  std::memcpy(out.data(), p, out.size() * 4);
  return out;
}

TEST(ExportGlb, RoundTripThroughTinygltf) {
  for (const char* name : {"pianist", "violinist"}) {
    const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path(name));
    const double fps = 29.97;
    const a2b::exporter::Clip clip = make_clip(rig, 25, fps);
    const std::string path = ::testing::TempDir() + "/a2b_export_" + name + ".glb";
    a2b::exporter::write_gltf(path, rig, clip);
    {  // the file, streamed into its temporary, holds exactly the encoded bytes
      std::ifstream in(path, std::ios::binary);
      const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      EXPECT_EQ(file, a2b::exporter::encode_gltf(rig, clip, true)) << name;
    }

    tinygltf::TinyGLTF loader;
    tinygltf::Model m;
    std::string err, warn;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, path)) << err;
    // Nodes: one per bone, the mannequin, one per prop.
    EXPECT_EQ(m.nodes.size(), rig.bones.size() + 1 + rig.props.size()) << name;
    for (size_t b = 0; b < rig.bones.size(); ++b) EXPECT_EQ(m.nodes[b].name, rig.bones[b].name);
    ASSERT_EQ(m.skins.size(), 1u);
    EXPECT_EQ(m.skins[0].joints.size(), rig.bones.size());
    ASSERT_EQ(m.animations.size(), 1u);
    const tinygltf::Animation& a = m.animations[0];
    EXPECT_EQ(a.name, "phrase one");
    const size_t animated_props = std::count_if(rig.props.begin(), rig.props.end(), [](const auto& p) { return p.animated; });
    EXPECT_EQ(a.channels.size(), a2b::exporter::animated_bones(rig).size() + 2 * animated_props);
    double t_min = 1e9, t_max = -1e9;
    size_t values = 0;
    for (const tinygltf::AnimationSampler& s : a.samplers) {
      const std::vector<float> t = floats(m, s.input);
      ASSERT_EQ(t.size(), clip.frames.size());
      t_min = std::min<double>(t_min, t.front());
      t_max = std::max<double>(t_max, t.back());
      for (size_t i = 1; i < t.size(); ++i) EXPECT_GT(t[i], t[i - 1]);
      for (float v : floats(m, s.output)) {
        EXPECT_TRUE(std::isfinite(v));
        ++values;
      }
    }
    EXPECT_EQ(t_min, 0.0);  // the clip starts with the recording
    EXPECT_NEAR(t_max, 24 * 1001.0 / 30000.0, 1e-6);
    std::printf("%s: %zu nodes, clip '%s' %zu channels, %.6f .. %.6f s, %zu finite key values\n", name, m.nodes.size(),
                a.name.c_str(), a.channels.size(), t_min, t_max, values);
    std::remove(path.c_str());
  }
}

// Reduced keys: a clip that holds still has every channel constant; glTF
// wants one channel at least, so the first bone's stays (its two end keys:
// the clip keeps its length), and the report counts what the file holds.
TEST(ExportGlb, ReducedStillClipKeepsOneChannelAndItsLength) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("violinist"));
  a2b::exporter::Clip clip = make_clip(rig, 1, 24);
  clip.frames.assign(30, clip.frames.front());
  a2b::exporter::ClipKeys keys;
  keys.reduce = true;
  a2b::exporter::KeyReport report;
  const std::string bytes = a2b::exporter::encode_gltf(rig, clip, true, keys, &report);
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                          static_cast<unsigned>(bytes.size())))
      << err;
  const tinygltf::Animation& a = m.animations.at(0);
  ASSERT_EQ(a.channels.size(), 1u);
  EXPECT_EQ(a.channels[0].target_node, a2b::exporter::animated_bones(rig).front());
  EXPECT_EQ(a.samplers[0].interpolation, "CUBICSPLINE");
  const std::vector<float> t = floats(m, a.samplers[0].input);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_NEAR(t.back(), 29 / 24.0, 1e-6);
  EXPECT_EQ(report.channels_after, 1);
  EXPECT_EQ(report.keys_after, 2 * 4);
  const size_t animated_props = std::count_if(rig.props.begin(), rig.props.end(), [](const auto& p) { return p.animated; });
  EXPECT_EQ(report.channels_before, static_cast<int>(a2b::exporter::animated_bones(rig).size() + 2 * animated_props));
  EXPECT_LT(report.max_degrees, 1e-9);
}

TEST(ExportGlb, NonFiniteInputIsRefusedWithNoFile) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("violinist"));
  const std::string dir = ::testing::TempDir() + "/a2b_export_nan";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/bad.glb";
  for (int what = 0; what < 2; ++what) {
    a2b::exporter::Clip clip = make_clip(rig, 5, 24);
    if (what == 0)
      clip.frames[3].local[rig.bone("forearm.L")].x() = NAN;
    else
      clip.frames[2].props[rig.prop("bow")].location.y() = INFINITY;
    try {
      a2b::exporter::write_gltf(path, rig, clip);
      ADD_FAILURE() << "no error";
    } catch (const a2b::Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(what == 0 ? "frame 3: bone 'forearm.L'" : "frame 2: prop 'bow'"), std::string::npos) << msg;
      EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
      EXPECT_NE(msg.find("nothing was written"), std::string::npos) << msg;
    }
    EXPECT_TRUE(std::filesystem::is_empty(dir)) << "a file was left behind";
  }
  EXPECT_THROW(a2b::exporter::write_gltf(dir + "/x.fbx", rig, make_clip(rig, 2, 24)), a2b::InvalidInput);
  std::filesystem::remove_all(dir);
}

}  // namespace
