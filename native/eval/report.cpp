#include "eval/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>

#include "audio/audio.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "draw/plot.h"
#include "eval/eval.h"
#include "eval/inputs.h"
#include "eval/metrics.h"
#include "eval/video.h"
#include "features/feature_set.h"
#include "model/model.h"
#include "motion/bowing.h"
#include "motion/motion.h"
#include "synth/score.h"
#include "train/dataset.h"

namespace a2b::eval {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxLag = 48;  // ±500 ms at 96 Hz
constexpr double kStepRate = 96;  // the sequences' steps per second

std::string f2(double v) {
  if (!std::isfinite(v)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}
std::string pct(double v) { return std::isfinite(v) ? f2(100 * v) + " %" : "n/a"; }
std::string verdict(bool met) { return met ? "met" : "**not met**"; }

// What a model was trained with, from its metadata: "k 15, seq_len 60, lr
// 0.002, dropout 0.15, delay_ms 24[, velocity_weight 10][, ema_decay 0.998]
// [, lr_schedule cosine][, validation pieces|chunks][, bidirectional]; data
// DATASET; epoch 9". Models trained before session 15 have no "validation" (chunks).
std::string setting_of(const Model& m) {
  auto meta = [&](const std::string& key) {
    const auto it = m.metadata.find(key);
    return it == m.metadata.end() ? std::string() : it->second;
  };
  std::string out = "k " + std::to_string(m.k());
  const std::string hp = meta("hyperparameters");  // "hidden=200 seq_len=60 batch=100 lr=… dropout=… … delay_ms=24"
  for (const char* key : {"seq_len", "batch", "lr", "dropout", "delay_ms", "velocity_weight", "ema_decay", "lr_schedule",
                          "validation"}) {
    const size_t at = hp.find(std::string(key) + "=");
    if (at == std::string::npos) continue;
    const size_t from = at + std::strlen(key) + 1;
    out += ", " + std::string(key) + " " + hp.substr(from, hp.find(' ', from) - from);
  }
  if ((" " + hp + " ").find(" bidirectional ") != std::string::npos) out += ", bidirectional";
  const std::string data = meta("dataset");
  if (!data.empty()) out += "; data " + fs::path(data).filename().string();
  if (!meta("epoch").empty()) out += "; epoch " + meta("epoch");
  return out;
}

// Rows [T × W] of `src` (steps S), repeated or cut to T steps.
std::vector<float> fit_rows(const std::vector<float>& src, int64_t S, int64_t T, int W) {
  std::vector<float> out(size_t(T) * W);
  for (int64_t t = 0; t < T; ++t) std::copy_n(src.begin() + (t % S) * W, W, out.begin() + t * W);
  return out;
}

struct Row {
  ModelSpec spec;
  Model model;
  double px = 0;
};

// Where a sequence starts in its take, in steps: the step whose features
// are the sequence's first ones (a2b dataset computes them from the take's
// audio with the same features; it drops frames, so a take may give several
// sequences). −1 when none matches.
int64_t offset_in_take(const std::vector<float>& take_features, int dim, const train::Sequence& q) {
  const int64_t n = static_cast<int64_t>(take_features.size() / dim), probe = std::min<int64_t>(q.steps, 8);
  for (int64_t s0 = 0; s0 + probe <= n; ++s0) {
    double d = 0;
    for (int64_t k = 0; k < probe * dim && d <= 1e-6; ++k) {
      const double e = take_features[s0 * dim + k] - q.features[k];
      d += e * e;
    }
    if (d <= 1e-6) return s0;
  }
  return -1;
}

// The score's notes in the sequence's steps, from its take's score.mid (empty, with `why`, when there is none).
std::vector<ScoreNote> score_of(const std::string& takes, const std::string& piece, const train::Sequence& q,
                                const features::FeatureSpec& spec, const std::string& instrument, std::string& why) {
  if (takes.empty()) return why = "no --takes folder", std::vector<ScoreNote>{};
  const fs::path dir = fs::path(takes) / piece;
  const fs::path audio = dir / "audio.wav", mid = dir / "score.mid";
  if (!fs::exists(audio) || !fs::exists(mid)) return why = "no audio.wav and score.mid in " + dir.string(), std::vector<ScoreNote>{};
  const Audio a = load_audio(audio.string());
  const int64_t s0 = offset_in_take(features::compute(spec, a.samples.data(), static_cast<int64_t>(a.samples.size())),
                                    spec.dim(), q);
  if (s0 < 0) return why = q.name + "'s features are not those of " + audio.string(), std::vector<ScoreNote>{};
  const synth::Score s = synth::read_midi(mid.string(), synth::parse_instrument(instrument));
  std::vector<ScoreNote> out;
  for (const synth::Note& n : s.notes) {
    const int64_t step = static_cast<int64_t>(std::lround(n.start * 96)) - s0;
    if (step >= 0 && step < q.steps) out.push_back({step, n.pitch, n.hand, n.end * 96 - s0});
  }
  if (out.empty()) why = "no note of " + mid.string() + " starts within " + q.name;
  return out;
}

// Every number of one piece (its sequences pooled, step-weighted).
struct Piece {
  std::string name;
  int64_t steps = 0;
  double model = 0, mean_pose = 0, own_mean = 0, other = 0;
  // Violin: the truth without the bow's direction (metrics.h), its error and right-wrist planar r.
  double blind = 0, blind_right = 0;
  // Violin, semitone features: the prediction with the bake's planned bow (metrics.h), its error and right-wrist r.
  double bowed = 0, bowed_right = 0;
  double part_model[kNumParts] = {0}, part_own[kNumParts] = {0};
  Tracking right, left;
  double jerk = 0;
  bool has_score = false;
  std::string no_score_why;
  KeyDistance keys;
  double key_sum = 0, key_truth_sum = 0, key_within = 0, key_truth_within = 0;  // onset-weighted sums
  F1 bow;
  F1 planned_bow;  // the bake's bow, planned from the sound (motion/bowing.h); semitone features only
  StringShare strings;
  double strings_still = 0;  // the own mean pose's share (a bow held at one angle)
  double fingerboard = 0;
  double stronger() const { return std::min(mean_pose, own_mean); }
};

constexpr Part kParts[kNumParts] = {Part::all,     Part::body,        Part::right_hand,   Part::left_hand,
                                    Part::fingers, Part::hand_wrists, Part::finger_shapes};

void add_weighted(double& sum, double value, double weight) { sum += value * weight; }

struct Evaluation {
  std::vector<Piece> pieces;
  Piece total;  // summed, then divided
  std::vector<double> corr_pred, corr_auto, corr_other;  // Fig. 8, per lag −48 … 48
  double music_std = 0;
};

}  // namespace

namespace {

void finish(Piece& p) {
  const double w = double(p.steps);
  for (double* v : {&p.model, &p.mean_pose, &p.own_mean, &p.other, &p.blind, &p.blind_right, &p.bowed, &p.bowed_right,
                    &p.jerk, &p.fingerboard,
                    &p.right.x, &p.right.y, &p.right.mean, &p.right.planar,
                    &p.left.x, &p.left.y, &p.left.mean, &p.left.planar})
    *v /= w;
  for (int i = 0; i < kNumParts; ++i) p.part_model[i] /= w, p.part_own[i] /= w;
  if (p.keys.onsets) {
    p.keys.mean_key_widths = p.key_sum / p.keys.onsets;
    p.keys.truth_mean_key_widths = p.key_truth_sum / p.keys.onsets;
    p.keys.within_one = p.key_within / p.keys.onsets;
    p.keys.truth_within_one = p.key_truth_within / p.keys.onsets;
  }
  for (F1* f : {&p.bow, &p.planned_bow}) {
    f->precision = f->predicted ? double(f->matched) / f->predicted : 0;
    f->recall = f->truth ? double(f->matched) / f->truth : 0;
    f->f1 = f->matched ? 2 * f->precision * f->recall / (f->precision + f->recall) : 0;
  }
  if (p.strings.steps) p.strings.prediction /= p.strings.steps, p.strings.truth /= p.strings.steps, p.strings_still /= p.strings.steps;
}

// Adds one sequence's numbers, weighted by its steps, into `p`.
void accumulate(Piece& p, const train::Sequence& q, const std::vector<float>& pred, const Model& m,
                const std::vector<float>& other_pred, const std::vector<ScoreNote>& notes, const std::string& instrument) {
  const int64_t T = q.steps;
  const float* g = q.keypoints.data();
  std::vector<float> mean(size_t(T) * 100);
  for (int64_t t = 0; t < T; ++t) std::copy_n(m.pca_mean.begin(), 100, mean.begin() + t * 100);
  const std::vector<float> own = own_mean_pose(g, T);
  const double w = double(T);
  p.steps += T;
  add_weighted(p.model, pixel_error(pred.data(), g, T), w);
  add_weighted(p.mean_pose, pixel_error(mean.data(), g, T), w);
  add_weighted(p.own_mean, pixel_error(own.data(), g, T), w);
  add_weighted(p.other, pixel_error(other_pred.data(), g, T), w);
  for (int i = 0; i < kNumParts; ++i) {
    add_weighted(p.part_model[i], part_error(pred.data(), g, T, kParts[i]), w);
    add_weighted(p.part_own[i], part_error(own.data(), g, T, kParts[i]), w);
  }
  const Tracking r = wrist_tracking(pred.data(), g, T, kRightWrist), l = wrist_tracking(pred.data(), g, T, kLeftWrist);
  add_weighted(p.right.x, r.x, w), add_weighted(p.right.y, r.y, w), add_weighted(p.right.mean, r.mean, w);
  add_weighted(p.left.x, l.x, w), add_weighted(p.left.y, l.y, w), add_weighted(p.left.mean, l.mean, w);
  add_weighted(p.right.planar, r.planar, w), add_weighted(p.left.planar, l.planar, w);
  add_weighted(p.jerk, jerk_ratio(pred.data(), g, T), w);
  if (instrument == "violin") {
    add_weighted(p.fingerboard, fingerboard_error(pred.data(), g, T), w);
    const std::vector<float> blind = without_bow_direction(g, T);
    add_weighted(p.blind, pixel_error(blind.data(), g, T), w);
    add_weighted(p.blind_right, wrist_tracking(blind.data(), g, T, kRightWrist).planar, w);
  }
  if (notes.empty()) return;
  p.has_score = true;
  if (instrument == "piano") {
    const KeyDistance k = onset_key_distance(pred.data(), g, T, notes);
    p.keys.onsets += k.onsets, p.key_sum += k.mean_key_widths * k.onsets;
    p.key_truth_sum += k.truth_mean_key_widths * k.onsets, p.key_within += k.within_one * k.onsets;
    p.key_truth_within += k.truth_within_one * k.onsets;
  } else {
    const F1 b = bow_change_f1(pred.data(), g, T);
    p.bow.truth += b.truth, p.bow.predicted += b.predicted, p.bow.matched += b.matched;
    if (m.features.ends_with_semitone()) {  // its last two columns: onset strength, loudness
      const int d = m.features.dim();
      const float* f = q.features.data();
      const auto strokes = motion::strokes_from_sound(f + d - 2, f + d - 1, T, d, kStepRate);
      const std::vector<float> planned = motion::bow_positions(strokes, T, kStepRate);
      const F1 pb = planned_bow_change_f1(planned, g, T);
      p.planned_bow.truth += pb.truth, p.planned_bow.predicted += pb.predicted, p.planned_bow.matched += pb.matched;
      const std::vector<float> bowed = with_planned_bow(pred.data(), T, planned);
      add_weighted(p.bowed, pixel_error(bowed.data(), g, T), w);
      add_weighted(p.bowed_right, wrist_tracking(bowed.data(), g, T, kRightWrist).planar, w);
    }
    const std::vector<int> strings = string_per_step(notes, T);
    const StringShare s = string_share(pred.data(), g, T, strings), still = string_share(own.data(), g, T, strings);
    if (s.steps) {
      p.strings.steps += s.steps, p.strings.prediction += s.prediction * s.steps, p.strings.truth += s.truth * s.steps;
      p.strings_still += still.prediction * s.steps;
    }
  }
}

// Sums of a piece into the total (before either is finished).
void pool(Piece& total, const Piece& p) {
  total.steps += p.steps;
  for (auto [a, b] : {std::pair{&total.model, p.model}, {&total.mean_pose, p.mean_pose}, {&total.own_mean, p.own_mean},
                      {&total.other, p.other}, {&total.blind, p.blind}, {&total.blind_right, p.blind_right},
                      {&total.bowed, p.bowed}, {&total.bowed_right, p.bowed_right},
                      {&total.jerk, p.jerk}, {&total.fingerboard, p.fingerboard},
                      {&total.right.x, p.right.x}, {&total.right.y, p.right.y}, {&total.right.mean, p.right.mean},
                      {&total.left.x, p.left.x}, {&total.left.y, p.left.y}, {&total.left.mean, p.left.mean},
                      {&total.right.planar, p.right.planar}, {&total.left.planar, p.left.planar},
                      {&total.key_sum, p.key_sum}, {&total.key_truth_sum, p.key_truth_sum}, {&total.key_within, p.key_within}, {&total.key_truth_within, p.key_truth_within},
                      {&total.strings.prediction, p.strings.prediction}, {&total.strings.truth, p.strings.truth},
                      {&total.strings_still, p.strings_still}})
    *a += b;
  for (int i = 0; i < kNumParts; ++i) total.part_model[i] += p.part_model[i], total.part_own[i] += p.part_own[i];
  total.keys.onsets += p.keys.onsets, total.strings.steps += p.strings.steps;
  total.bow.truth += p.bow.truth, total.bow.predicted += p.bow.predicted, total.bow.matched += p.bow.matched;
  total.planned_bow.truth += p.planned_bow.truth, total.planned_bow.predicted += p.planned_bow.predicted;
  total.planned_bow.matched += p.planned_bow.matched;
  total.has_score = total.has_score || p.has_score;
}

// Correlation over all 100 coordinates of a[t + lag] with b[t] (eval.h).
void add_lag_curve(std::vector<double>& curve, const std::vector<float>& a, const std::vector<float>& b, int64_t T, double w) {
  if (curve.empty()) curve.assign(2 * kMaxLag + 1, 0.0);
  for (int l = -kMaxLag; l <= kMaxLag; ++l) curve[l + kMaxLag] += lagged_correlation(a, b, T, l) * w;
}

std::vector<float> features_of(std::vector<float> samples, const features::FeatureSpec& spec) {
  AudioOptions o;
  normalize_loudness(samples, o.target_rms, o.silence_rms);
  return features::compute(spec, samples.data(), static_cast<int64_t>(samples.size()));
}

}  // namespace

void check_report_options(const ReportOptions& o) {
  if (o.test.empty() || o.out.empty()) throw InvalidInput("a2b eval needs --test DATASET and --out DIR");
  if (o.models.empty()) throw InvalidInput("a2b eval needs at least one NAME=MODEL.safetensors (the first is the final model)");
  if (!o.takes.empty() && !fs::is_directory(o.takes)) throw InvalidInput("--takes " + o.takes + ": not a folder");
  if (!o.speech.empty() && !fs::exists(o.speech)) throw InvalidInput("--speech " + o.speech + ": no such file");
}

ReportSummary write_report(const ReportOptions& o) {
  check_report_options(o);
  const train::Dataset data = train::read_dataset(o.test);
  const std::vector<std::string> piece = piece_of_sequences(data);
  std::vector<Row> rows;
  for (const ModelSpec& s : o.models) {
    Row r{s, load_model(s.path), 0};
    const auto inst = r.model.metadata.find("instrument");
    if (!data.instrument.empty() && inst != r.model.metadata.end() && inst->second != data.instrument)
      throw InvalidInput(s.path + ": a " + inst->second + " model cannot be evaluated on the " + data.instrument + " dataset " + o.test);
    if (r.model.features.to_json() != data.features.to_json())
      throw InvalidInput(s.path + ": the model hears " + r.model.features.name() + " features but the test dataset " +
                         o.test + " holds " + data.features.name() + "; make one with a2b dataset --features " +
                         r.model.features.name());
    rows.push_back(std::move(r));
  }
  if (std::set<std::string>(piece.begin(), piece.end()).size() < 2)
    throw InvalidInput(o.test + ": the test dataset holds one piece ('" + piece.front() + "'); the other-piece baseline needs at least two");
  const Model& m = rows[0].model;
  const std::string instrument = !data.instrument.empty() ? data.instrument
                                 : m.metadata.count("instrument") ? m.metadata.at("instrument") : "piano";
  fs::create_directories(o.out);
  const size_t n = data.sequences.size();
  int64_t total_steps = 0;
  for (const auto& q : data.sequences) total_steps += q.steps;

  // What a bake does with the model's output: the 96 Hz prediction, smoothed
  // as `a2b bake` smooths it (--smoothing; 0 scores the raw output).
  auto predict = [&](const Model& model, const float* features, int64_t T) {
    std::vector<float> p = model.predict(features, T);
    motion::SmoothingOptions so;
    so.cutoff_hz = o.smoothing_hz;
    motion::smooth(p, T, 100, so);
    return p;
  };

  // Every model on every sequence (the final model's predictions kept).
  std::vector<std::vector<float>> pred(n);
  for (size_t r = 0; r < rows.size(); ++r) {
    double sum = 0;
    for (size_t i = 0; i < n; ++i) {
      const auto& q = data.sequences[i];
      std::vector<float> p = predict(rows[r].model, q.features.data(), q.steps);
      sum += pixel_error(p.data(), q.keypoints.data(), q.steps) * q.steps;
      if (r == 0) pred[i] = std::move(p);
    }
    rows[r].px = sum / total_steps;
  }

  // The final model per piece, with the baselines and the score metrics.
  Evaluation ev;
  std::map<std::string, size_t> index_of;
  for (size_t i = 0; i < n; ++i) {
    const auto& q = data.sequences[i];
    if (!index_of.count(piece[i])) {
      index_of[piece[i]] = ev.pieces.size();
      ev.pieces.emplace_back().name = piece[i];
    }
    Piece& p = ev.pieces[index_of[piece[i]]];
    // Another piece: the next sequence from a different take.
    size_t j = (i + 1) % n;
    while (j != i && piece[j] == piece[i]) j = (j + 1) % n;
    const auto& other = data.sequences[j];
    const std::vector<float> of = fit_rows(other.features, other.steps, q.steps, data.features.dim());
    const std::vector<float> po = predict(m, of.data(), q.steps);
    std::string why;
    const std::vector<ScoreNote> notes = score_of(o.takes, piece[i], q, data.features, instrument, why);
    if (notes.empty() && p.no_score_why.empty()) p.no_score_why = why;
    accumulate(p, q, pred[i], m, po, notes, instrument);
    const double w = double(q.steps) / total_steps;
    add_lag_curve(ev.corr_pred, pred[i], q.keypoints, q.steps, w);
    add_lag_curve(ev.corr_auto, q.keypoints, q.keypoints, q.steps, w);
    add_lag_curve(ev.corr_other, fit_rows(other.keypoints, other.steps, q.steps, 100), q.keypoints, q.steps, w);
    ev.music_std += motion_std(pred[i], q.steps) * w;
  }
  for (Piece& p : ev.pieces) pool(ev.total, p), finish(p);
  ev.total.name = "all pieces";
  finish(ev.total);
  const Piece& all = ev.total;

  // Fig. 7: inputs never heard in training, 60 s each.
  struct Untrained {
    std::string name;
    double std = 0;
    bool is_noise = false;
    std::vector<float> pred;
  };
  std::vector<Untrained> untrained;
  for (UntrainedInput& u : untrained_inputs(60, 7)) {
    const std::vector<float> f = features_of(std::move(u.samples), m.features);
    const int64_t T = static_cast<int64_t>(f.size() / m.features.dim());
    Untrained x{u.name, 0, u.is_noise, predict(m, f.data(), T)};
    x.std = motion_std(x.pred, T);
    untrained.push_back(std::move(x));
  }
  if (!o.speech.empty()) {
    const Audio a = load_audio(o.speech);
    const std::vector<float> f = features::compute(m.features, a.samples.data(), static_cast<int64_t>(a.samples.size()));
    const int64_t T = static_cast<int64_t>(f.size() / m.features.dim());
    Untrained x{"speech (" + fs::path(o.speech).filename().string() + ")", 0, false, predict(m, f.data(), T)};
    x.std = motion_std(x.pred, T);
    untrained.push_back(std::move(x));
  }
  double worst_noise = 0;
  for (const Untrained& u : untrained)
    if (u.is_noise) worst_noise = std::max(worst_noise, u.std / ev.music_std);

  // Fig. 8 as the paper reads it.
  const auto& cp = ev.corr_pred;
  const int peak = static_cast<int>(std::max_element(cp.begin(), cp.end()) - cp.begin()) - kMaxLag;
  const double sync_ms = peak * 1000.0 / 96;
  int above_other = 0, band = 0;
  for (int l = -10; l <= 10; ++l) ++band, above_other += cp[l + kMaxLag] > ev.corr_other[l + kMaxLag];
  const double edge_pred = 0.5 * (cp.front() + cp.back()), edge_auto = 0.5 * (ev.corr_auto.front() + ev.corr_auto.back());
  const bool fig8_met = std::abs(sync_ms) <= 100 && above_other == band;

  // Plots.
  auto plot = [&](const std::string& file, const std::vector<draw::Line>& lines, const std::string& title,
                  const std::string& xlabel, const std::string& ylabel, double lo = 0, double hi = 0) {
    draw::PlotOptions po;
    po.title = title, po.xlabel = xlabel, po.ylabel = ylabel, po.band_lo = lo, po.band_hi = hi;
    draw::write_plot_png((fs::path(o.out) / file).string(), lines, po);
  };
  auto lag_line = [&](const std::vector<double>& c, uint32_t color, const std::string& label) {
    draw::Line l;
    l.color = color, l.label = label;
    for (int k = -kMaxLag; k <= kMaxLag; ++k) l.x.push_back(k * 1000.0 / 96), l.y.push_back(c[k + kMaxLag]);
    return l;
  };
  plot("fig8_sync.png", {lag_line(ev.corr_auto, 0xD02020, "TRUTH AUTOCORRELATION"), lag_line(cp, 0x10A010, "PREDICTION VS TRUTH"),
                         lag_line(ev.corr_other, 0x808080, "OTHER MUSIC TRUTH")},
       "FIG. 8: CORRELATION WITH THE TRUTH AGAINST LAG", "MS", "R", -100, 100);
  auto coeff = [&](const float* k) {
    double v = 0;
    for (int j = 0; j < 100; ++j) v += (k[j] - m.pca_mean[j]) * m.pca_components[j];
    return v;
  };
  auto trace = [&](const float* k, int64_t T, uint32_t color, const std::string& label, auto&& value) {
    draw::Line l;
    l.color = color, l.label = label;
    for (int64_t t = 0; t < std::min<int64_t>(T, 96 * 20); t += 2) l.x.push_back(t / 96.0), l.y.push_back(value(k + t * 100));
    return l;
  };
  const auto& q0 = data.sequences[0];
  plot("fig6_pca.png", {trace(q0.keypoints.data(), q0.steps, 0xD02020, "TRUTH", coeff), trace(pred[0].data(), q0.steps, 0x10A010, "PREDICTION", coeff)},
       "PCA COEFFICIENT 1", "SECONDS", "PX");
  {
    std::vector<draw::Line> lines = {trace(pred[0].data(), q0.steps, 0x10A010, "MUSIC", coeff)};
    const uint32_t colors[] = {0x2060D0, 0xE07000, 0x8B4513, 0x9040C0, 0x00A0A0, 0x000000, 0xC0A000};
    for (size_t u = 0; u < untrained.size(); ++u)
      lines.push_back(trace(untrained[u].pred.data(), static_cast<int64_t>(untrained[u].pred.size() / 100), colors[u % 7], untrained[u].name, coeff));
    plot("fig7_untrained.png", lines, "FIG. 7: PCA COEFFICIENT 1, MUSIC AND UNTRAINED INPUTS", "SECONDS", "PX");
  }
  // Per piece: the wrists' x over the first 20 s of its first sequence.
  for (const Piece& p : ev.pieces) {
    size_t i = 0;
    while (piece[i] != p.name) ++i;
    const auto& q = data.sequences[i];
    auto wx = [](int point) { return [point](const float* k) { return double(k[2 * point]); }; };
    plot("piece_" + p.name + ".png",
         {trace(q.keypoints.data(), q.steps, 0xD02020, "TRUE RIGHT WRIST X", wx(kRightWrist)),
          trace(pred[i].data(), q.steps, 0x10A010, "PREDICTED RIGHT WRIST X", wx(kRightWrist)),
          trace(q.keypoints.data(), q.steps, 0xF08080, "TRUE LEFT WRIST X", wx(kLeftWrist)),
          trace(pred[i].data(), q.steps, 0x60C060, "PREDICTED LEFT WRIST X", wx(kLeftWrist))},
         "WRISTS: " + p.name, "SECONDS", "PX");
  }
  {
    draw::Line model, own, train_mean;
    model.color = 0x10A010, model.label = "MODEL", own.color = 0xD02020, own.label = "OWN MEAN POSE";
    train_mean.color = 0x808080, train_mean.label = "TRAINING MEAN POSE";
    for (size_t k = 0; k < ev.pieces.size(); ++k) {
      model.x.push_back(k + 1.0), model.y.push_back(ev.pieces[k].model);
      own.x.push_back(k + 1.0), own.y.push_back(ev.pieces[k].own_mean);
      train_mean.x.push_back(k + 1.0), train_mean.y.push_back(ev.pieces[k].mean_pose);
    }
    plot("summary_error.png", {model, own, train_mean}, "ERROR PER PIECE (PIECES IN TABLE ORDER)", "PIECE", "PX");
  }
  write_skeleton_video((fs::path(o.out) / "skeleton.mp4").string(), pred[0], q0.keypoints, q0.steps, o.video_audio,
                       o.video_seconds);

  // The report.
  const double headline = all.model / all.stronger();
  struct Check {
    std::string what, value, target;
    bool met;
  };
  std::vector<Check> checks = {
      {"test error / stronger baseline", f2(headline), "<= 0.70", headline <= 0.7},
      {"right wrist correlation", f2(all.right.planar), ">= 0.70", all.right.planar >= 0.7},
      {"left wrist correlation", f2(all.left.planar), ">= 0.70", all.left.planar >= 0.7},
  };
  if (instrument == "violin") {
    checks.push_back({"bow-change F1 (the model's right wrist)", all.has_score ? f2(all.bow.f1) : "n/a", ">= 0.60",
                      all.has_score && all.bow.f1 >= 0.6});
    if (all.has_score && all.planned_bow.truth) {
      checks.push_back({"bow-change F1 (the bake's bow, planned from the sound)", f2(all.planned_bow.f1), ">= 0.60",
                        all.planned_bow.f1 >= 0.6});
      checks.push_back({"right wrist correlation (bowed as the bake bows it)", f2(all.bowed_right), ">= 0.70",
                        all.bowed_right >= 0.7});
    }
  } else
    checks.push_back({"onsets within one key width", all.has_score ? pct(all.keys.within_one) : "n/a", ">= 50 %",
                      all.has_score && all.keys.within_one >= 0.5});
  checks.push_back({"jerk ratio", f2(all.jerk), "0.5 - 2", all.jerk >= 0.5 && all.jerk <= 2});
  checks.push_back({"Fig. 8 as the paper reads it", "peak " + f2(sync_ms) + " ms, above other music at " +
                    std::to_string(above_other) + "/" + std::to_string(band) + " lags within +-100 ms",
                    "peak within +-100 ms, above other music", fig8_met});
  checks.push_back({"Fig. 7: worst noise / music spread", f2(worst_noise), "<= 0.20", worst_noise <= 0.2});

  std::string md = "# " + o.title + "\n\n";
  md += "Written by `a2b eval` from the held-out dataset `" + o.test + "` (" + std::to_string(n) + " sequences, " +
        std::to_string(ev.pieces.size()) + " pieces, " + f2(total_steps / 96.0 / 60) + " min at 96 Hz)" +
        (o.takes.empty() ? "" : " and its takes `" + o.takes + "`") +
        ". Every number is defined in `docs/metrics.md`. Error: the paper's, per frame the RMS over the "
        "keypoint coordinates in pixels of the 1920 x 1080 frame, averaged over frames. " +
        (o.smoothing_hz > 0 ? "The prediction is the model's 96 Hz output smoothed as `a2b bake` smooths it (zero-phase "
                              "low-pass at " + f2(o.smoothing_hz) + " Hz, --smoothing).\n\n"
                            : std::string("The prediction is the model's raw 96 Hz output, before the smoothing `a2b "
                                          "bake` applies.\n\n"));
  if (!o.note.empty()) md += o.note + "\n\n";
  md += "## Summary\n\nFinal model `" + fs::path(rows[0].spec.path).filename().string() + "`: " + f2(all.model) +
        " px; the stronger baseline (" + (all.own_mean <= all.mean_pose ? "each piece's own mean pose" : "the training mean pose") +
        ") " + f2(all.stronger()) + " px.\n\n| check | value | target | |\n|---|---:|---|---|\n";
  std::string missed;
  for (const Check& c : checks) {
    md += "| " + c.what + " | " + c.value + " | " + c.target + " | " + verdict(c.met) + " |\n";
    if (!c.met) missed += (missed.empty() ? "" : "; ") + c.what + " " + c.value + " (target " + c.target + ")";
  }
  md += "\n" + (missed.empty() ? std::string("All targets met.") : "Not met: " + missed + ".") + "\n\n";
  int worse = 0;
  std::string worse_list;
  for (const Piece& p : ev.pieces)
    if (p.model >= p.stronger()) ++worse, worse_list += (worse_list.empty() ? "" : ", ") + p.name;
  md += "Pieces where the model is no better than a performer holding a mean pose: " + std::to_string(worse) + " of " +
        std::to_string(ev.pieces.size()) + (worse ? " (" + worse_list + ")" : "") + ".\n\n";

  md += "## Test error (paper Tables 1-2)\n\n| model | test error, px | x stronger baseline | x training mean pose | x other piece | trained with | file |\n"
        "|---|---:|---:|---:|---:|---|---|\n";
  for (const Row& r : rows)
    md += "| " + r.spec.name + " | " + f2(r.px) + " | " + f2(r.px / all.stronger()) + " | " + f2(r.px / all.mean_pose) + " | " +
          f2(r.px / all.other) + " | " + setting_of(r.model) + " | `" + fs::path(r.spec.path).filename().string() + "` |\n";
  md += "| baseline: training mean pose | " + f2(all.mean_pose) + " | " + f2(all.mean_pose / all.stronger()) + " | 1.00 | " +
        f2(all.mean_pose / all.other) + " | the final model's PCA mean | |\n";
  md += "| baseline: own mean pose | " + f2(all.own_mean) + " | " + f2(all.own_mean / all.stronger()) + " | " +
        f2(all.own_mean / all.mean_pose) + " | " + f2(all.own_mean / all.other) + " | each piece's truth averaged over the piece | |\n";
  md += "| baseline: another piece's audio | " + f2(all.other) + " | " + f2(all.other / all.stronger()) + " | " +
        f2(all.other / all.mean_pose) + " | 1.00 | the final model | |\n";
  if (instrument == "violin")
    md += "| reference: the truth without the bow's direction | " + f2(all.blind) + " | " + f2(all.blind / all.stronger()) +
          " | " + f2(all.blind / all.mean_pose) + " | " + f2(all.blind / all.other) +
          " | the truth, the right hand's travel along the bow held at its mean | |\n";
  if (instrument == "violin" && all.has_score && all.planned_bow.truth)
    md += "| final, bowed as the bake bows it | " + f2(all.bowed) + " | " + f2(all.bowed / all.stronger()) + " | " +
          f2(all.bowed / all.mean_pose) + " | " + f2(all.bowed / all.other) +
          " | the final model, its right hand's travel along the bow the bow planned from the sound | |\n";
  md += "\n";
  if (instrument == "violin")
    md += "The reference is the truth with one thing taken out: which way the bow travels. Its right hand's travel "
          "along the bow is held at the piece's mean, and it moves across the bow (string crossings) as the truth does; "
          "every other point is the truth's. A down-bow and an up-bow sound alike, so no model that hears only the "
          "sound does much better than this: its error is " + f2(all.blind / all.stronger()) + "x the stronger baseline and its right "
          "wrist's planar correlation " + f2(all.blind_right) + " (docs/metrics.md).\n\n";
  if (instrument == "violin" && all.has_score && all.planned_bow.truth)
    md += "A bake does not draw the bow where the model's right wrist goes: it plans the bows from the recording's "
          "onsets and slides the bow through the right hand by that plan (docs/metrics.md, \"bowed as the bake bows it\"). "
          "Its bow changes fall nearer the truth's (F1 " + f2(all.planned_bow.f1) + " against the model's " +
          f2(all.bow.f1) + "), but which way each bow goes is the plan's guess, so the right arm as the bake moves it "
          "is " + f2(all.bowed) + " px from the truth with a right-wrist correlation of " + f2(all.bowed_right) +
          ", against the model's " + f2(all.model) + " px and " + f2(all.right.planar) + ".\n\n";

  md += "## Per piece (final model)\n\n| piece | minutes | model, px | training mean pose, px | own mean pose, px | other piece, px | "
        "x stronger baseline | right wrist r | left wrist r | jerk ratio | ";
  md += instrument == "violin" ? "bow-change F1 | on the string | fingerboard error, px |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"
                               : "onset distance, keys | onsets within 1 key |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  auto piece_row = [&](const Piece& p) {
    std::string s = "| " + p.name + " | " + f2(p.steps / 96.0 / 60) + " | " + f2(p.model) + " | " + f2(p.mean_pose) + " | " +
                    f2(p.own_mean) + " | " + f2(p.other) + " | " + f2(p.model / p.stronger()) + " | " + f2(p.right.planar) + " | " +
                    f2(p.left.planar) + " | " + f2(p.jerk) + " | ";
    if (instrument == "violin")
      s += (p.has_score ? f2(p.bow.f1) + " | " + pct(p.strings.prediction) : std::string("n/a | n/a")) + " | " + f2(p.fingerboard) + " |\n";
    else
      s += p.has_score ? f2(p.keys.mean_key_widths) + " | " + pct(p.keys.within_one) + " |\n" : std::string("n/a | n/a |\n");
    return s;
  };
  for (const Piece& p : ev.pieces) md += piece_row(p);
  md += piece_row(all) + "\n";
  std::string missing_scores;
  for (const Piece& p : ev.pieces)
    if (!p.has_score) missing_scores += (missing_scores.empty() ? "" : "; ") + p.name + ": " + p.no_score_why;
  if (!missing_scores.empty()) md += "No score metrics for: " + missing_scores + ".\n\n";
  md += "Plots per piece: the wrists' x, truth and prediction, over the first 20 s: ";
  for (const Piece& p : ev.pieces) md += "[" + p.name + "](piece_" + p.name + ".png) ";
  md += "\n\n![error per piece](summary_error.png)\n\n";

