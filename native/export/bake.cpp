// The bake chain (see bake.h).
#include "export/bake.h"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "audio/audio.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/npy.h"
#include "features/mfcc.h"
#include "ik/ik.h"
#include "model/model.h"
#include "motion/motion.h"

namespace a2b {

BakeResult bake(const BakeOptions& o, const std::function<void(double, const char*)>& progress) {
  using clock = std::chrono::steady_clock;
  BakeResult r;
  auto tick = clock::now();
  auto stage = [&](const char* name) {
    const auto now = clock::now();
    r.stages.push_back({name, std::chrono::duration<double>(now - tick).count()});
    tick = now;
  };
  auto report = [&](double f, const char* s) {
    if (progress) progress(f, s);
  };

  const motion::FrameRate fps = motion::frame_rate(o.fps);
  // Everything that can be refused cheaply is checked before the audio is decoded.
  const rig::Rig rig = rig::load_rig(o.rig);
  // Built in place: a Model is not to be copied after prepare() (its packed
  // operands belong to it).
  const Model model = o.keypoints_in.empty() ? load_model(o.model) : Model{};
  if (!o.output.empty()) {
    const std::string ext = std::filesystem::path(o.output).extension().string();
    if (ext != ".glb" && ext != ".gltf") throw InvalidInput("-o " + o.output + ": the output must end in .glb or .gltf");
    check_output_path(o.output);
  }
  if (!o.keypoints_out.empty()) check_output_path(o.keypoints_out);
  tick = clock::now();

  report(0.0, "decode");
  std::vector<float> k;
  const Mfcc mfcc;
  {
    // The samples (600 MB for an hour) are released as soon as the features
    // or the steps count are known, so that the stages after reuse their memory.
    Audio audio = load_audio(o.audio);
    const int64_t num_samples = static_cast<int64_t>(audio.samples.size());
    r.audio_seconds = double(num_samples) / audio.sample_rate;
    r.clip = std::filesystem::path(o.audio).stem().string();
    r.warnings = audio.warnings;
    stage("decode");

    if (o.keypoints_in.empty()) {
      report(0.05, "features");
      std::vector<float> features;
      try {
        features = mfcc.compute(audio.samples.data(), num_samples, o.threads);
      } catch (const InvalidInput& e) {
        throw InvalidInput(o.audio + ": " + e.what());
      }
      std::vector<float>().swap(audio.samples);
      r.steps = static_cast<int64_t>(features.size()) / mfcc.dim();
      stage("features");
      report(0.15, "model");
      InferenceOptions io;
      io.threads = o.threads;
      k = model.predict(features.data(), r.steps, io);
      stage("model");
    } else {
      std::vector<float>().swap(audio.samples);
      const NpyArray a = read_npy(o.keypoints_in);
      if (a.shape.size() != 3 || a.shape[1] != 50 || a.shape[2] != 2)
        throw InvalidInput("--keypoints " + o.keypoints_in + ": expected shape [T, 50, 2]");
      r.steps = static_cast<int64_t>(a.shape[0]);
      const int64_t expected = mfcc.num_frames(num_samples);
      if (std::llabs(r.steps - expected) > 1)
        throw InvalidInput("--keypoints " + o.keypoints_in + ": " + std::to_string(r.steps) + " steps, but " +
                           o.audio + " lasts " + std::to_string(expected) + " steps at 96 Hz");
      k = a.data;
      stage("keypoints");
    }
  }
  if (r.steps < 1) throw InvalidInput(o.audio + ": too short to bake (no 96 Hz step)");
  for (size_t i = 0; i < k.size(); ++i)
    if (std::isinf(k[i]))
      throw InvalidInput("keypoint stream: step " + std::to_string(i / 100) + " has an infinite coordinate");

  report(0.5, "smoothing");
  motion::SmoothingOptions so;
  so.cutoff_hz = o.smoothing_hz;
  motion::smooth(k, r.steps, 100, so);
  if (!o.keypoints_out.empty())
    write_npy(o.keypoints_out, k.data(), {static_cast<size_t>(r.steps), 50, 2});
  stage("smoothing");

  const std::vector<float> frames = motion::resample(k, r.steps, 100, fps);
  std::vector<float>().swap(k);  // 415 MB for 3 hours; the IK reads the frames
  r.frames = motion::frame_count(r.steps, fps);
  r.clip_seconds = fps.time(r.frames - 1);
  stage("resample");

  report(0.55, "ik");
  const ik::Camera camera = ik::align_camera(rig, frames.data(), r.frames);
  const ik::Solver solver(rig, camera);
  r.animation.name = r.clip;
  r.animation.fps = fps;
  r.animation.frames.reserve(static_cast<size_t>(r.frames));
  ik::Pose previous;  // the last frame whole, for the solver's continuity
  for (int64_t f = 0; f < r.frames; ++f) {
    ik::Pose pose = solver.solve(frames.data() + f * 100, f ? &previous : nullptr);
    // The clip keeps what the export reads, the local rotations and the
    // props: the armature-space rotations and heads are 60 % of a pose
    // (0.7 GB of a 3-hour clip).
    previous.local = pose.local, previous.rot.swap(pose.rot), previous.head.swap(pose.head);
    std::vector<rig::Quat>().swap(pose.rot);
    std::vector<rig::Vec3>().swap(pose.head);
    r.animation.frames.push_back(std::move(pose));
    if (progress && (f & 255) == 0) report(0.55 + 0.4 * double(f) / double(r.frames), "ik");
  }
  stage("ik");

  if (!o.output.empty()) {
    report(0.95, "export");
    exporter::write_gltf(o.output, rig, r.animation);
    stage("export");
  }
  report(1.0, "done");
  return r;
}

}  // namespace a2b
