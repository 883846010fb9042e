// The evaluation report `a2b eval` writes (docs/metrics.md defines every
// number): per model the paper's error (Tables 1–2); for the final model,
// per piece and summarised, the baselines (the training mean pose, the
// piece's own mean pose, another piece's audio), the error per body part,
// wrist tracking, smoothness, the instrument's metrics from the score (piano
// onsets against the keys; violin bow changes, string and left-hand
// position), Fig. 7 (inputs never heard in training), Fig. 8 (correlation
// against lag beside the truth's autocorrelation and other music), Fig. 6,
// plots per piece and a skeleton video. Targets are reported as met or not.
#pragma once

#include <string>
#include <vector>

namespace a2b::eval {

struct ModelSpec {
  std::string name, path;
};

struct ReportOptions {
  std::string test;   // the held-out dataset folder (a2b dataset … --split test)
  std::string takes;  // optional: the folder of its takes (TAKE/take.json, TAKE/score.mid) for the score metrics
  std::string out;    // the report folder: report.md and the PNG plots
  std::string title = "a2b evaluation";
  std::string note;          // a paragraph under the title
  std::string video_audio;   // the audio muxed into skeleton.mp4 (optional)
  double video_seconds = 20;
  std::string speech;        // optional: a speech recording for Fig. 7
  // > 0: the predictions are low-passed as `a2b bake` does (motion.h) before
  // they are scored; 0 scores the model's raw output (the paper's, every row's).
  double smoothing_hz = 0;
  std::vector<ModelSpec> models;  // the first is the final model
};

struct ReportSummary {
  double model_px = 0, mean_pose_px = 0, own_mean_px = 0, other_px = 0;
  double noise_ratio = 0, sync_ms = 0;
};

// The options a report needs (--test, --out, a model; --takes a folder):
// throws InvalidInput naming the option. write_report calls it first.
void check_report_options(const ReportOptions& options);

// Computes everything and writes OUT/report.md (atomically, last) with its
// plots; throws InvalidInput naming the file or option for bad input.
ReportSummary write_report(const ReportOptions& options);

}  // namespace a2b::eval
