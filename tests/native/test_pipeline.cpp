// native/pipeline: one validity check for every stream, and the one
// camera-alignment policy (the camera is the whole stream's, whatever frames
// are asked for), so the same time gives the same pose at any fps.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/error.h"
#include "ik/ik.h"
#include "motion/motion.h"
#include "pipeline/pipeline.h"
#include "rig/rig.h"

namespace {

std::string rig_path(const std::string& name) {
  const std::string here = __FILE__;
  return here.substr(0, here.rfind("/tests/")) + "/rigs/" + name + ".json";
}

// The rig's rest pose seen by its rest camera, swaying a little: [steps × 100] at 96 Hz.
std::vector<float> swaying_stream(const a2b::rig::Rig& rig, int64_t steps) {
  const a2b::ik::Pose rest = a2b::ik::rest_pose(rig);
  const a2b::ik::Camera camera = a2b::ik::rest_camera(rig);
  std::vector<float> k;
  for (int64_t t = 0; t < steps; ++t)
    for (int i = 0; i < 50; ++i) {
      const a2b::ik::Vec2 p = camera.project(a2b::ik::keypoint(rig, rest, i));
      k.push_back(static_cast<float>(p.x() + 20 * std::sin(t / 30.0 + i)));
      k.push_back(static_cast<float>(p.y() + 10 * std::cos(t / 40.0)));
    }
  return k;
}

a2b::pipeline::KeypointStream stream_of(std::vector<float> k) {
  a2b::pipeline::StreamOptions o;
  o.keypoints = std::move(k);
  return a2b::pipeline::keypoint_stream(o);
}

TEST(Pipeline, TheCameraIsTheWholeStreamsWhateverFramesAreAsked) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("pianist"));
  const a2b::pipeline::KeypointStream stream = stream_of(swaying_stream(rig, 960));
  EXPECT_EQ(stream.steps, 960);
  EXPECT_DOUBLE_EQ(stream.seconds(), 10.0);
  const a2b::motion::FrameRate fps = a2b::motion::frame_rate(24);
  const std::vector<double> grid =
      a2b::motion::frame_times(a2b::motion::frame_count(stream.samples, stream.sample_rate, fps), fps);
  ASSERT_EQ(grid.size(), 240u);
  const std::vector<double> few = {grid[0], grid[100]};  // a host asking for two frames only
  const a2b::pipeline::Frames all = a2b::pipeline::frames_at_times(rig, stream, grid);
  const a2b::pipeline::Frames two = a2b::pipeline::frames_at_times(rig, stream, few);
  EXPECT_EQ(all.camera.scale, two.camera.scale);
  EXPECT_EQ(all.camera.u0, two.camera.u0);
  EXPECT_EQ(all.camera.v0, two.camera.v0);
  const std::vector<a2b::ik::Pose> a = a2b::pipeline::solve(rig, all, true);
  const std::vector<a2b::ik::Pose> b = a2b::pipeline::solve(rig, two, true);
  ASSERT_EQ(a.size(), 240u);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_TRUE(a[0].rot.empty());  // local_only
  for (size_t bone = 0; bone < rig.bones.size(); ++bone)
    EXPECT_EQ(a[100].local[bone].coeffs(), b[1].local[bone].coeffs()) << rig.bones[bone].name;
}

TEST(Pipeline, OneValidityCheckForEveryStream) {
  const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path("violinist"));
  std::vector<float> k = swaying_stream(rig, 50);
  k[10 * 100 + 7] = INFINITY;
  a2b::pipeline::StreamOptions o;
  o.keypoints = k;
  o.keypoints_name = "--keypoints k.npy";
  try {
    a2b::pipeline::keypoint_stream(o);
    ADD_FAILURE() << "an infinite coordinate was accepted";
  } catch (const a2b::InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()), "--keypoints k.npy: step 10 has an infinite coordinate");
  }
  o.keypoints.resize(150);
  EXPECT_THROW(a2b::pipeline::keypoint_stream(o), a2b::InvalidInput);  // not [T, 50, 2]
  // NaN is a missing keypoint (motion.h), not an error: it stays missing.
  k[10 * 100 + 7] = NAN;
  const a2b::pipeline::KeypointStream s = stream_of(k);
  EXPECT_TRUE(std::isnan(s.keypoints[10 * 100 + 7]));
  EXPECT_THROW(a2b::pipeline::frames_at_times(rig, s, {0.0, NAN}), a2b::InvalidInput);
}

// A clip interpolates between keys: q and -q are one rotation, but a key whose
// sign flips from the previous frame's turns the bone the long way round in
// between. Keypoints jumping at random (as an untrained model's do) made the
// violinist's hands flip sign.
TEST(Pipeline, RotationsKeepTheirHemisphereFromFrameToFrame) {
  for (const char* name : {"violinist", "pianist"}) {
    const a2b::rig::Rig rig = a2b::rig::load_rig(rig_path(name));
    std::vector<float> k = swaying_stream(rig, 960);
    uint32_t seed = 1;
    for (float& v : k) {  // up to ±60 px of noise on every coordinate
      seed = seed * 1664525u + 1013904223u;
      v += static_cast<float>((seed >> 8) % 1200) / 10.0f - 60.0f;
    }
    const a2b::pipeline::KeypointStream stream = stream_of(k);
    const a2b::motion::FrameRate fps = a2b::motion::frame_rate(24);
    const std::vector<a2b::ik::Pose> poses = a2b::pipeline::solve(
        rig, a2b::pipeline::frames_at_times(rig, stream, a2b::motion::frame_times(240, fps)), true);
    for (size_t f = 1; f < poses.size(); ++f) {
      for (size_t b = 0; b < rig.bones.size(); ++b)
        ASSERT_GE(poses[f].local[b].dot(poses[f - 1].local[b]), 0.0) << name << " " << rig.bones[b].name << " frame " << f;
      for (size_t p = 0; p < poses[f].props.size(); ++p)
        ASSERT_GE(poses[f].props[p].rotation.dot(poses[f - 1].props[p].rotation), 0.0) << name << " prop " << p;
    }
  }
}

}  // namespace
