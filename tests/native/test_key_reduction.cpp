// motion::reduce_*_keys: the kept keys reproduce the baked channel within the
// tolerance at every frame — checked here by an independent evaluation of
// the same interpolation (linear, and Bezier as Blender evaluates a cubic
// with handles a third of the way along) — with fewer keys than frames;
// constant components are found; on twos keeps only even frames; bad options
// are refused naming the option.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "common/error.h"
#include "motion/key_reduction.h"

namespace {

using a2b::motion::KeyReductionOptions;
using a2b::motion::ReducedKeys;

// A wandering bone: a turn about a slowly moving axis, sampled on F frames, sign-continuous.
std::vector<double> wandering_rotation(int64_t F, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.0002);  // what the bake's smoothing leaves
  std::vector<double> q;
  Eigen::Quaterniond prev = Eigen::Quaterniond::Identity();
  for (int64_t i = 0; i < F; ++i) {
    const double t = double(i) / 24.0;
    Eigen::Vector3d axis(std::sin(0.7 * t), std::cos(0.3 * t), 0.5 + 0.2 * std::sin(1.3 * t));
    Eigen::Quaterniond r(Eigen::AngleAxisd(0.6 * std::sin(2.1 * t) + noise(rng), axis.normalized()));
    if (r.dot(prev) < 0) r.coeffs() *= -1;
    prev = r;
    q.insert(q.end(), {r.w(), r.x(), r.y(), r.z()});
  }
  return q;
}

// Blender's evaluation of a Bezier segment: the cubic through (x0, y0), handles
// (x0 + d/3, y0 + m0 d/3), (x1 − d/3, y1 − m1 d/3), (x1, y1), solved for x.
double bezier_at(double x0, double y0, double m0, double x1, double y1, double m1, double x) {
  const double d = x1 - x0;
  const double p0 = y0, p1 = y0 + m0 * d / 3, p2 = y1 - m1 * d / 3, p3 = y1;
  // Handles at thirds make x(t) = x0 + t d: t is found directly (no root finding needed).
  const double t = (x - x0) / d, u = 1 - t;
  return u * u * u * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t * t * t * p3;
}

double worst_degrees(const std::vector<double>& q, int64_t F, const ReducedKeys& r, bool bezier) {
  double worst = 0;
  for (size_t j = 0; j + 1 < r.keys.size(); ++j) {
    const int64_t a = r.keys[j], b = r.keys[j + 1];
    for (int64_t i = a; i <= b; ++i) {
      Eigen::Vector4d got, baked;
      for (int c = 0; c < 4; ++c) {
        const double ya = q[a * 4 + c], yb = q[b * 4 + c];
        got[c] = bezier ? bezier_at(a, ya, r.slopes[j * 4 + c], b, yb, r.slopes[(j + 1) * 4 + c], i)
                        : ya + (yb - ya) * double(i - a) / double(b - a);
        baked[c] = q[i * 4 + c];
      }
      const double cosine = std::min(1.0, std::abs(got.normalized().dot(baked.normalized())));
      worst = std::max(worst, 2 * std::acos(cosine) * 180 / M_PI);
    }
  }
  return worst;
}

TEST(KeyReduction, WithinToleranceAtEveryFrameLinearAndBezier) {
  const int64_t F = 24 * 60;
  const std::vector<double> q = wandering_rotation(F, 7);
  for (bool bezier : {false, true})
    for (double tolerance : {0.1, 0.5, 2.0}) {
      KeyReductionOptions o;
      o.bezier = bezier;
      o.tolerance_degrees = tolerance;
      const ReducedKeys r = a2b::motion::reduce_rotation_keys(q, F, o);
      const double worst = worst_degrees(q, F, r, bezier);
      std::printf("%s %.1f°: %zu of %lld keys, worst %.4f° (reported %.4f°)\n", bezier ? "bezier" : "linear",
                  tolerance, r.keys.size(), static_cast<long long>(F), worst, r.max_deviation);
      EXPECT_LE(worst, tolerance + 1e-9);
      EXPECT_NEAR(worst, r.max_deviation, 1e-6);
      if (tolerance >= 0.5) EXPECT_LT(r.keys.size(), size_t(F) / 2) << "too few keys dropped";
      EXPECT_EQ(r.keys.front(), 0);
      EXPECT_EQ(r.keys.back(), F - 1);
    }
}

