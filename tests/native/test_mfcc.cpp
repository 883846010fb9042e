// MFCC-28 framing, edge cases and deltas (the numbers themselves are checked
// against Kaldi's recipe in torchaudio by tests/python/test_mfcc_oracle.py).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "common/error.h"
#include "features/mfcc.h"

namespace {

TEST(MfccFraming, WindowAndHopAtDefaults) {
  a2b::Mfcc mfcc;
  EXPECT_EQ(mfcc.dim(), 28);
  EXPECT_EQ(mfcc.window_length(), 1837);  // floor(44100 / 24)
  EXPECT_DOUBLE_EQ(mfcc.hop(), 459.375);
}

TEST(MfccFraming, FrameCentresNeverDrift) {
  // Frame t's window centre stays within half a sample of t / 96 s, however
  // far into the recording (here up to 10 hours), because every start is
  // computed from t and the exact fractional hop.
  a2b::Mfcc mfcc;
  const double half_window = 0.5 * (mfcc.window_length() - 1);
  for (int64_t t : {int64_t(0), int64_t(1), int64_t(7), int64_t(96), int64_t(345600), int64_t(3455999)}) {
    const double centre = mfcc.window_start(t) + half_window;
    EXPECT_LE(std::abs(centre - t * 44100.0 / 96.0), 0.5) << "frame " << t;
  }
}

TEST(MfccFraming, FrameCountCoversTheSignal) {
  a2b::Mfcc mfcc;
  EXPECT_EQ(mfcc.num_frames(44100), 96);        // centres 0 .. 95/96 s
  EXPECT_EQ(mfcc.num_frames(459375), 1000);     // exactly 1000 hops
  EXPECT_EQ(mfcc.num_frames(459376), 1001);
}

TEST(MfccEdges, DigitalSilenceIsFinite) {
  a2b::Mfcc mfcc;
  std::vector<float> silence(44100, 0.0f);
  const std::vector<float> f = mfcc.compute(silence.data(), silence.size());
  ASSERT_EQ(f.size(), 96u * 28u);
  for (float v : f) ASSERT_TRUE(std::isfinite(v));
  // Silence reads as the dither floor: triangular noise of peak 8 has
  // variance 64/6, so the log energy of 1837 samples is log(1837 · 64/6).
  EXPECT_NEAR(f[0], std::log(1837.0 * 64.0 / 6.0), 0.05);
  a2b::MfccOptions no_dither;
  no_dither.dither = 0;
  const std::vector<float> g = a2b::Mfcc(no_dither).compute(silence.data(), silence.size());
  for (float v : g) ASSERT_TRUE(std::isfinite(v));
  EXPECT_FLOAT_EQ(g[0], 0.0f);  // without dither: log energy floored at log(1)
}

TEST(MfccEdges, ShortestInputIsOneWindow) {
  a2b::Mfcc mfcc;
  std::vector<float> x(mfcc.window_length(), 0.1f);
  EXPECT_EQ(mfcc.compute(x.data(), x.size()).size(), size_t(mfcc.num_frames(x.size()) * 28));
  x.pop_back();
  EXPECT_THROW(mfcc.compute(x.data(), x.size()), a2b::InvalidInput);
  EXPECT_THROW(mfcc.compute(x.data(), 0), a2b::InvalidInput);
}

TEST(MfccEdges, ThreadsGiveTheSameFeatures) {
  std::mt19937 rng(3);
  std::normal_distribution<float> gauss(0.f, 0.1f);
  std::vector<float> x(44100 * 3);
  for (float& v : x) v = gauss(rng);
  a2b::Mfcc mfcc;
  EXPECT_EQ(mfcc.compute(x.data(), x.size(), 1), mfcc.compute(x.data(), x.size(), 2));
}

TEST(MfccDeltas, RegressionOfARampIsItsSlope) {
  const int frames = 10, nc = 2;
  std::vector<float> ceps(frames * nc), out(frames * 2 * nc);
  for (int t = 0; t < frames; ++t) {
    ceps[t * nc] = 3.0f * t;
    ceps[t * nc + 1] = 5.0f;
  }
  a2b::append_deltas(ceps.data(), frames, nc, 2, out.data(), 2 * nc);
  for (int t = 2; t < frames - 2; ++t) {
    EXPECT_FLOAT_EQ(out[t * 4 + 0], 3.0f * t);
    EXPECT_FLOAT_EQ(out[t * 4 + 2], 3.0f);
    EXPECT_FLOAT_EQ(out[t * 4 + 3], 0.0f);
  }
  // Ends replicate the first/last frame: Δ[0] = (1·(c1−c0) + 2·(c2−c0)) / 10.
  EXPECT_FLOAT_EQ(out[2], (3.0f + 12.0f) / 10.0f);
}

TEST(MfccLog, WithinTwoUlpOfStdLog) {
  // Every power of two and 4096 points between each, from ε to 2^100, plus
  // values below ε (floored).
  std::vector<float> x;
  for (int e = -23; e < 100; ++e)
    for (int i = 0; i < 4096; ++i) x.push_back(std::ldexp(1.0f + i / 4096.0f, e));
  x.push_back(0.0f);
  x.push_back(1e-30f);
  std::vector<float> y(x.size());
  a2b::log_floored_for_tests(x.data(), y.data(), static_cast<int>(x.size()));
  for (size_t i = 0; i < x.size(); ++i) {
    const float expected = std::log(std::max(x[i], std::numeric_limits<float>::epsilon()));
    const float ulp = std::nextafter(std::abs(expected), INFINITY) - std::abs(expected);
    ASSERT_LE(std::abs(y[i] - expected), 2 * ulp + 1e-7f) << "x = " << x[i];
  }
}

TEST(MfccOptions, RefusesOutOfRangeValues) {
  a2b::MfccOptions o;
  o.num_mel_bins = 2;
  EXPECT_THROW(a2b::Mfcc{o}, a2b::InvalidInput);
  o = {};
  o.fft_size = 1000;
  EXPECT_THROW(a2b::Mfcc{o}, a2b::InvalidInput);
  o = {};
  o.high_freq = 30000;
  EXPECT_THROW(a2b::Mfcc{o}, a2b::InvalidInput);
}

}  // namespace
