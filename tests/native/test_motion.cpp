// native/motion: the zero-phase low-pass against its documented response
// (motion.h: gain 1 / (1 + (tan(πf/fs) / tan(πfc/fs))⁴), no lag), and the
// resampling at exact frame times for the scene rates a user picks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "common/error.h"
#include "motion/motion.h"

namespace {

using a2b::motion::FrameRate;

// Amplitude and phase of the sine component at `f` Hz of x[lo, hi) sampled at fs
// (least squares on sin and cos).
void fit(const std::vector<float>& x, int dim, int col, double f, double fs, int64_t lo, int64_t hi, double& amp,
         double& phase) {
  double ss = 0, cc = 0, sc = 0, xs = 0, xc = 0, mean = 0;
  for (int64_t t = lo; t < hi; ++t) mean += x[t * dim + col];
  mean /= double(hi - lo);
  for (int64_t t = lo; t < hi; ++t) {
    const double s = std::sin(2 * M_PI * f * t / fs), c = std::cos(2 * M_PI * f * t / fs), v = x[t * dim + col] - mean;
    ss += s * s, cc += c * c, sc += s * c, xs += v * s, xc += v * c;
  }
  const double det = ss * cc - sc * sc, a = (xs * cc - xc * sc) / det, b = (xc * ss - xs * sc) / det;
  amp = std::hypot(a, b);
  phase = std::atan2(b, a);  // x ≈ amp·sin(ωt + phase)
}

double documented_gain(double f, double fc, double fs) {
  return 1 / (1 + std::pow(std::tan(M_PI * f / fs) / std::tan(M_PI * fc / fs), 4));
}

TEST(MotionSmoothing, SinesAboveAndBelowTheCutOffAsDocumentedWithNoLag) {
  const double fs = a2b::motion::kStreamRate, fc = 6.0;
  const int64_t T = 96 * 30;  // 30 s
  for (double f : {1.0, 3.0, 6.0, 9.0, 15.0}) {
    std::vector<float> k(static_cast<size_t>(T * 2));
    for (int64_t t = 0; t < T; ++t) {
      k[2 * t] = static_cast<float>(500 + 100 * std::sin(2 * M_PI * f * t / fs));
      k[2 * t + 1] = 300.0f;
    }
    a2b::motion::SmoothingOptions o;
    o.cutoff_hz = fc;
    a2b::motion::smooth(k, T, 2, o);
    double amp, phase;
    fit(k, 2, 0, f, fs, 96 * 5, T - 96 * 5, amp, phase);  // away from the ends
    const double want = documented_gain(f, fc, fs);
    std::printf("%4.1f Hz: gain %.5f (documented %.5f), phase %.2e rad\n", f, amp / 100, want, phase);
    EXPECT_NEAR(amp / 100, want, 0.002) << f << " Hz";
    EXPECT_LT(std::fabs(phase), 1e-3) << f << " Hz: the filter lags";  // zero phase: no lag
    EXPECT_FLOAT_EQ(k[1], 300.0f);  // a constant passes unchanged
  }
  EXPECT_NEAR(documented_gain(6.0, 6.0, fs), 0.5, 1e-12);  // the cut-off is the −6 dB point
}

TEST(MotionSmoothing, LinesPassAndMissingPointsAreNotSmoothedInto) {
  const int64_t T = 500;
  std::vector<float> k(static_cast<size_t>(T * 4));
  for (int64_t t = 0; t < T; ++t) {
    k[4 * t] = static_cast<float>(100 + 0.5 * t), k[4 * t + 1] = static_cast<float>(200 - 0.25 * t);
    const bool gap = t >= 200 && t < 260;
    k[4 * t + 2] = gap ? NAN : static_cast<float>(t < 200 ? 50 : 900);  // a step across a gap
    k[4 * t + 3] = gap ? NAN : 10.0f;
  }
  a2b::motion::smooth(k, T, 4, {});
  for (int64_t t = 0; t < T; ++t) {
    EXPECT_NEAR(k[4 * t], 100 + 0.5 * t, 1e-3) << t;  // odd reflection keeps a line, ends included
    EXPECT_NEAR(k[4 * t + 1], 200 - 0.25 * t, 1e-3) << t;
    if (t >= 200 && t < 260) {
      EXPECT_TRUE(std::isnan(k[4 * t + 2])) << t;
    } else {
      EXPECT_NEAR(k[4 * t + 2], t < 200 ? 50 : 900, 1e-3) << t;  // each run alone: no ringing from the other
    }
  }
  a2b::motion::SmoothingOptions bad;
  bad.cutoff_hz = 50;
  EXPECT_THROW(a2b::motion::smooth(k, T, 4, bad), a2b::InvalidInput);
}

TEST(MotionResample, ExactFrameTimesForSceneRates) {
  struct Case {
    double fps;
    int64_t num, den;
  } cases[] = {{23.976, 24000, 1001}, {24, 24, 1}, {25, 25, 1}, {29.97, 30000, 1001},
               {30, 30, 1},           {60, 60, 1}, {120, 120, 1}};
  const int64_t T = 96 * 3600 + 1;  // one hour: any drift would show at the end
  std::vector<float> ramp(static_cast<size_t>(T * 2));
  for (int64_t t = 0; t < T; ++t) {
    ramp[2 * t] = static_cast<float>(1 + t % 4096);  // a saw: exact in float, linear between its wraps
    ramp[2 * t + 1] = static_cast<float>(7);
  }
  for (const Case& c : cases) {
    const FrameRate r = a2b::motion::frame_rate(c.fps);
    EXPECT_EQ(r.num, c.num) << c.fps;
    EXPECT_EQ(r.den, c.den) << c.fps;
    // The grid of a one-hour recording at 44.1 kHz: k / fps < 3600 s, in integers.
    const int64_t samples = 44100LL * 3600;
    const int64_t F = a2b::motion::frame_count(samples, 44100, r);
    EXPECT_LT((F - 1) * r.den * 44100, samples * r.num) << c.fps;
    EXPECT_GE(F * r.den * 44100, samples * r.num) << c.fps;
    const std::vector<float> out = a2b::motion::resample(ramp, T, 2, a2b::motion::frame_times(F, r));
    ASSERT_EQ(static_cast<int64_t>(out.size()), F * 2);
    double worst = 0;
    for (int64_t f = 0; f < F; ++f) {
      // Frame f is at f·den/num s = stream position f·den·96/num.
      const int64_t q = f * r.den * 96 / r.num, rem = f * r.den * 96 % r.num;
      const double pos = double(q) + double(rem) / double(r.num);
      const int64_t i = static_cast<int64_t>(std::floor(pos));
      if ((i % 4096) == 4095) continue;  // across the saw's wrap the line does not hold
      const double want = 1 + double(i % 4096) + (pos - double(i));
      worst = std::max(worst, std::fabs(out[2 * f] - want));
      if (out[2 * f + 1] != 7.0f) ADD_FAILURE() << c.fps << " frame " << f;
    }
    std::printf("%7.3f fps = %lld/%lld: %lld frames over 1 h, worst error %.2e px, last frame at %.6f s\n", c.fps,
                static_cast<long long>(r.num), static_cast<long long>(r.den), static_cast<long long>(F), worst,
                r.time(F - 1));
    EXPECT_LT(worst, 1e-3) << c.fps;  // float output of values up to 4096
  }
  EXPECT_THROW(a2b::motion::frame_rate(12), a2b::InvalidInput);
  EXPECT_THROW(a2b::motion::frame_rate(240), a2b::InvalidInput);
  EXPECT_EQ(a2b::motion::scene_frame_rate(12).num, 12);  // a Blender scene may run at any rate
  EXPECT_THROW(a2b::motion::scene_frame_rate(0), a2b::InvalidInput);
}

TEST(MotionGrid, FramesBeforeTheEndOfTheRecording) {
  const a2b::motion::FrameRate fps24 = a2b::motion::frame_rate(24), ntsc = a2b::motion::frame_rate(29.97);
  EXPECT_EQ(a2b::motion::frame_count(44100, 44100, fps24), 24);      // 1 s: frames 0 … 23, 24/24 = D is not < D
  EXPECT_EQ(a2b::motion::frame_count(44101, 44100, fps24), 25);      // one sample more: frame 24 starts inside
  EXPECT_EQ(a2b::motion::frame_count(20 * 44100, 44100, ntsc), 600);  // ceil(20 · 29.97…) = ceil(599.4)
  EXPECT_EQ(a2b::motion::frame_count(0, 44100, fps24), 0);
  EXPECT_EQ(a2b::motion::frame_times(3, ntsc)[2], 2 * 1001.0 / 30000.0);
}

TEST(MotionResample, TimesOutsideTheStreamHoldTheEnds) {
  const std::vector<float> k = {1, 2, 3, 4, 5, 6};  // 3 steps of one keypoint
  const std::vector<float> out = a2b::motion::resample(k, 3, 2, {-1.0, 0.5 / 96, 10.0});
  EXPECT_EQ(out, (std::vector<float>{1, 2, 2, 3, 5, 6}));
}

TEST(MotionResample, MissingNeighbourStaysMissing) {
  // 13 steps, one keypoint, step 4 missing; at 25 fps frames fall at steps 0, 3.84, 7.68, 11.52.
  std::vector<float> k;
  for (int t = 0; t < 13; ++t) k.push_back(t == 4 ? NAN : 10.0f * (t + 1)), k.push_back(5.0f);
  const a2b::motion::FrameRate fps = a2b::motion::frame_rate(25);
  const std::vector<float> out =
      a2b::motion::resample(k, 13, 2, a2b::motion::frame_times(a2b::motion::frame_count(13, 96, fps), fps));
  ASSERT_EQ(out.size(), 8u);
  EXPECT_FLOAT_EQ(out[0], 10);
  EXPECT_TRUE(std::isnan(out[2]));  // between step 3 and the missing step 4
  EXPECT_NEAR(out[4], 10 * (7.68 + 1), 1e-4);
  EXPECT_NEAR(out[6], 10 * (11.52 + 1), 1e-4);
}

}  // namespace
