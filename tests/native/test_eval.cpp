// The evaluation's musical metrics (eval/metrics.h, docs/metrics.md) on
// constructed motion whose answers are known: a perfect prediction, a
// constant, a prediction shifted by k frames, a bow reversed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "eval/eval.h"
#include "eval/inputs.h"
#include "eval/metrics.h"

namespace a2b::eval {
namespace {

using Keypoints = std::vector<float>;

void set(Keypoints& k, int64_t t, int point, double x, double y) {
  k[t * 100 + 2 * point] = static_cast<float>(x), k[t * 100 + 2 * point + 1] = static_cast<float>(y);
}

// A triangle wave of period `period` frames (24 fps) sampled at 96 Hz: it
// reverses at frames period/2, period, 3·period/2, …
double triangle(int64_t step, int period) {
  const double f = std::fmod(step / 4.0, period) / period;
  return f < 0.5 ? 4 * f - 1 : 3 - 4 * f;
}

// A violinist's truth: the right wrist bows along a slanted axis (±150 px,
// reversing every 12 frames), the left wrist slides along the neck, the
// right hand's angle says the string (G 0.0 rad … E 0.6 rad).
struct Violin {
  int64_t T = 96 * 20;
  Keypoints k = Keypoints(size_t(T) * 100, 0.f);
  std::vector<int> string;
  Violin() {
    const double ax = std::cos(0.3), ay = std::sin(0.3);
    for (int64_t t = 0; t < T; ++t) {
      for (int i = 0; i < 50; ++i) set(k, t, i, 900 + 3 * i + 20 * std::sin(t / 50.0 + i), 500 + 2 * i);
      const double s = 150 * triangle(t, 24);
      set(k, t, kRightWrist, 700 + s * ax, 600 + s * ay);
      set(k, t, kLeftWrist, 1200 + 60 * std::sin(t / 120.0), 450 + 20 * std::sin(t / 120.0));
      const int str = static_cast<int>((t / 96) % 4);
      string.push_back(str);
      const double a = 0.2 * str;
      set(k, t, kRightHandBase, 700, 600);
      set(k, t, kRightHandBase + 9, 700 + 40 * std::cos(a), 600 + 40 * std::sin(a));
    }
  }
};

Keypoints shifted(const Keypoints& k, int64_t T, int64_t steps) {
  Keypoints out(k.size());
  for (int64_t t = 0; t < T; ++t) {
    const int64_t s = std::clamp<int64_t>(t - steps, 0, T - 1);
    std::copy_n(k.begin() + s * 100, 100, out.begin() + t * 100);
  }
  return out;
}

Keypoints constant(const Keypoints& k, int64_t T) { return own_mean_pose(k.data(), T); }

TEST(EvalMetrics, PartErrorSeparatesTheParts) {
  Violin v;
  Keypoints p = v.k;
  for (int64_t t = 0; t < v.T; ++t)
    for (int i : points_of(Part::right_hand)) p[t * 100 + 2 * i] += 3, p[t * 100 + 2 * i + 1] += 4;
  EXPECT_DOUBLE_EQ(part_error(v.k.data(), v.k.data(), v.T, Part::all), 0);
  EXPECT_NEAR(part_error(p.data(), v.k.data(), v.T, Part::right_hand), std::sqrt(12.5), 1e-4);
  EXPECT_NEAR(part_error(p.data(), v.k.data(), v.T, Part::body), 0, 1e-6);
  EXPECT_NEAR(part_error(p.data(), v.k.data(), v.T, Part::left_hand), 0, 1e-6);
  EXPECT_NEAR(part_error(p.data(), v.k.data(), v.T, Part::fingers), std::sqrt(12.5 * 20 / 40), 1e-4);
  EXPECT_NEAR(part_error(p.data(), v.k.data(), v.T, Part::all), std::sqrt(25.0 * 21 / 100), 1e-4);
  EXPECT_EQ(points_of(Part::body).size(), 8u);
  EXPECT_EQ(points_of(Part::fingers).size(), 40u);
  // The right hand moved whole: its wrist point is off by 5 px, its shape is right.
  EXPECT_NEAR(part_error(p.data(), v.k.data(), v.T, Part::hand_wrists), std::sqrt(25.0 / 2 / 2), 1e-4);
  EXPECT_NEAR(part_error(p.data(), v.k.data(), v.T, Part::finger_shapes), 0, 1e-5);
}

TEST(EvalMetrics, FingerShapesAreTakenFromEachHandsOwnWrist) {
  Violin v;
  Keypoints p = v.k;
  // The left hand's index fingertip (hand point 8) 6 px to the side, nothing else.
  const int tip = kLeftHandBase + 8;
  for (int64_t t = 0; t < v.T; ++t) p[t * 100 + 2 * tip] += 6;
  EXPECT_NEAR(part_error(p.data(), v.k.data(), v.T, Part::finger_shapes), std::sqrt(36.0 / 80), 1e-4);
  EXPECT_NEAR(part_error(p.data(), v.k.data(), v.T, Part::hand_wrists), 0, 1e-6);
  // The left wrist point alone 6 px off: every left finger point is 6 px off from it.
  Keypoints q = v.k;
  for (int64_t t = 0; t < v.T; ++t) q[t * 100 + 2 * kLeftHandBase] += 6;
  EXPECT_NEAR(part_error(q.data(), v.k.data(), v.T, Part::finger_shapes), std::sqrt(36.0 * 20 / 80), 1e-4);
  EXPECT_NEAR(part_error(q.data(), v.k.data(), v.T, Part::hand_wrists), std::sqrt(36.0 / 4), 1e-4);
}

TEST(EvalMetrics, OwnMeanPoseIsThePieceHeldStill) {
  Violin v;
  const Keypoints m = constant(v.k, v.T);
  for (int64_t t = 1; t < v.T; ++t) EXPECT_EQ(m[t * 100 + 9], m[9]);
  // Still in the right place: its error is the truth's spread about its mean, below any other constant's.
  Keypoints off = m;
  for (float& x : off) x += 5;
  EXPECT_LT(part_error(m.data(), v.k.data(), v.T, Part::all), part_error(off.data(), v.k.data(), v.T, Part::all));
}

TEST(EvalMetrics, WristTrackingPerfectConstantShiftedReversed) {
  Violin v;
  EXPECT_NEAR(wrist_tracking(v.k.data(), v.k.data(), v.T, kRightWrist).mean, 1, 1e-9);
  EXPECT_EQ(wrist_tracking(constant(v.k, v.T).data(), v.k.data(), v.T, kRightWrist).mean, 0);
  // Shifted by half the bowing period (12 frames = 48 steps): the triangle is inverted.
  EXPECT_LT(wrist_tracking(shifted(v.k, v.T, 48).data(), v.k.data(), v.T, kRightWrist).mean, -0.95);
  // Shifted by 2 frames: still close.
  EXPECT_GT(wrist_tracking(shifted(v.k, v.T, 8).data(), v.k.data(), v.T, kRightWrist).mean, 0.6);
  // The bow reversed: the wrist mirrored about its mean along the bow.
  Keypoints r = v.k;
  const Axis bow = principal_axis(v.k.data(), v.T, kRightWrist);
  const std::vector<double> s = along(v.k.data(), v.T, kRightWrist, bow);
  double mean = 0;
  for (double x : s) mean += x / v.T;
  for (int64_t t = 0; t < v.T; ++t) {
    r[t * 100 + 2 * kRightWrist] -= static_cast<float>(2 * (s[t] - mean) * bow.x);
    r[t * 100 + 2 * kRightWrist + 1] -= static_cast<float>(2 * (s[t] - mean) * bow.y);
  }
  const Tracking rev = wrist_tracking(r.data(), v.k.data(), v.T, kRightWrist);
  EXPECT_NEAR(rev.x, -1, 1e-6);
  EXPECT_NEAR(rev.y, -1, 1e-6);
  EXPECT_NEAR(rev.planar, -1, 1e-6);
  // Reversal times do not change when the bow's direction does: bow-change F1 stays 1.
  EXPECT_NEAR(bow_change_f1(r.data(), v.k.data(), v.T).f1, 1, 1e-9);
}

// A wrist that runs 60 px along x and wobbles 4 px in y: a prediction that
// follows the run and not the wobble tracks it (planar r near 1), though its y
// correlation is 0 and the mean of the two axes 0.5.
TEST(EvalMetrics, PlanarWristCorrelationCountsEachAxisByItsMotion) {
  const int64_t T = 960;
  Keypoints truth(size_t(T) * 100, 0.f), pred = truth;
  for (int64_t t = 0; t < T; ++t) {
    const double run = 60 * std::sin(2 * M_PI * t / 300.0), wobble = 4 * std::sin(2 * M_PI * t / 37.0);
    truth[t * 100 + 2 * kRightWrist] = static_cast<float>(900 + run);
    truth[t * 100 + 2 * kRightWrist + 1] = static_cast<float>(700 + wobble);
    pred[t * 100 + 2 * kRightWrist] = static_cast<float>(905 + run);
    pred[t * 100 + 2 * kRightWrist + 1] = static_cast<float>(700 + 4 * std::cos(2 * M_PI * t / 53.0));
  }
  const Tracking r = wrist_tracking(pred.data(), truth.data(), T, kRightWrist);
  EXPECT_NEAR(r.x, 1, 1e-6);
  EXPECT_NEAR(r.y, 0, 0.05);
  EXPECT_NEAR(r.mean, 0.5, 0.03);
  // Σ p·g / √(Σ|p|² Σ|g|²) with the y terms nearly uncorrelated: 3600 / (3600 + 16) each side.
  EXPECT_NEAR(r.planar, 3600.0 / (3600 + 16), 0.01);
  EXPECT_NEAR(wrist_tracking(truth.data(), truth.data(), T, kRightWrist).planar, 1, 1e-9);
  EXPECT_EQ(wrist_tracking(constant(truth, T).data(), truth.data(), T, kRightWrist).planar, 0);
}

TEST(EvalMetrics, WithoutBowDirectionKeepsAllButTheBowsTravel) {
  // The bow drawn along (cos 0.3, sin 0.3), 150 px; the string crossings 30 px
  // across it; the right hand carried by the wrist; every other point moving on its own.
  const int64_t T = 960;
  const double ux = std::cos(0.3), uy = std::sin(0.3);
  Keypoints truth(size_t(T) * 100, 0.f);
  for (int64_t t = 0; t < T; ++t) {
    const double bow = 150 * triangle(t, 24), across = 30 * std::sin(2 * M_PI * t / 400.0);
    for (int i = 0; i < 50; ++i) set(truth, t, i, 900 + 3 * i + 20 * std::sin(t / 50.0 + i), 500 + 2 * i);
    for (int i : {kRightWrist, kRightHandBase, kRightHandBase + 20})
      set(truth, t, i, 700 + 5 * i + bow * ux - across * uy, 600 + bow * uy + across * ux);
  }
  const Keypoints blind = without_bow_direction(truth.data(), T);
  const Axis axis = principal_axis(truth.data(), T, kRightWrist);
  const std::vector<double> along_blind = along(blind.data(), T, kRightWrist, axis);
  const std::vector<double> across_truth = along(truth.data(), T, kRightWrist, {-axis.y, axis.x});
  const std::vector<double> across_blind = along(blind.data(), T, kRightWrist, {-axis.y, axis.x});
  const auto [lo, hi] = std::minmax_element(along_blind.begin(), along_blind.end());
  EXPECT_LT(*hi - *lo, 1e-3);  // no travel along the bow is left
  for (int64_t t = 0; t < T; ++t) EXPECT_NEAR(across_blind[t], across_truth[t], 1e-3);
  for (int64_t t = 0; t < T; t += 7) {
    for (int c = 0; c < 2; ++c) {  // the hand keeps its place on the wrist
      const size_t wrist = t * 100 + 2 * kRightWrist + c, tip = t * 100 + 2 * (kRightHandBase + 20) + c;
      EXPECT_NEAR(blind[tip] - blind[wrist], truth[tip] - truth[wrist], 1e-3);
    }
    for (int i : {0, 3, kLeftWrist, kLeftHandBase + 5})  // the rest is the truth
      EXPECT_EQ(blind[t * 100 + 2 * i], truth[t * 100 + 2 * i]);
  }
  // What tracking is left is the string crossings': r = σ_across / √(σ_across² + σ_along²).
  double along_var = 0, across_var = 0;
  const std::vector<double> along_truth = along(truth.data(), T, kRightWrist, axis);
  const double ma = std::accumulate(along_truth.begin(), along_truth.end(), 0.0) / T;
  const double mc = std::accumulate(across_truth.begin(), across_truth.end(), 0.0) / T;
  for (int64_t t = 0; t < T; ++t)
    along_var += (along_truth[t] - ma) * (along_truth[t] - ma), across_var += (across_truth[t] - mc) * (across_truth[t] - mc);
  EXPECT_NEAR(wrist_tracking(blind.data(), truth.data(), T, kRightWrist).planar,
              std::sqrt(across_var / (across_var + along_var)), 1e-3);
}

TEST(EvalMetrics, WithPlannedBowMovesTheRightHandByThePlan) {
  // A prediction whose right wrist wanders along the bow and across it, and a
  // plan of bows from s = 0.2 to 0.8 and back: the result's right wrist travels
  // along the bow by the plan's (s − mean s) · 475 px toward the tip (left and
  // down, 25.5° below the horizontal), keeps the prediction's movement across
  // the bow, and carries its hand; every other point stays the prediction's.
  const int64_t T = 960;
  const double angle = 25.5 * M_PI / 180, ux = -std::cos(angle), uy = std::sin(angle);
  Keypoints pred(size_t(T) * 100, 0.f);
  std::vector<float> planned(T);
  for (int64_t t = 0; t < T; ++t) {
    planned[t] = static_cast<float>(0.2 + 0.6 * triangle(t, 48));
    const double wander = 40 * std::sin(t / 30.0), across = 25 * std::cos(t / 70.0);
    for (int i = 0; i < 50; ++i) set(pred, t, i, 900 + 3 * i + 20 * std::sin(t / 50.0 + i), 500 + 2 * i);
    for (int i : {kRightWrist, kRightHandBase, kRightHandBase + 20})
      set(pred, t, i, 700 + 5 * i + wander * ux - across * uy, 600 + wander * uy + across * ux);
  }
  const Keypoints bowed = with_planned_bow(pred.data(), T, planned);
  const std::vector<double> a_bowed = along(bowed.data(), T, kRightWrist, {ux, uy});
  const std::vector<double> a_pred = along(pred.data(), T, kRightWrist, {ux, uy});
  const std::vector<double> c_bowed = along(bowed.data(), T, kRightWrist, {-uy, ux});
  const std::vector<double> c_pred = along(pred.data(), T, kRightWrist, {-uy, ux});
  const double mean_pred = std::accumulate(a_pred.begin(), a_pred.end(), 0.0) / T;
  const double mean_plan = std::accumulate(planned.begin(), planned.end(), 0.0) / T;
  for (int64_t t = 0; t < T; t += 5) {
    EXPECT_NEAR(a_bowed[t], mean_pred + (planned[t] - mean_plan) * 475, 1e-2);
    EXPECT_NEAR(c_bowed[t], c_pred[t], 1e-2);
    for (int c = 0; c < 2; ++c) {  // the hand keeps its place on the wrist
      const size_t wrist = t * 100 + 2 * kRightWrist + c, tip = t * 100 + 2 * (kRightHandBase + 20) + c;
      EXPECT_NEAR(bowed[tip] - bowed[wrist], pred[tip] - pred[wrist], 1e-3);
    }
    for (int i : {0, 3, kLeftWrist, kLeftHandBase + 5})
      EXPECT_EQ(bowed[t * 100 + 2 * i], pred[t * 100 + 2 * i]);
  }
  EXPECT_EQ(with_planned_bow(pred.data(), T, {}), pred);  // no plan: the prediction
}

TEST(EvalMetrics, JerkRatio) {
  Violin v;
  EXPECT_NEAR(jerk_ratio(v.k.data(), v.k.data(), v.T), 1, 1e-12);
  EXPECT_EQ(jerk_ratio(constant(v.k, v.T).data(), v.k.data(), v.T), 0);
  EXPECT_NEAR(jerk_ratio(shifted(v.k, v.T, 20).data(), v.k.data(), v.T), 1, 0.02);  // the same motion, later
  Keypoints doubled = v.k;
  for (int64_t t = 0; t < v.T; ++t)
    for (int j = 0; j < 100; ++j) doubled[t * 100 + j] = 2 * v.k[t * 100 + j] - v.k[j];
  EXPECT_NEAR(jerk_ratio(doubled.data(), v.k.data(), v.T), 2, 1e-4);
  // Third difference of t³ is 6.
  Keypoints cubic(size_t(10) * 100);
  for (int64_t t = 0; t < 10; ++t)
    for (int j = 0; j < 100; ++j) cubic[t * 100 + j] = static_cast<float>(t * t * t);
  EXPECT_NEAR(mean_jerk(cubic.data(), 10), 6, 1e-9);
}

TEST(EvalMetrics, Fig8CorrelationAgainstLag) {
  Violin v;
  // The truth's autocorrelation is 1 at lag 0; a prediction 8 steps late peaks at lag +8
  // (pred[t + 8] is truth[t]); a constant correlates with nothing.
  EXPECT_NEAR(lagged_correlation(v.k, v.k, v.T, 0), 1, 1e-9);
  const Keypoints late = shifted(v.k, v.T, 8);
  int best = -48;
  for (int l = -48; l <= 48; ++l)
    if (lagged_correlation(late, v.k, v.T, l) > lagged_correlation(late, v.k, v.T, best)) best = l;
  EXPECT_EQ(best, 8);
  EXPECT_NEAR(lagged_correlation(constant(v.k, v.T), v.k, v.T, 0), 0, 1e-6);
  // Fig. 7's spread: 0 for a still figure.
  EXPECT_NEAR(motion_std(constant(v.k, v.T), v.T), 0, 1e-3);
}

// Fig. 7's inputs: a minute each; the noises' colours by how much of their
// power is in fast changes (white 2 × the variance, pink less, brown far less); silence is zero.
TEST(EvalMetrics, UntrainedInputsHaveTheirColours) {
  const std::vector<UntrainedInput> in = untrained_inputs(60, 7);
  ASSERT_EQ(in.size(), 6u);
  auto fast_share = [](const std::vector<float>& x) {
    double v = 0, d = 0;
    for (size_t i = 1; i < x.size(); ++i) v += double(x[i]) * x[i], d += double(x[i] - x[i - 1]) * (x[i] - x[i - 1]);
    return d / v;
  };
  for (const UntrainedInput& u : in) EXPECT_EQ(u.samples.size(), 60u * 44100) << u.name;
  EXPECT_NEAR(fast_share(in[0].samples), 2, 0.05);  // white
  EXPECT_LT(fast_share(in[1].samples), 1.0);        // pink
  EXPECT_LT(fast_share(in[2].samples), 0.01);       // brown
  EXPECT_TRUE(in[0].is_noise && in[1].is_noise && in[2].is_noise && !in[3].is_noise);
  EXPECT_EQ(in[5].name, "silence");
  for (float v : in[5].samples) ASSERT_EQ(v, 0.f);
  EXPECT_EQ(untrained_inputs(1, 7)[0].samples, untrained_inputs(1, 7)[0].samples);  // deterministic
}

// The bake's planned bow (0 frog … 1 tip per step) is matched against the
// truth's bow changes: a plan that turns where the truth's wrist turns scores
// 1, one that turns a quarter of the bowing period later (6 frames) scores 0.
TEST(EvalMetrics, PlannedBowChangesAgainstTheTruth) {
  Violin v;
  const Axis bow = principal_axis(v.k.data(), v.T, kRightWrist);
  const std::vector<double> s = along(v.k.data(), v.T, kRightWrist, bow);
  const auto [lo, hi] = std::minmax_element(s.begin(), s.end());
  auto plan = [&](int64_t lag) {
    std::vector<float> p(static_cast<size_t>(v.T));
    for (int64_t t = 0; t < v.T; ++t) p[t] = static_cast<float>((s[std::max<int64_t>(0, t - lag)] - *lo) / (*hi - *lo));
    return p;
  };
  EXPECT_NEAR(planned_bow_change_f1(plan(0), v.k.data(), v.T).f1, 1, 1e-9);
  EXPECT_EQ(planned_bow_change_f1(plan(24), v.k.data(), v.T).matched, 0);
}

TEST(EvalMetrics, MatchEventsOneToOne) {
  const F1 r = match_events({10, 20, 30, 40}, {11, 12, 29, 50}, 3);
  EXPECT_EQ(r.matched, 2);  // 11 → 10 (12 may not take 10 too), 29 → 30
  EXPECT_DOUBLE_EQ(r.precision, 0.5);
  EXPECT_DOUBLE_EQ(r.recall, 0.5);
  EXPECT_DOUBLE_EQ(r.f1, 0.5);
  EXPECT_EQ(match_events({10}, {}, 3).f1, 0);
  EXPECT_EQ(match_events({10}, {14}, 3).matched, 0);
  EXPECT_EQ(match_events({10}, {13}, 3).matched, 1);
}

TEST(EvalMetrics, BowChangeF1PerfectConstantShifted) {
  Violin v;
  const F1 perfect = bow_change_f1(v.k.data(), v.k.data(), v.T);
  EXPECT_EQ(perfect.truth, 20 * 2 - 1);  // 20 s at a reversal every 12 frames, the first frames' turn not counted
  EXPECT_DOUBLE_EQ(perfect.f1, 1);
  EXPECT_EQ(bow_change_f1(constant(v.k, v.T).data(), v.k.data(), v.T).f1, 0);
  EXPECT_NEAR(bow_change_f1(shifted(v.k, v.T, 4 * 3).data(), v.k.data(), v.T).f1, 1, 0.03);  // 3 frames: inside
  EXPECT_EQ(bow_change_f1(shifted(v.k, v.T, 4 * 6).data(), v.k.data(), v.T).matched, 0);    // 6 frames: outside
}

TEST(EvalMetrics, StringShare) {
  Violin v;
  const StringShare perfect = string_share(v.k.data(), v.k.data(), v.T, v.string);
  EXPECT_DOUBLE_EQ(perfect.prediction, 1);
  EXPECT_DOUBLE_EQ(perfect.truth, 1);
  EXPECT_EQ(perfect.steps, v.T);
  // A constant bow angle is on one string: a quarter of this piece.
  EXPECT_NEAR(string_share(constant(v.k, v.T).data(), v.k.data(), v.T, v.string).prediction, 0.25, 1e-9);
  // Shifted by one second, each frame is on the previous string.
  EXPECT_NEAR(string_share(shifted(v.k, v.T, 96).data(), v.k.data(), v.T, v.string).prediction, 96.0 / v.T, 1e-9);
  EXPECT_EQ(violin_string(55), 0);
  EXPECT_EQ(violin_string(61), 0);
  EXPECT_EQ(violin_string(62), 1);
  EXPECT_EQ(violin_string(100), 3);
  const std::vector<int> s = string_per_step({{0, 60, 0, 10}, {20, 70, 0, 25}}, 30);
  EXPECT_EQ(s[0], 0);
  EXPECT_EQ(s[9], 0);
  EXPECT_EQ(s[10], -1);
  EXPECT_EQ(s[20], 2);
  EXPECT_EQ(s[25], -1);
}

TEST(EvalMetrics, FingerboardError) {
  Violin v;
  EXPECT_EQ(fingerboard_error(v.k.data(), v.k.data(), v.T), 0);
  const Axis neck = principal_axis(v.k.data(), v.T, kLeftWrist);
  Keypoints p = v.k;
  for (int64_t t = 0; t < v.T; ++t)
    p[t * 100 + 2 * kLeftWrist] += static_cast<float>(10 * neck.x), p[t * 100 + 2 * kLeftWrist + 1] += static_cast<float>(10 * neck.y);
  EXPECT_NEAR(fingerboard_error(p.data(), v.k.data(), v.T), 10, 1e-3);
  // Across the neck does not count.
  Keypoints q = v.k;
  for (int64_t t = 0; t < v.T; ++t)
    q[t * 100 + 2 * kLeftWrist] += static_cast<float>(-10 * neck.y), q[t * 100 + 2 * kLeftWrist + 1] += static_cast<float>(10 * neck.x);
  EXPECT_NEAR(fingerboard_error(q.data(), v.k.data(), v.T), 0, 1e-3);
}

// A pianist's truth: each onset's note under one fingertip of the hand that
// plays it, on a keyboard 10 px per semitone (a white key 120/7 px).
struct Piano {
  int64_t T = 96 * 10;
  Keypoints k = Keypoints(size_t(T) * 100, 0.f);
  std::vector<ScoreNote> notes;
  static double key_x(int pitch) { return 1560 - 10.0 * pitch; }
  Piano() {
    for (int i = 0; i < 40; ++i) notes.push_back({int64_t(20 + 22 * i), 48 + (i * 7) % 36, i % 2, 20 + 22.0 * i + 10});
    for (int64_t t = 0; t < T; ++t) {
      const ScoreNote* last[2] = {nullptr, nullptr};
      for (const ScoreNote& n : notes)
        if (n.step <= t) last[n.hand] = &n;
      for (int h = 0; h < 2; ++h) {
        const int base = h == 0 ? kRightHandBase : kLeftHandBase;
        const double x = last[h] ? key_x(last[h]->pitch) : (h == 0 ? 800 : 1100);
        for (int f = 0; f < 5; ++f) set(k, t, base + 4 * f + 4, x + 80 * f, 700);  // the thumb plays
        set(k, t, base, x, 760);
      }
    }
  }
};

TEST(EvalMetrics, OnsetKeyDistance) {
  Piano pn;
  const KeyDistance perfect = onset_key_distance(pn.k.data(), pn.k.data(), pn.T, pn.notes);
  EXPECT_EQ(perfect.onsets, 40);
  EXPECT_NEAR(perfect.mean_key_widths, 0, 1e-4);
  EXPECT_DOUBLE_EQ(perfect.within_one, 1);
  EXPECT_DOUBLE_EQ(perfect.truth_within_one, 1);
  EXPECT_NEAR(perfect.px_per_semitone, 10, 1e-4);
  // Both hands shifted by two white keys away from their other fingers: 2 key widths, none within one.
  Keypoints p = pn.k;
  for (int64_t t = 0; t < pn.T; ++t)
    for (int i = kRightHandBase; i < 50; ++i) p[t * 100 + 2 * i] -= static_cast<float>(2 * 120.0 / 7);
  const KeyDistance moved = onset_key_distance(p.data(), pn.k.data(), pn.T, pn.notes);
  EXPECT_NEAR(moved.mean_key_widths, 2, 1e-3);
  EXPECT_EQ(moved.within_one, 0);
  // Shifted by k frames: each hand is still at its previous note at the onset.
  const KeyDistance late = onset_key_distance(shifted(pn.k, pn.T, 8).data(), pn.k.data(), pn.T, pn.notes);
  EXPECT_GT(late.mean_key_widths, 1);
  // Held still: far from most keys.
  EXPECT_LT(onset_key_distance(constant(pn.k, pn.T).data(), pn.k.data(), pn.T, pn.notes).within_one, 0.3);
}

}  // namespace
}  // namespace a2b::eval
