// The main job, once (see pipeline.h).
#include "pipeline/pipeline.h"

#include <cmath>

#include "common/error.h"
#include "features/mfcc.h"
#include "motion/bowing.h"
#include "motion/motion.h"

namespace a2b::pipeline {

Features compute_features(const features::FeatureSpec& spec, const std::vector<float>& samples, int threads,
                          const std::string& source) {
  Features f;
  try {
    f.values = features::compute(spec, samples.data(), static_cast<int64_t>(samples.size()), threads);
  } catch (const InvalidInput& e) {
    throw InvalidInput(source + ": " + e.what());
  }
  f.dim = spec.dim();
  f.steps = static_cast<int64_t>(f.values.size()) / f.dim;
  return f;
}

namespace {

void report(const Progress& progress, double fraction, const char* stage) {
  if (progress) progress(fraction, stage);
}

// The decoded recording's length and warnings, kept in the stream.
Audio decode(const std::string& path, KeypointStream& stream, const Progress& progress) {
  report(progress, 0.0, "decode");
  Audio audio = load_audio(path);
  stream.samples = audio.info.frames;
  stream.sample_rate = audio.info.sample_rate;
  stream.warnings = audio.warnings;
  return audio;
}

// The 96 Hz steps a recording of `samples` (mono, 44.1 kHz) gives.
int64_t steps_of(const std::vector<float>& samples) { return Mfcc().num_frames(static_cast<int64_t>(samples.size())); }

// The bow planned from the recording's onset strength and loudness: the
// semitone set's last two columns, of the model's own features when it hears
// that set, else of the violin's.
std::vector<float> planned_bow(const Features* semitone, const std::vector<float>& samples, int threads,
                               const std::string& source) {
  Features own;
  if (!semitone) {
    own = compute_features(features::named("semitone", "violin"), samples, threads, source);
    semitone = &own;
  }
  const float* rows = semitone->values.data();
  const int d = semitone->dim;
  const double rate = SemitoneOptions().frame_rate;
  const auto strokes = motion::strokes_from_sound(rows + d - 2, rows + d - 1, semitone->steps, d, rate);
  return motion::bow_positions(strokes, semitone->steps, rate);
}

KeypointStream predict_decoded(const Model& model, Audio&& audio, KeypointStream stream, const std::string& source,
                               int threads, bool plan_bow, const Progress& progress) {
  report(progress, 0.05, "features");
  Features features = compute_features(model.features, audio.samples, threads, source);
  if (plan_bow)
    stream.bow = planned_bow(model.features.ends_with_semitone() ? &features : nullptr, audio.samples,
                             threads, source);
  // The samples (600 MB for an hour) are released as soon as the features are
  // known, so that the stages after reuse their memory.
  std::vector<float>().swap(audio.samples);
  report(progress, 0.15, "model");
  InferenceOptions io;
  io.threads = threads;
  stream.steps = features.steps;
  stream.keypoints = model.predict(features.values.data(), features.steps, io);
  return stream;
}

}  // namespace

KeypointStream predict(const Model& model, const std::string& audio, int threads, const Progress& progress) {
  KeypointStream stream;
  Audio decoded = decode(audio, stream, progress);
  return predict_decoded(model, std::move(decoded), std::move(stream), audio, threads, /*plan_bow=*/false, progress);
}

KeypointStream keypoint_stream(const StreamOptions& o, const Progress& progress) {
  KeypointStream stream;
  const bool given = !o.keypoints.empty();
  if (given && o.keypoints.size() % 100 != 0) throw InvalidInput(o.keypoints_name + ": expected [T, 50, 2] values");
  if (!given) {
    // Built in place: a Model is not to be copied after prepare() (its packed
    // operands belong to it); refused before the audio is decoded.
    const Model model = load_model(o.model);
    Audio audio = decode(o.audio, stream, progress);
    stream = predict_decoded(model, std::move(audio), std::move(stream), o.audio, o.threads, o.plan_bow, progress);
  } else {
    stream.keypoints = o.keypoints;
    stream.steps = static_cast<int64_t>(o.keypoints.size() / 100);
    stream.samples = stream.steps, stream.sample_rate = 96;  // the stream's own length
    if (!o.audio.empty()) {
      Audio audio = decode(o.audio, stream, progress);
      const int64_t expected = steps_of(audio.samples);
      if (std::llabs(stream.steps - expected) > 1)
        throw InvalidInput(o.keypoints_name + ": " + std::to_string(stream.steps) + " steps, but " + o.audio +
                           " lasts " + std::to_string(expected) + " steps at 96 Hz");
      if (o.plan_bow) stream.bow = planned_bow(nullptr, audio.samples, o.threads, o.audio);
    }
    report(progress, 0.15, "keypoints");
  }
  const std::string& source = o.audio.empty() ? o.keypoints_name : o.audio;
  if (stream.steps < 1) throw InvalidInput(source + ": too short to bake (no 96 Hz step)");
  for (size_t i = 0; i < stream.keypoints.size(); ++i)
    if (std::isinf(stream.keypoints[i]))
      throw InvalidInput((given ? o.keypoints_name : o.model + ": the keypoint stream") + ": step " +
                         std::to_string(i / 100) + " has an infinite coordinate");

  report(progress, 0.5, "smoothing");
  motion::SmoothingOptions so;
  so.cutoff_hz = o.smoothing_hz;
  motion::smooth(stream.keypoints, stream.steps, 100, so);
  return stream;
}

Frames frames_at_times(const rig::Rig& rig, const KeypointStream& stream, const std::vector<double>& times) {
  for (double t : times)
    if (!std::isfinite(t)) throw InvalidInput("bake times: a frame time is not finite");
  Frames f;
  f.camera = ik::align_camera(rig, stream.keypoints.data(), stream.steps);
  f.keypoints = motion::resample(stream.keypoints, stream.steps, 100, times);
  if (!stream.bow.empty()) f.bow = motion::resample_series(stream.bow, times);
  f.count = static_cast<int64_t>(times.size());
  return f;
}

// q and -q are one rotation, but a clip interpolates between its keys (glTF's
// LINEAR and CUBICSPLINE, Blender's F-curves): a key whose sign flips from the
// frame before turns the bone the long way round in between. Each rotation
// takes the sign nearest the previous frame's.
static void keep_hemisphere(const ik::Pose& previous, ik::Pose& pose) {
  for (size_t b = 0; b < pose.local.size() && b < previous.local.size(); ++b)
    if (pose.local[b].dot(previous.local[b]) < 0) pose.local[b].coeffs() = -pose.local[b].coeffs();
  for (size_t p = 0; p < pose.props.size() && p < previous.props.size(); ++p)
    if (pose.props[p].rotation.dot(previous.props[p].rotation) < 0)
      pose.props[p].rotation.coeffs() = -pose.props[p].rotation.coeffs();
}

std::vector<ik::Pose> solve(const rig::Rig& rig, const Frames& frames, bool local_only, const Progress& progress) {
  const ik::Solver solver(rig, frames.camera);
  std::vector<ik::Pose> poses;
  poses.reserve(static_cast<size_t>(frames.count));
  ik::Pose previous;  // the last frame whole, for the solver's continuity
  for (int64_t f = 0; f < frames.count; ++f) {
    const double bow = frames.bow.empty() ? NAN : frames.bow[f];
    ik::Pose pose = solver.solve(frames.keypoints.data() + f * 100, f ? &previous : nullptr, nullptr, bow);
    if (f) keep_hemisphere(poses.back(), pose);
    if (local_only) {
      previous.local = pose.local, previous.rot.swap(pose.rot), previous.head.swap(pose.head);
      std::vector<rig::Quat>().swap(pose.rot);
      std::vector<rig::Vec3>().swap(pose.head);
    } else {
      previous = pose;
    }
    poses.push_back(std::move(pose));
    if ((f & 255) == 0) report(progress, double(f) / double(frames.count), "ik");
  }
  return poses;
}

}  // namespace a2b::pipeline
