// The bake chain (see bake.h): the pipeline, then the glTF file.
#include "pipeline/bake.h"

#include <chrono>
#include <filesystem>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/npy.h"
#include "common/utf8.h"
#include "motion/motion.h"
#include "pipeline/pipeline.h"

namespace a2b {

BakeResult bake(const BakeOptions& o, const std::function<void(double, const char*)>& progress) {
  using clock = std::chrono::steady_clock;
  BakeResult r;
  // Each report starts a stage; the one before ends there and is timed.
  auto tick = clock::now();
  const char* current = nullptr;
  auto report = [&](double f, const char* name) {
    const auto now = clock::now();
    if (current) r.stages.push_back({current, std::chrono::duration<double>(now - tick).count()});
    current = name, tick = now;
    if (progress) progress(f, name);
  };

  const motion::FrameRate fps = motion::frame_rate(o.fps);
  // Everything that can be refused cheaply is checked before the audio is decoded.
  const rig::Rig rig = rig::load_rig(o.rig);
  if (!o.output.empty()) {
    const std::string ext = std::filesystem::path(o.output).extension().string();
    if (ext != ".glb" && ext != ".gltf") throw InvalidInput("-o " + o.output + ": the output must end in .glb or .gltf");
    check_output_path(o.output);
  }
  if (!o.keypoints_out.empty()) check_output_path(o.keypoints_out);
  pipeline::StreamOptions so;
  so.audio = o.audio;
  so.model = o.model;
  so.smoothing_hz = o.smoothing_hz;
  so.threads = o.threads;
  so.plan_bow = o.bow_from_sound && rig.instrument == "violin";
  if (!o.keypoints_in.empty()) {
    NpyArray a = read_npy(o.keypoints_in);
    if (a.shape.size() != 3 || a.shape[1] != 50 || a.shape[2] != 2)
      throw InvalidInput("--keypoints " + o.keypoints_in + ": expected shape [T, 50, 2]");
    if (a.shape[0] == 0)  // (an empty stream would read as none given, and the bake look for a model)
      throw InvalidInput("--keypoints " + o.keypoints_in + ": holds 0 steps; it must cover the recording at 96 Hz");
    so.keypoints = std::move(a.data);
    so.keypoints_name = "--keypoints " + o.keypoints_in;
  }

  pipeline::KeypointStream stream = pipeline::keypoint_stream(so, report);
  if (!o.keypoints_out.empty())
    write_npy(o.keypoints_out, stream.keypoints.data(), {static_cast<size_t>(stream.steps), 50, 2});
  r.clip = valid_utf8(std::filesystem::path(o.audio).stem().string());  // glTF names are UTF-8
  r.warnings = stream.warnings;
  r.steps = stream.steps;
  r.audio_seconds = stream.seconds();

  report(0.5, "resample");
  r.frames = motion::frame_count(stream.samples, stream.sample_rate, fps);
  if (r.frames < 1) throw InvalidInput(o.audio + ": shorter than one frame at " + std::to_string(o.fps) + " fps");
  r.clip_seconds = fps.time(r.frames - 1);
  const pipeline::Frames frames = pipeline::frames_at_times(rig, stream, motion::frame_times(r.frames, fps));
  std::vector<float>().swap(stream.keypoints);  // 415 MB for 3 hours; the IK reads the frames

  report(0.55, "ik");
  r.animation.name = r.clip;
  r.animation.fps = fps;
  r.animation.frames = pipeline::solve(rig, frames, /*local_only=*/true, [&](double f, const char*) {
    if (progress) progress(0.55 + 0.4 * f, "ik");
  });

  if (!o.output.empty()) {
    report(0.95, "export");
    exporter::write_gltf(o.output, rig, r.animation, o.keys, &r.keys);
  }
  report(1.0, "done");  // ends the last stage
  return r;
}

}  // namespace a2b
