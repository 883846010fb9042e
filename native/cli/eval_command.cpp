// a2b eval: options → eval::write_report (native/eval/report.h), which
// computes every metric and writes the Markdown report, plots and video. Here:
// the options, and the checks every command makes about its files.
#include <cstdio>

#include "cli/args.h"
#include "cli/command.h"
#include "cli/io_guard.h"
#include "cli/output_folder.h"
#include "common/error.h"
#include "eval/report.h"

namespace a2b::cli {
namespace {

int run_eval(const std::vector<std::string>& argv) {
  Args args(argv, {}, {"--test", "--takes", "--out", "--title", "--video-audio", "--video-seconds", "--note", "--speech", "--smoothing"});
  eval::ReportOptions o;
  o.test = args.get("--test"), o.takes = args.get("--takes"), o.out = args.get("--out");
  o.title = args.get("--title", o.title), o.note = args.get("--note"), o.video_audio = args.get("--video-audio");
  o.speech = args.get("--speech");
  o.video_seconds = args.number("--video-seconds", 20, 1, 600);  // every option before work
  // Raw by default; --smoothing 6 scores what a bake's default smoothing gives.
  o.smoothing_hz = smoothing_option(args, 0);
  for (const std::string& a : args.positional()) {
    const size_t eq = a.find('=');
    eval::ModelSpec m{eq == std::string::npos ? a : a.substr(0, eq), eq == std::string::npos ? a : a.substr(eq + 1)};
    if (m.name.empty() || m.path.empty()) throw InvalidInput("a2b eval: '" + a + "' is not NAME=MODEL.safetensors");
    o.models.push_back(m);
  }
  eval::check_report_options(o);
  check_program("ffmpeg", "the skeleton video");
  if (!o.video_audio.empty()) check_input_file("--video-audio", o.video_audio);
  if (!o.speech.empty()) check_input_file("--speech", o.speech);
  std::vector<std::string> inputs = {o.test, o.takes, o.video_audio, o.speech};
  for (const eval::ModelSpec& m : o.models) inputs.push_back(m.path);
  check_outputs(inputs, {{"--out", o.out, Output::kFolder}});
  OutputFolder folder(o.out);  // a failure (ffmpeg's) leaves no PNG behind
  const eval::ReportSummary s = eval::write_report(o);
  folder.keep();
  std::fprintf(stderr,
               "a2b: eval: final %.2f px (training mean pose %.2f, own mean pose %.2f, other piece %.2f), "
               "worst noise/music spread %.3f, sync peak %+.0f ms -> %s\n",
               s.model_px, s.mean_pose_px, s.own_mean_px, s.other_px, s.noise_ratio, s.sync_ms, o.out.c_str());
  return 0;
}

const Command eval_command{
    "eval",
    "--test DATASET --out DIR [--takes DIR] [--title T] [--video-audio AUDIO] [--video-seconds S] [--note TEXT] "
    "[--speech AUDIO] [--smoothing HZ|none] NAME=MODEL...",
    "the evaluation on held-out pieces (docs/metrics.md): error per model and body part beside the training-mean, "
    "own-mean and other-piece baselines, wrist tracking, smoothness, the score metrics (--takes), Fig. 6/7/8, plots "
    "per piece, a skeleton video; report.md. The model's raw output is scored unless --smoothing HZ low-passes it "
    "as a2b bake does (its default: 6)",
    &run_eval};

}  // namespace
}  // namespace a2b::cli
