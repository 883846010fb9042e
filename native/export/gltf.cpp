// glTF export (see gltf.h).
#include "export/gltf.h"

#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <sstream>

#include <tiny_gltf.h>

#include "common/atomic_file.h"
#include "common/error.h"
#include "export/conversion.h"
#include "export/keys.h"
#include "export/mesh.h"

namespace a2b::exporter {
namespace {

using rig::Quat;
using rig::Vec3;

struct Builder {
  tinygltf::Model model;
  std::vector<unsigned char>& data() { return model.buffers[0].data; }

  Builder() {
    model.asset.version = "2.0";
    model.asset.generator = "a2b";
    model.buffers.emplace_back();
  }
  int view(const void* bytes, size_t n, int target) {
    auto& d = data();
    while (d.size() % 4) d.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = d.size();
    v.byteLength = n;
    v.target = target;
    d.insert(d.end(), static_cast<const unsigned char*>(bytes), static_cast<const unsigned char*>(bytes) + n);
    model.bufferViews.push_back(v);
    return static_cast<int>(model.bufferViews.size() - 1);
  }
  int accessor(const void* bytes, size_t count, int component, int type, size_t elem_bytes, int target,
               bool minmax = false, const float* values = nullptr, int comps = 0) {
    tinygltf::Accessor a;
    a.bufferView = view(bytes, count * elem_bytes, target);
    a.byteOffset = 0;
    a.componentType = component;
    a.count = count;
    a.type = type;
    if (minmax) {
      a.minValues.assign(comps, 1e300);
      a.maxValues.assign(comps, -1e300);
      for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < comps; ++c) {
          a.minValues[c] = std::min<double>(a.minValues[c], values[i * comps + c]);
          a.maxValues[c] = std::max<double>(a.maxValues[c], values[i * comps + c]);
        }
    }
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size() - 1);
  }
  int floats(const std::vector<float>& v, int type, int comps, int target, bool minmax) {
    return accessor(v.data(), v.size() / comps, TINYGLTF_COMPONENT_TYPE_FLOAT, type, 4 * comps, target, minmax,
                    v.data(), comps);
  }
  int material(const std::string& name) {
    for (size_t i = 0; i < model.materials.size(); ++i)
      if (model.materials[i].name == name) return static_cast<int>(i);
    static const std::map<std::string, std::array<double, 4>> colours = {
        {"mannequin", {0.72, 0.70, 0.68, 1}}, {"piano_black", {0.03, 0.03, 0.035, 1}},
        {"key_white", {0.92, 0.91, 0.88, 1}}, {"key_black", {0.02, 0.02, 0.02, 1}},
        {"bench", {0.20, 0.12, 0.07, 1}},     {"violin", {0.55, 0.24, 0.07, 1}},
        {"violin_dark", {0.10, 0.05, 0.03, 1}}, {"bow", {0.30, 0.14, 0.05, 1}},
        {"bow_hair", {0.90, 0.88, 0.82, 1}}};
    tinygltf::Material m;
    m.name = name;
    auto it = colours.find(name);
    const auto c = it == colours.end() ? std::array<double, 4>{0.6, 0.6, 0.6, 1} : it->second;
    m.pbrMetallicRoughness.baseColorFactor = {c[0], c[1], c[2], c[3]};
    m.pbrMetallicRoughness.metallicFactor = 0.0;
    m.pbrMetallicRoughness.roughnessFactor = name.rfind("key", 0) == 0 || name == "piano_black" ? 0.35 : 0.7;
    model.materials.push_back(m);
    return static_cast<int>(model.materials.size() - 1);
  }
  // One mesh with a primitive per material; `convert` maps Blender → glTF axes.
  int mesh(const std::string& name, std::map<std::string, MeshData>& parts, bool convert, bool skinned) {
    tinygltf::Mesh mesh;
    mesh.name = name;
    for (auto& [mat, m] : parts) {
      if (m.idx.empty()) continue;
      if (convert)
        for (size_t i = 0; i < m.pos.size(); i += 3) {
          const Vec3 p = to_gltf(Vec3(m.pos[i], m.pos[i + 1], m.pos[i + 2]));
          const Vec3 n = to_gltf(Vec3(m.nrm[i], m.nrm[i + 1], m.nrm[i + 2]));
          for (int c = 0; c < 3; ++c) m.pos[i + c] = static_cast<float>(p[c]), m.nrm[i + c] = static_cast<float>(n[c]);
        }
      tinygltf::Primitive prim;
      prim.mode = TINYGLTF_MODE_TRIANGLES;
      prim.material = material(mat);
      prim.attributes["POSITION"] = floats(m.pos, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
      prim.attributes["NORMAL"] = floats(m.nrm, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
      if (skinned) {
        const size_t n = m.joints.size();
        std::vector<uint8_t> j(4 * n, 0);
        std::vector<float> w(4 * n, 0.0f);
        for (size_t i = 0; i < n; ++i) j[4 * i] = m.joints[i], w[4 * i] = 1.0f;
        prim.attributes["JOINTS_0"] = accessor(j.data(), n, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4,
                                               4, TINYGLTF_TARGET_ARRAY_BUFFER);
        prim.attributes["WEIGHTS_0"] = floats(w, TINYGLTF_TYPE_VEC4, 4, TINYGLTF_TARGET_ARRAY_BUFFER, false);
      }
      prim.indices = accessor(m.idx.data(), m.idx.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                              4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      mesh.primitives.push_back(prim);
    }
    model.meshes.push_back(mesh);
    return static_cast<int>(model.meshes.size() - 1);
  }
};

void check_finite(const Clip& clip, const rig::Rig& rig) {
  auto bad = [](double v) { return !std::isfinite(v); };
  for (size_t f = 0; f < clip.frames.size(); ++f) {
    const ik::Pose& p = clip.frames[f];
    if (p.local.size() != rig.bones.size() || p.props.size() != rig.props.size())
      throw Error("bake frame " + std::to_string(f) + " does not match rig " + rig.path);
    for (size_t b = 0; b < p.local.size(); ++b) {
      const Quat& q = p.local[b];
      if (bad(q.w()) || bad(q.x()) || bad(q.y()) || bad(q.z()))
        throw Error("frame " + std::to_string(f) + ": bone '" + rig.bones[b].name +
                    "' has a non-finite rotation; nothing was written");
    }
    for (size_t i = 0; i < p.props.size(); ++i) {
      const ik::PropPose& pp = p.props[i];
      if (bad(pp.location.x()) || bad(pp.location.y()) || bad(pp.location.z()) || bad(pp.rotation.w()) ||
          bad(pp.rotation.x()) || bad(pp.rotation.y()) || bad(pp.rotation.z()))
        throw Error("frame " + std::to_string(f) + ": prop '" + rig.props[i].name +
                    "' has a non-finite transform; nothing was written");
    }
  }
}

void set_trs(tinygltf::Node& n, const Vec3& t, const Quat& q) {
  n.translation = {t.x(), t.y(), t.z()};
  const Quat u = q.normalized();
  n.rotation = {u.x(), u.y(), u.z(), u.w()};
}

}  // namespace

std::vector<int> animated_bones(const rig::Rig& rig) {
  std::vector<int> out;
  for (const std::string& name : rig::required_bones()) out.push_back(rig.bone(name));
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

// Hands tinygltf's output straight to the temporary file, so the bytes of a
// long clip are not held twice more (a string stream and its copy: 0.4 GB
// for 3 hours). AtomicFile's errors propagate through the stream (badbit).
class AtomicFileBuffer : public std::streambuf {
 public:
  explicit AtomicFileBuffer(AtomicFile& file) : file_(file) {}

 protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    file_.write(s, static_cast<size_t>(n));
    return n;
  }
  int_type overflow(int_type c) override {
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      const char ch = traits_type::to_char_type(c);
      file_.write(&ch, 1);
    }
    return traits_type::not_eof(c);
  }

 private:
  AtomicFile& file_;
};

void encode_gltf_to(const rig::Rig& rig, const Clip& clip, bool binary, const ClipKeys& keys, KeyReport& report,
                    std::ostream& out);

}  // namespace