  md += "## Per body part (final model against each piece's own mean pose)\n\n| part | model, px | own mean pose, px | x own mean pose |\n|---|---:|---:|---:|\n";
  for (int i = 0; i < kNumParts; ++i)
    md += std::string("| ") + part_name(kParts[i]) + " | " + f2(all.part_model[i]) + " | " + f2(all.part_own[i]) + " | " +
          f2(all.part_model[i] / all.part_own[i]) + " |\n";
  md += "\n## Wrist tracking and smoothness\n\n| | x | y | mean of x and y | planar (the check's) |\n|---|---:|---:|---:|---:|\n";
  md += "| right wrist correlation | " + f2(all.right.x) + " | " + f2(all.right.y) + " | " + f2(all.right.mean) + " | " +
        f2(all.right.planar) + " |\n";
  md += "| left wrist correlation | " + f2(all.left.x) + " | " + f2(all.left.y) + " | " + f2(all.left.mean) + " | " +
        f2(all.left.planar) + " |\n\n";
  md += "Planar: the correlation of the wrist's 2D displacements from its mean, each axis counted by how far the "
        "wrists move along it; the mean of x and y was the check until session 9 (docs/metrics.md).\n\n";
  md += "Jerk ratio (mean |third difference| of the prediction over the truth's): " + f2(all.jerk) + ".\n\n";
  if (instrument == "violin") {
    md += "## Violin: bow, string, fingerboard\n\n";
    md += all.has_score
              ? "Bow changes: " + std::to_string(all.bow.truth) + " in the truth, " + std::to_string(all.bow.predicted) +
                    " predicted, " + std::to_string(all.bow.matched) + " matched within +-3 frames at 24 fps: precision " +
                    f2(all.bow.precision) + ", recall " + f2(all.bow.recall) + ", F1 " + f2(all.bow.f1) +
                    ". On the string the note is played on: " + pct(all.strings.prediction) + " of " +
                    std::to_string(all.strings.steps) + " steps with a note (the truth itself by the same rule: " +
                    pct(all.strings.truth) + "; the piece's own mean pose, a bow held at one angle: " + pct(all.strings_still) + "). "
              : std::string("No score was given (--takes): bow-change F1 and the string share are not computed. ");
    md += "Left wrist along the fingerboard: " + f2(all.fingerboard) + " px mean error.\n\n";
    if (all.has_score && all.planned_bow.truth)
      md += "The bake's bow is planned from the sound (motion/bowing.h: a stroke per onset, alternating; the model's "
            "right hand, which cannot tell a down-bow from an up-bow, sets only the string): its bow changes against "
            "the same truth, " + std::to_string(all.planned_bow.predicted) + " planned, " +
            std::to_string(all.planned_bow.matched) + " matched: precision " + f2(all.planned_bow.precision) +
            ", recall " + f2(all.planned_bow.recall) + ", F1 " + f2(all.planned_bow.f1) + ".\n\n";
  } else {
    md += "## Piano: fingertips at the onsets\n\n";
    md += all.has_score
              ? "At " + std::to_string(all.keys.onsets) + " onsets the nearest fingertip of the hand that plays the note is " +
                    f2(all.keys.mean_key_widths) + " white-key widths from the key on average; " + pct(all.keys.within_one) +
                    " are within one key width (the truth itself against the same keys: " + f2(all.keys.truth_mean_key_widths) +
                    " key widths, " + pct(all.keys.truth_within_one) + " within one).\n\n"
              : std::string("No score was given (--takes): the onset metric is not computed.\n\n");
  }
  md += "## Fig. 7: inputs never heard in training\n\nThe final model fed 60 s of each input (RMS-normalised as any input "
        "is). Spread: the standard deviation over time of the predicted keypoints, mean over coordinates; on the test "
        "pieces' music " + f2(ev.music_std) + " px.\n\n| input | spread, px | / music | target |\n|---|---:|---:|---|\n";
  for (const Untrained& u : untrained)
    md += "| " + u.name + " | " + f2(u.std) + " | " + f2(u.std / ev.music_std) + " | " +
          (u.is_noise ? std::string("<= 0.20: ") + verdict(u.std <= 0.2 * ev.music_std) : std::string("(no target)")) + " |\n";
  md += "\n![untrained inputs](fig7_untrained.png)\n\n";
  md += "## Fig. 8: correlation against lag\n\nThe correlation with the truth as the signal is shifted against it (+-500 ms; "
        "shaded: the +-100 ms the paper accepts), for the prediction, for the truth itself (its autocorrelation) and for "
        "the truth of other music (the next piece's, cut or repeated to length). The prediction's curve peaks at " +
        f2(sync_ms) + " ms (r = " + f2(cp[peak + kMaxLag]) + "; at 0 ms r = " + f2(cp[kMaxLag]) + "). It lies above other "
        "music's (r = " + f2(ev.corr_other[kMaxLag]) + " at 0 ms) at " + std::to_string(above_other) + " of the " +
        std::to_string(band) + " lags within +-100 ms and below the truth's autocorrelation; from its peak to +-500 ms it falls by " +
        f2(cp[peak + kMaxLag] - edge_pred) + ", the autocorrelation by " + f2(1 - edge_auto) + ". The paper reads the "
        "figure so: the prediction's curve peaks near 0 ms and stays above other music's. Verdict: " + verdict(fig8_met) +
        ".\n\n![sync](fig8_sync.png)\n\n";
  md += "## Fig. 6: first PCA coefficient\n\nThe first 20 s of `" + q0.name + "`: truth red, prediction green.\n\n![pca](fig6_pca.png)\n\n";
  md += "## Video\n\n`skeleton.mp4`: the first " + f2(std::min<double>(o.video_seconds, q0.steps / 96.0)) + " s of `" + q0.name +
        "`, prediction green over truth red, with the audio.\n";
  AtomicFile f((fs::path(o.out) / "report.md").string());
  f.write(md);
  f.commit();
  return {all.model, all.mean_pose, all.own_mean, all.other, worst_noise, sync_ms};
}

}  // namespace a2b::eval
