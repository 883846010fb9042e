// a2b eval: the paper's evaluation (native/eval/eval.h) of one or more models
// on a held-out dataset, written as a Markdown report with PNG plots and a
// skeleton video (prediction green over truth red, with the audio; ffmpeg).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "cli/io_guard.h"
#include "cli/output_folder.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "eval/draw.h"
#include "eval/eval.h"
#include "model/model.h"
#include "train/dataset.h"

namespace a2b::cli {
namespace {

std::string f2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

struct Row {
  std::string name, path;
  Model model;
  double px = 0;
  std::map<std::string, double> piece_px;
};

// What a model was trained with, from its metadata: "k 15, seq_len 60, lr
// 0.002, dropout 0.15, delay_ms 24; data DATASET; epoch 9".
std::string setting_of(const Model& m) {
  auto meta = [&](const std::string& key) {
    const auto it = m.metadata.find(key);
    return it == m.metadata.end() ? std::string() : it->second;
  };
  std::string out = "k " + std::to_string(m.k());
  const std::string hp = meta("hyperparameters");  // "hidden=200 seq_len=60 batch=100 lr=… dropout=… … delay_ms=24"
  for (const char* key : {"seq_len", "lr", "dropout", "delay_ms"}) {
    const size_t at = hp.find(std::string(key) + "=");
    if (at == std::string::npos) continue;
    const size_t from = at + std::strlen(key) + 1;
    out += ", " + std::string(key) + " " + hp.substr(from, hp.find(' ', from) - from);
  }
  const std::string data = meta("dataset");
  if (!data.empty()) out += "; data " + std::filesystem::path(data).filename().string();
  if (!meta("epoch").empty()) out += "; epoch " + meta("epoch");
  return out;
}

// Features [T × 28] of `src`, repeated or cut to T steps.
std::vector<float> fit_features(const train::Sequence& src, int64_t T) {
  std::vector<float> out(size_t(T) * 28);
  for (int64_t t = 0; t < T; ++t)
    std::copy_n(src.features.begin() + (t % src.steps) * 28, 28, out.begin() + t * 28);
  return out;
}

void write_video(const std::string& path, const std::vector<float>& pred, const std::vector<float>& truth, int64_t T,
                 const std::string& audio, double seconds) {
  const int W = 960, H = 540;
  const int frames = static_cast<int>(std::min<double>(seconds, T / 96.0) * 24);
  const std::string tmp = path + ".tmp.mp4";
  std::string cmd = "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s 960x540 -r 24 -i - ";
  if (!audio.empty()) cmd += "-i " + shell_quoted(audio) + " -c:a aac -b:a 64k ";
  cmd += "-t " + f2(frames / 24.0) + " -c:v libx264 -preset veryfast -crf 32 -pix_fmt yuv420p " + shell_quoted(tmp);
  FILE* pipe = popen(cmd.c_str(), "w");
  if (!pipe) throw Error("cannot start ffmpeg for " + path);
  for (int k = 0; k < frames; ++k) {
    eval::Canvas cv(W, H, 0xFFFFFF);
    const int64_t s = std::min<int64_t>(T - 1, k * 4);
    eval::draw_skeleton(cv, truth.data() + s * 100, 0.5, 0xD02020, 2);
    eval::draw_skeleton(cv, pred.data() + s * 100, 0.5, 0x10A010, 2);
    cv.text(10, 10, "GREEN PREDICTION  RED TRUTH", 0x000000, 2);
    std::fwrite(cv.rgb.data(), 1, cv.rgb.size(), pipe);
  }
  if (pclose(pipe) != 0) throw Error("ffmpeg failed writing " + tmp);
  std::filesystem::rename(tmp, path);
}

int run_eval(const std::vector<std::string>& argv) {
  Args args(argv, {}, {"--test", "--out", "--title", "--video-audio", "--video-seconds", "--note"});
  const std::string test = args.get("--test"), out = args.get("--out");
  if (test.empty() || out.empty()) throw InvalidInput("a2b eval needs --test DATASET and --out DIR");
  if (args.positional().empty()) throw InvalidInput("a2b eval needs at least one NAME=MODEL.safetensors (the first is the final model)");
  const double video_seconds = args.number("--video-seconds", 20, 1, 600);  // every option before work
  check_program("ffmpeg", "the skeleton video");
  if (args.has("--video-audio")) check_input_file("--video-audio", args.get("--video-audio"));
  const train::Dataset data = train::read_dataset(test);
  const std::vector<std::string> piece = eval::piece_of_sequences(data);
  std::vector<Row> rows;
  for (const std::string& a : args.positional()) {
    const size_t eq = a.find('=');
    Row r;
    r.name = eq == std::string::npos ? a : a.substr(0, eq);
    r.path = eq == std::string::npos ? a : a.substr(eq + 1);
    if (r.name.empty() || r.path.empty()) throw InvalidInput("a2b eval: '" + a + "' is not NAME=MODEL.safetensors");
    r.model = load_model(r.path);
    const auto inst = r.model.metadata.find("instrument");
    if (!data.instrument.empty() && inst != r.model.metadata.end() && inst->second != data.instrument)
      throw InvalidInput(r.path + ": a " + inst->second + " model cannot be evaluated on the " + data.instrument +
                         " dataset " + test);
    rows.push_back(std::move(r));
  }
  std::vector<std::string> inputs = {test, args.get("--video-audio")};
  for (const Row& r : rows) inputs.push_back(r.path);
  check_outputs(inputs, {{"--out", out, Output::kFolder}});
  if (std::set<std::string>(piece.begin(), piece.end()).size() < 2)
    throw InvalidInput(test + ": the test dataset holds one piece ('" + piece.front() +
                       "'); the other-piece baseline needs at least two");
  namespace fs = std::filesystem;
  OutputFolder folder(out);  // a failure (ffmpeg's) leaves no PNG behind
  fs::create_directories(out);
  const size_t n = data.sequences.size();
  int64_t total = 0;
  for (const auto& q : data.sequences) total += q.steps;

  // Every model on every piece.
  std::vector<std::vector<float>> final_pred(n);
  for (size_t r = 0; r < rows.size(); ++r) {
    double sum = 0;
    std::map<std::string, std::pair<double, int64_t>> per;
    for (size_t i = 0; i < n; ++i) {
      const auto& q = data.sequences[i];
      std::vector<float> p = rows[r].model.predict(q.features.data(), q.steps);
      const double e = eval::pixel_error(p.data(), q.keypoints.data(), q.steps);
      sum += e * q.steps;
      per[piece[i]].first += e * q.steps, per[piece[i]].second += q.steps;
      if (r == 0) final_pred[i] = std::move(p);
    }
    rows[r].px = sum / total;
    for (auto& [k, v] : per) rows[r].piece_px[k] = v.first / v.second;
  }
  const Model& m = rows[0].model;

  // Baselines and checks with the final model.
  std::map<std::string, std::array<double, 4>> per;  // piece → model, mean pose, other piece, steps
  double mean_sum = 0, other_sum = 0, real_std = 0;
  std::vector<double> lags, corr(97, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const auto& q = data.sequences[i];
    std::vector<float> mean(size_t(q.steps) * 100);
    for (int64_t t = 0; t < q.steps; ++t) std::copy_n(m.pca_mean.begin(), 100, mean.begin() + t * 100);
    const double em = eval::pixel_error(mean.data(), q.keypoints.data(), q.steps);
    // Another piece: the next sequence from a different take.
    size_t j = (i + 1) % n;
    while (j != i && piece[j] == piece[i]) j = (j + 1) % n;
    const std::vector<float> other_f = fit_features(data.sequences[j], q.steps);
    const std::vector<float> po = m.predict(other_f.data(), q.steps);
    const double eo = eval::pixel_error(po.data(), q.keypoints.data(), q.steps);
    mean_sum += em * q.steps, other_sum += eo * q.steps;
    auto& a = per[piece[i]];
    a[0] += eval::pixel_error(final_pred[i].data(), q.keypoints.data(), q.steps) * q.steps;
    a[1] += em * q.steps, a[2] += eo * q.steps, a[3] += q.steps;
    real_std += eval::motion_std(final_pred[i], q.steps) * q.steps;
    for (int l = -48; l <= 48; ++l) corr[l + 48] += eval::lagged_correlation(final_pred[i], q.keypoints, q.steps, l) * q.steps;
  }
  const double mean_px = mean_sum / total, other_px = other_sum / total;
  real_std /= total;
  for (double& c : corr) c /= total;
  const int peak = static_cast<int>(std::max_element(corr.begin(), corr.end()) - corr.begin()) - 48;
  const std::vector<float> nf = eval::noise_features(60, 7);
  const int64_t nT = static_cast<int64_t>(nf.size() / 28);
  const std::vector<float> noise_pred = m.predict(nf.data(), nT);
  const double noise_std = eval::motion_std(noise_pred, nT);

  // Plots.
  const auto& q0 = data.sequences[0];
  const int64_t T0 = std::min<int64_t>(q0.steps, 96 * 20);
  eval::Line gt, pr, nz;
  gt.color = 0xD02020, gt.label = "TRUTH", pr.color = 0x10A010, pr.label = "PREDICTION", nz.color = 0x2060D0, nz.label = "NOISE INPUT";
  auto coeff = [&](const float* k) {
    double v = 0;
    for (int j = 0; j < 100; ++j) v += (k[j] - m.pca_mean[j]) * m.pca_components[j];
    return v;
  };
  for (int64_t t = 0; t < T0; ++t) {
    gt.x.push_back(t / 96.0), gt.y.push_back(coeff(q0.keypoints.data() + t * 100));
    pr.x.push_back(t / 96.0), pr.y.push_back(coeff(final_pred[0].data() + t * 100));
    if (t < nT) nz.x.push_back(t / 96.0), nz.y.push_back(coeff(noise_pred.data() + t * 100));
  }
  eval::write_plot_png((fs::path(out) / "fig6_pca.png").string(), {gt, pr}, "PCA COEFFICIENT 1", "SECONDS", "PX");
  eval::write_plot_png((fs::path(out) / "fig7_noise.png").string(), {pr, nz}, "PCA COEFFICIENT 1: MUSIC VS NOISE", "SECONDS", "PX");
  eval::Line sc;
  sc.color = 0x10A010, sc.label = "CORRELATION";
  for (int l = -48; l <= 48; ++l) sc.x.push_back(l * 1000.0 / 96), sc.y.push_back(corr[l + 48]);
  eval::write_plot_png((fs::path(out) / "fig8_sync.png").string(), {sc}, "SYNC: PREDICTION VS TRUTH, SHIFTED", "MS", "R", -100, 100);
  write_video((fs::path(out) / "skeleton.mp4").string(), final_pred[0], q0.keypoints, q0.steps, args.get("--video-audio"),
              video_seconds);

  // Report.
  const std::string title = args.get("--title", "a2b evaluation");
  std::string md = "# " + title + "\n\n";
  md += "Written by `a2b eval` from the held-out dataset `" + test + "` (" + std::to_string(n) + " sequences, " +
        std::to_string(per.size()) + " pieces, " + f2(total / 96.0 / 60) + " min at 96 Hz). Error: the paper's, per frame " +
        "the RMS over the 100 keypoint coordinates in pixels of the 1920 x 1080 frame, averaged over frames.\n\n";
  if (args.has("--note")) md += args.get("--note") + "\n\n";
  // Summary: every target of issue 4 with its value, named when not met.
  struct Check {
    std::string what, value, target;
    bool met;
  };
  const double sync_ms = peak * 1000.0 / 96;
  const std::vector<Check> checks = {
      {"test error / mean-pose baseline", f2(rows[0].px / mean_px), "<= 0.60", rows[0].px <= 0.6 * mean_px},
      {"test error / other-piece baseline", f2(rows[0].px / other_px), "< 1", rows[0].px < other_px},
      {"noise / music output std (Fig. 7)", f2(noise_std / real_std), "<= 0.10", noise_std <= 0.1 * real_std},
      {"sync peak (Fig. 8)", f2(sync_ms) + " ms", "within +-100 ms", std::abs(sync_ms) <= 100},
  };
  md += "## Summary\n\nFinal model `" + fs::path(rows[0].path).filename().string() + "`: " + f2(rows[0].px) +
        " px on the held-out pieces.\n\n| check | value | target | |\n|---|---:|---|---|\n";
  std::string missed;
  for (const Check& c : checks) {
    md += "| " + c.what + " | " + c.value + " | " + c.target + " | " + (c.met ? "met" : "**not met**") + " |\n";
    if (!c.met) missed += (missed.empty() ? "" : "; ") + c.what + " " + c.value + " (target " + c.target + ")";
  }
  md += "\n" + (missed.empty() ? std::string("All targets met.") : "Not met: " + missed + ".") + "\n\n";

  md += "## Test error (paper Tables 1-2)\n\n| model | test error, px | x mean pose | x other piece | trained with | file |\n"
        "|---|---:|---:|---:|---|---|\n";
  for (const Row& r : rows)
    md += "| " + r.name + " | " + f2(r.px) + " | " + f2(r.px / mean_px) + " | " + f2(r.px / other_px) + " | " +
          setting_of(r.model) + " | `" + fs::path(r.path).filename().string() + "` |\n";
  md += "| baseline: mean pose | " + f2(mean_px) + " | 1.00 | " + f2(mean_px / other_px) + " | the final model's PCA mean | |\n"
        "| baseline: another piece's audio | " + f2(other_px) + " | " + f2(other_px / mean_px) + " | 1.00 | the final model | |\n\n";
  md += "The baselines: the final model's mean pose (its PCA mean) held still, and the final model fed the audio of the "
        "next test piece (repeated or cut to length) instead of the piece's own.\n\n";
  md += "## Per piece (final model)\n\n| piece | minutes | model, px | mean pose, px | other piece, px |\n|---|---:|---:|---:|---:|\n";
  for (auto& [k, a] : per)
    md += "| " + k + " | " + f2(a[3] / 96 / 60) + " | " + f2(a[0] / a[3]) + " | " + f2(a[1] / a[3]) + " | " + f2(a[2] / a[3]) + " |\n";
  md += "\n## Fig. 7: random-noise input\n\nThe final model fed 60 s of white Gaussian noise, RMS-normalised as any input is. Standard deviation over time "
        "of the predicted keypoints (mean over coordinates): on the test pieces' audio " +
        f2(real_std) + " px, on the noise " + f2(noise_std) + " px, ratio " + f2(noise_std / real_std) + " (target <= 0.10: " +
        (noise_std <= 0.1 * real_std ? "**met**" : "**not met**") + ").\n\n![noise](fig7_noise.png)\n\n";
  md += std::string("## Fig. 8: sync\n\nCorrelation of the prediction with the truth as the prediction is shifted against the audio (+-500 ms, ") +
        "shaded: the +-100 ms acceptable band). Peak at " + f2(peak * 1000.0 / 96) + " ms, r = " + f2(corr[peak + 48]) +
        " (target: within +-100 ms: " + (std::abs(peak * 1000.0 / 96) <= 100 ? "**met**" : "**not met**") +
        "); at 0 ms r = " + f2(corr[48]) + ".\n\n![sync](fig8_sync.png)\n\n";
  md += "## Fig. 6: first PCA coefficient\n\nThe first 20 s of `" + q0.name + "`: truth red, prediction green.\n\n![pca](fig6_pca.png)\n\n";
  md += "## Video\n\n`skeleton.mp4`: the first " + f2(std::min<double>(video_seconds, q0.steps / 96.0)) + " s of `" + q0.name +
        "`, prediction green over truth red, with the audio.\n";
  AtomicFile f((fs::path(out) / "report.md").string());
  f.write(md);
  f.commit();
  folder.keep();
  std::fprintf(stderr, "a2b: eval: final %.2f px (mean pose %.2f, other piece %.2f), noise/music std %.3f, sync peak %+.0f ms -> %s\n",
               rows[0].px, mean_px, other_px, noise_std / real_std, peak * 1000.0 / 96, out.c_str());
  return 0;
}

const Command eval_command{
    "eval", "--test DATASET --out DIR [--title T] [--video-audio AUDIO] [--video-seconds S] [--note TEXT] NAME=MODEL...",
    "the paper's evaluation on held-out pieces: pixel error per model beside the mean-pose and other-piece "
    "baselines, the noise check (Fig. 7), the sync curve (Fig. 8), PCA trace (Fig. 6), skeleton video; report.md",
    &run_eval};

}  // namespace
}  // namespace a2b::cli