std::string encode_gltf(const rig::Rig& rig, const Clip& clip, bool binary, const ClipKeys& keys, KeyReport* report) {
  std::ostringstream out;
  KeyReport counts;
  encode_gltf_to(rig, clip, binary, keys, report ? *report : counts, out);
  return out.str();
}

namespace {

void encode_gltf_to(const rig::Rig& rig, const Clip& clip, bool binary, const ClipKeys& keys, KeyReport& report,
                    std::ostream& out) {
  report = KeyReport{};
  if (clip.frames.empty()) throw InvalidInput("nothing to export: the clip has no frames");
  check_finite(clip, rig);
  if (rig.bones.size() > 255) throw RigError(rig.path + ": more than 255 bones cannot be skinned with 8-bit joints");
  Builder g;
  // The keys dominate the buffer: reserve them once (no regrowth of ~10 MB per
  // 10 minutes of clip), with room for the meshes.
  {
    size_t animated = 0;
    for (const rig::Prop& p : rig.props) animated += p.animated;
    g.data().reserve(clip.frames.size() * (4 + 16 * animated_bones(rig).size() + 28 * animated) + (8u << 20));
  }
  const size_t nb = rig.bones.size();
  const Quat C = to_gltf_basis();

  // Bones: node i = bone i. The first frame's pose is the node's static pose.
  const ik::Pose& first = clip.frames.front();
  std::vector<int> roots;
  for (size_t b = 0; b < nb; ++b) {
    const rig::Bone& bone = rig.bones[b];
    tinygltf::Node n;
    n.name = bone.name;
    const Quat r = (bone.local_rest * first.local[b]).normalized();
    if (bone.parent < 0) {
      set_trs(n, to_gltf(bone.local_head), (C * r).normalized());
      roots.push_back(static_cast<int>(b));
    } else {
      set_trs(n, bone.local_head, r);
      g.model.nodes[bone.parent].children.push_back(static_cast<int>(b));
    }
    g.model.nodes.push_back(n);
  }

  // The mannequin: skinned rigidly, shape by shape.
  std::map<std::string, MeshData> body;
  for (const rig::Shape& s : rig.mesh) add_shape(body, rig, s, s.bone);
  const int body_mesh = g.mesh("mannequin", body, true, true);
  std::vector<float> ibm(16 * nb);
  for (size_t b = 0; b < nb; ++b) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = (C * rig.bones[b].rest).toRotationMatrix();
    m.topRightCorner<3, 1>() = to_gltf(rig.bones[b].head);
    const Eigen::Matrix4d inv = m.inverse();
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) ibm[16 * b + 4 * c + r] = static_cast<float>(std::fabs(inv(r, c)) < 1e-12 ? 0.0 : inv(r, c));
  }
  tinygltf::Skin skin;
  skin.name = rig.name;
  skin.inverseBindMatrices = g.floats(ibm, TINYGLTF_TYPE_MAT4, 16, 0, false);
  g.model.bufferViews.back().target = 0;
  for (size_t b = 0; b < nb; ++b) skin.joints.push_back(static_cast<int>(b));
  skin.skeleton = roots.front();
  g.model.skins.push_back(skin);
  tinygltf::Node body_node;
  body_node.name = "mannequin";
  body_node.mesh = body_mesh;
  body_node.skin = 0;
  g.model.nodes.push_back(body_node);
  std::vector<int> scene_nodes = roots;
  scene_nodes.push_back(static_cast<int>(g.model.nodes.size() - 1));

  // Props.
  std::vector<int> prop_node(rig.props.size(), -1);
  for (size_t i = 0; i < rig.props.size(); ++i) {
    const rig::Prop& p = rig.props[i];
    std::map<std::string, MeshData> parts;
    for (const rig::Shape& s : p.shapes) add_shape(parts, rig, s, 0);
    tinygltf::Node n;
    n.name = p.name;
    n.mesh = g.mesh(p.name, parts, !p.animated, false);
    if (p.animated) set_trs(n, to_gltf(first.props[i].location), to_gltf(first.props[i].rotation));
    g.model.nodes.push_back(n);
    prop_node[i] = static_cast<int>(g.model.nodes.size() - 1);
    scene_nodes.push_back(prop_node[i]);
  }

  // The clip: each channel keyed as `keys` asks; channels keyed on the same
  // frames share their times.
  const size_t F = clip.frames.size();
  tinygltf::Animation anim;
  anim.name = clip.name;
  std::map<std::vector<int64_t>, int> times_of;
  auto input = [&](const std::vector<int64_t>& frames) {
    auto [it, added] = times_of.emplace(frames, -1);
    if (!added) return it->second;
    std::vector<float> times(frames.size());
    for (size_t j = 0; j < frames.size(); ++j) times[j] = static_cast<float>(clip.fps.time(frames[j]));
    it->second = g.floats(times, TINYGLTF_TYPE_SCALAR, 1, 0, true);
    g.model.bufferViews.back().target = 0;
    return it->second;
  };
  auto channel = [&](int node, const char* path, const std::vector<double>& values, int type, int comps,
                     const ClipKeys& how, KeyReport& counts) {
    const bool rotation = comps == 4;
    const ChannelKeys k = key_channel(values, static_cast<int64_t>(F), comps, rotation, clip.fps, how, counts);
    if (k.dropped) return;
    tinygltf::AnimationSampler s;
    s.input = input(k.frames);
    s.output = g.floats(k.output, type, comps, 0, false);
    g.model.bufferViews.back().target = 0;
    s.interpolation = k.interpolation;
    anim.samplers.push_back(s);
    tinygltf::AnimationChannel c;
    c.sampler = static_cast<int>(anim.samplers.size() - 1);
    c.target_node = node;
    c.target_path = path;
    anim.channels.push_back(c);
  };
  auto push_quat = [](std::vector<double>& out, Quat q) {
    q.normalize();
    // Keep consecutive keys in the same hemisphere for interpolation (in the
    // float32 the file holds, as before keys were reduced).
    if (out.size() >= 4) {
      const size_t n = out.size();
      const double dot = float(out[n - 4]) * q.x() + float(out[n - 3]) * q.y() + float(out[n - 2]) * q.z() +
                         float(out[n - 1]) * q.w();
      if (dot < 0) q.coeffs() = -q.coeffs();
    }
    out.insert(out.end(), {q.x(), q.y(), q.z(), q.w()});
  };
  const int first_bone = animated_bones(rig).front();
  std::vector<double> first_rotation;  // kept for a clip whose every channel is constant
  for (int b : animated_bones(rig)) {
    std::vector<double> rot;
    rot.reserve(4 * F);
    const rig::Bone& bone = rig.bones[b];
    for (const ik::Pose& p : clip.frames) {
      const Quat r = bone.local_rest * p.local[b];
      push_quat(rot, bone.parent < 0 ? C * r : r);
    }
    channel(b, "rotation", rot, TINYGLTF_TYPE_VEC4, 4, keys, report);
    if (b == first_bone) first_rotation = std::move(rot);
  }
  for (size_t i = 0; i < rig.props.size(); ++i) {
    if (!rig.props[i].animated) continue;
    std::vector<double> loc, rot;
    loc.reserve(3 * F);
    rot.reserve(4 * F);
    for (const ik::Pose& p : clip.frames) {
      const Vec3 t = to_gltf(p.props[i].location);
      loc.insert(loc.end(), {t.x(), t.y(), t.z()});
      push_quat(rot, to_gltf(p.props[i].rotation));
    }
    channel(prop_node[i], "translation", loc, TINYGLTF_TYPE_VEC3, 3, keys, report);
    channel(prop_node[i], "rotation", rot, TINYGLTF_TYPE_VEC4, 4, keys, report);
  }
  if (anim.channels.empty()) {  // every channel is constant: glTF wants one, so the first bone's stays
    ClipKeys kept = keys;
    kept.reduction.drop_constant = false;
    KeyReport counts;
    channel(first_bone, "rotation", first_rotation, TINYGLTF_TYPE_VEC4, 4, kept, counts);
    report.keys_after += counts.keys_after, report.channels_after += counts.channels_after;
  }
  g.model.animations.push_back(anim);

  tinygltf::Scene scene;
  scene.name = rig.name;
  scene.nodes = scene_nodes;
  g.model.scenes.push_back(scene);
  g.model.defaultScene = 0;
  g.model.buffers[0].data.resize((g.model.buffers[0].data.size() + 3) / 4 * 4, 0);

  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&g.model, out, false, binary) || !out)
    throw Error("tinygltf could not encode the glTF");
}

}  // namespace

void write_gltf(const std::string& path, const rig::Rig& rig, const Clip& clip, const ClipKeys& keys,
                KeyReport* report) {
  auto ends = [&](const char* s) {
    const size_t n = std::strlen(s);
    return path.size() >= n && path.compare(path.size() - n, n, s) == 0;
  };
  bool binary;
  if (ends(".glb") || ends(".GLB"))
    binary = true;
  else if (ends(".gltf") || ends(".GLTF"))
    binary = false;
  else
    throw InvalidInput("-o " + path + ": the output must end in .glb or .gltf");
  AtomicFile file(path);
  AtomicFileBuffer buffer(file);
  std::ostream out(&buffer);
  out.exceptions(std::ios::badbit);
  KeyReport counts;
  encode_gltf_to(rig, clip, binary, keys, report ? *report : counts, out);
  file.commit();
}

}  // namespace a2b::exporter
