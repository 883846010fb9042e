// a2b solve-report: the IK judged in 3D on a score. The synthetic performer
// plays the score; its true keypoints (or a predicted 96 Hz stream) are
// solved onto the rig frame by frame at 24 fps and measured (ik/solve_report.h).
// Optionally writes the solved clip as a GLB for contact sheets.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "cli/io_guard.h"
#include "cli/output_folder.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/npy.h"
#include "export/gltf.h"
#include "ik/ik.h"
#include "ik/solve_report.h"
#include "motion/motion.h"
#include "pipeline/pipeline.h"
#include "rig/rig.h"
#include "synth/performer.h"
#include "synth/score.h"

namespace a2b::cli {
namespace {

void write_text(const std::string& path, const std::string& text) {
  AtomicFile f(path);
  f.write(text);
  f.commit();
}

int run_solve_report(const std::vector<std::string>& argv) {
  Args args(argv, {}, {"--score", "--instrument", "--rig", "--seconds", "--keypoints", "--audio", "-o", "--markdown", "--glb", "--title"});
  if (!args.has("--score") || !args.has("--instrument") || !args.has("-o"))
    throw InvalidInput("solve-report needs --score PIECE.mid, --instrument piano|violin and -o REPORT.json");
  const synth::Instrument instrument = synth::parse_instrument(args.get("--instrument"));
  const std::string rig_path = args.get("--rig", instrument == synth::Instrument::piano ? "rigs/pianist.json"
                                                                                        : "rigs/violinist.json");
  if (args.has("--glb")) check_extension("--glb", args.get("--glb"), {".glb", ".gltf"});
  if (args.has("--audio") && !args.has("--keypoints")) throw InvalidInput("--audio goes with --keypoints: the recording the stream was predicted from");
  if (args.has("--audio") && instrument == synth::Instrument::piano)  // (it was silently ignored)
    throw InvalidInput("--audio plans a violin's bow from the recording; a piano's solve has no bow, so drop it");
  check_outputs({args.get("--score"), rig_path, args.get("--keypoints"), args.get("--audio")},
                {{"-o", args.get("-o")}, {"--markdown", args.get("--markdown")}, {"--glb", args.get("--glb")}});
  OutputFiles outputs({args.get("-o"), args.get("--markdown"), args.get("--glb")});  // all or none
  const bool piano = instrument == synth::Instrument::piano;
  synth::Score score = synth::read_midi(args.get("--score"), instrument);
  const double seconds = args.number("--seconds", 1e9, 1, 1e6);
  std::vector<synth::Note> kept;
  for (const synth::Note& n : score.notes)
    if (n.end <= seconds) kept.push_back(n);
  if (kept.empty()) throw InvalidInput(args.get("--score") + ": no note ends within --seconds " + args.get("--seconds"));
  score.notes = kept;
  const rig::Rig rig = rig::load_rig(rig_path);
  if (rig.instrument != synth::instrument_name(instrument))
    throw InvalidInput(rig.path + ": a " + rig.instrument + " rig, but --instrument is " + args.get("--instrument"));

  const synth::Performance truth = synth::perform(score, synth::PerformerOptions{});
  const int64_t frames = static_cast<int64_t>(truth.frames.size());
  std::vector<float> truth_k(frames * 100), conf(50);
  for (int64_t f = 0; f < frames; ++f) synth::person_to_keypoints(truth.frames[f][0], truth_k.data() + f * 100, conf.data());
  std::vector<float> k = truth_k;
  std::vector<double> bow;  // the violin's bow planned from --audio's sound, as a bake plans it
  int64_t solved = frames;
  if (args.has("--keypoints")) {  // a predicted 96 Hz stream of the same performance
    NpyArray a = read_npy(args.get("--keypoints"));
    if (a.shape.size() != 3 || a.shape[1] != 50 || a.shape[2] != 2)
      throw InvalidInput("--keypoints " + args.get("--keypoints") + ": expected shape [T, 50, 2]");
    const int64_t T = static_cast<int64_t>(a.shape[0]);
    // The stream's frames at 24 fps while it lasts (T steps at 96 Hz = T / 4 frames), as many as the truth has.
    solved = std::min(frames, (T + 3) / 4);
    const std::vector<double> times = motion::frame_times(solved, motion::frame_rate(24));
    k = motion::resample(a.data, T, 100, times);
    if (args.has("--audio")) {
      pipeline::StreamOptions so;
      so.audio = args.get("--audio");
      so.keypoints = std::move(a.data);
      so.keypoints_name = "--keypoints " + args.get("--keypoints");
      so.smoothing_hz = 0;  // the stream is solved as given
      so.plan_bow = true;
      bow = pipeline::frames_at_times(rig, pipeline::keypoint_stream(so), times).bow;
    }
  }
  const ik::Camera camera = ik::align_camera(rig, k.data(), solved);
  const ik::Solver solver(rig, camera);
  ik::ReportInput in;
  in.rig = &rig;
  in.fps = 24;
  for (const synth::Note& n : score.notes) in.notes.push_back({n.start, n.end, n.pitch, n.hand});
  ik::SolveLog log;
  for (int64_t f = 0; f < solved; ++f)
    in.poses.push_back(solver.solve(k.data() + f * 100, f ? &in.poses.back() : nullptr, &log, bow.empty() ? NAN : bow[f]));
  if (!piano) in.truth_bow_travel = ik::truth_bow_travel(truth_k, in.fps, in.notes, synth::kViolinBowPx);
  ik::SolveReport report = ik::measure_solve(in);
  report.held_hands = log.held_hands;
  if (piano) report.image_within_white_key = ik::image_hand_within_white_key(k, in.fps, in.notes);

  const std::string title = args.get("--title", args.get("--score"));
  write_text(args.get("-o"), ik::report_json(report));
  if (args.has("--markdown")) write_text(args.get("--markdown"), ik::report_markdown(report, title));
  if (args.has("--glb")) {
    exporter::Clip clip;
    clip.name = "solve";
    clip.fps = motion::frame_rate(24);
    clip.frames = std::move(in.poses);
    exporter::write_gltf(args.get("--glb"), rig, clip);
  }
  outputs.keep();
  std::fputs(ik::report_markdown(report, title).c_str(), stdout);
  return 0;
}

const Command solve_report_command{
    "solve-report",
    "--score PIECE.mid --instrument piano|violin -o REPORT.json [--seconds S] [--keypoints K.npy [--audio A]] [--rig FILE] "
    "[--markdown REPORT.md] [--glb SOLVED.glb] [--title T]",
    "the IK measured in 3D on a score: the synthetic performer's true keypoints (or a predicted 96 Hz stream of the "
    "same performance; with --audio a violin's bow planned from its sound, as a2b bake does) solved onto the rig; fingertip depth, pops, hand to note, elbows, violin and bow",
    &run_solve_report};

}  // namespace
}  // namespace a2b::cli