TEST(KeyReduction, OnTwosKeysOnlyEvenFramesAndTheLast) {
  const int64_t F = 241;
  const std::vector<double> q = wandering_rotation(F, 3);
  KeyReductionOptions o;
  o.step = 2;
  o.tolerance_degrees = 0.0;  // as many keys as twos allow
  const ReducedKeys r = a2b::motion::reduce_rotation_keys(q, F, o);
  for (int64_t k : r.keys) EXPECT_TRUE(k % 2 == 0 || k == F - 1) << k;
  EXPECT_EQ(r.keys.size(), size_t(F / 2 + 1));
  EXPECT_NEAR(worst_degrees(q, F, r, true), r.max_deviation, 1e-6);
}

TEST(KeyReduction, ConstantComponentsAndALocation) {
  const int64_t F = 100;
  std::vector<double> v;
  for (int64_t i = 0; i < F; ++i) v.insert(v.end(), {0.25, 0.01 * double(i), -1.0 + 1e-8 * double(i % 3)});
  KeyReductionOptions o;
  const ReducedKeys r = a2b::motion::reduce_vector_keys(v, F, 3, o);
  EXPECT_EQ(r.constant, (std::vector<bool>{true, false, true}));
  EXPECT_EQ(r.keys.size(), 2u);  // a straight line: its ends
  EXPECT_LT(r.max_deviation, 1e-6);  // the third component's 1e-8 wiggle, through the Bezier tangents
  o.drop_constant = false;
  EXPECT_EQ(a2b::motion::reduce_vector_keys(v, F, 3, o).constant, (std::vector<bool>{false, false, false}));
}

// A turn at constant speed about one axis is a slerp of its ends: spherical
// linear keys (glTF's LINEAR) need only those two, checked against Eigen's
// slerp; per-component linear keys (Blender's) need more.
TEST(KeyReduction, SphericalLinearKeysFollowASlerp) {
  const int64_t F = 121;
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 0.8, -0.5).normalized();
  std::vector<double> q;
  for (int64_t i = 0; i < F; ++i) {
    const Eigen::Quaterniond r(Eigen::AngleAxisd(0.02 * double(i), axis));  // 139° in all
    q.insert(q.end(), {r.w(), r.x(), r.y(), r.z()});
  }
  KeyReductionOptions o;
  o.bezier = false;
  o.spherical = true;
  o.tolerance_degrees = 0.01;
  const ReducedKeys r = a2b::motion::reduce_rotation_keys(q, F, o);
  EXPECT_EQ(r.keys, (std::vector<int64_t>{0, F - 1}));
  EXPECT_LT(r.max_deviation, 1e-5);  // acos near 1: double rounding
  const Eigen::Quaterniond first(q[0], q[1], q[2], q[3]), last(q[4 * (F - 1)], q[4 * F - 3], q[4 * F - 2], q[4 * F - 1]);
  const Eigen::Quaterniond middle = first.slerp(0.5, last), baked(q[4 * 60], q[4 * 60 + 1], q[4 * 60 + 2], q[4 * 60 + 3]);
  EXPECT_LT(middle.angularDistance(baked), 1e-9);
  o.spherical = false;
  EXPECT_GT(a2b::motion::reduce_rotation_keys(q, F, o).keys.size(), 2u);
}

TEST(KeyReduction, BadOptionsAreRefusedByName) {
  const std::vector<double> q = wandering_rotation(10, 1);
  KeyReductionOptions o;
  o.step = 0;
  EXPECT_THROW(a2b::motion::reduce_rotation_keys(q, 10, o), a2b::InvalidInput);
  o = {};
  o.tolerance_degrees = -1;
  try {
    a2b::motion::reduce_rotation_keys(q, 10, o);
    ADD_FAILURE() << "no error";
  } catch (const a2b::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("tolerance must be in [0, 90] degrees"), std::string::npos) << e.what();
  }
  std::vector<double> bad = q;
  bad[5] = NAN;
  EXPECT_THROW(a2b::motion::reduce_rotation_keys(bad, 10, KeyReductionOptions{}), a2b::InvalidInput);
  EXPECT_THROW(a2b::motion::reduce_rotation_keys(q, 11, KeyReductionOptions{}), a2b::InvalidInput);
}

}  // namespace
