// PowerSpectrum against a direct double-precision DFT, on sizes from 16 to
// 4096 (odd and even powers of four), random frames. Then PowerSpectrum8,
// the kernel every feature frame goes through, the same way in each of its 8
// lanes (different frames per lane, so a lane mix-up or a wrong output
// position shows), with the unpacking stopped at a last bin as the feature
// sets stop it; and the one-frame PowerSpectrum equal bit for bit to the lane
// its frame would have had.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "features/fft.h"

namespace {

std::vector<double> direct_power(const std::vector<float>& x) {
  const size_t n = x.size();
  std::vector<double> power(n / 2 + 1);
  for (size_t k = 0; k <= n / 2; ++k) {
    double re = 0, im = 0;
    for (size_t t = 0; t < n; ++t) {
      const double a = -2 * M_PI * double(k * t % n) / n;
      re += x[t] * std::cos(a);
      im += x[t] * std::sin(a);
    }
    power[k] = re * re + im * im;
  }
  return power;
}

class FftSizes : public ::testing::TestWithParam<int> {};

TEST_P(FftSizes, MatchesDirectDft) {
  const int n = GetParam();
  std::mt19937 rng(n);
  std::normal_distribution<float> gauss;
  std::vector<float> frame(n);
  for (float& v : frame) v = gauss(rng);
  const std::vector<double> expected = direct_power(frame);
  a2b::PowerSpectrum spectrum(n);
  std::vector<float> power(spectrum.num_bins());
  spectrum.compute(frame.data(), power.data());
  double total = 0;
  for (double p : expected) total += p;
  const double mean = total / expected.size();
  for (int k = 0; k <= n / 2; ++k)
    ASSERT_NEAR(power[k], expected[k], 1e-5 * mean + 1e-5 * expected[k]) << "bin " << k << " of n = " << n;
}

INSTANTIATE_TEST_SUITE_P(PowersOfTwo, FftSizes, ::testing::Values(16, 32, 64, 128, 256, 512, 1024, 2048, 4096));

TEST(Fft, PureToneLandsInItsBin) {
  const int n = 2048, bin = 300;
  std::vector<float> frame(n);
  for (int t = 0; t < n; ++t) frame[t] = std::cos(2 * M_PI * bin * t / n);
  a2b::PowerSpectrum spectrum(n);
  std::vector<float> power(spectrum.num_bins());
  spectrum.compute(frame.data(), power.data());
  EXPECT_NEAR(power[bin], (n / 2.0) * (n / 2.0), 1.0);
  for (int k = 0; k <= n / 2; ++k) {
    if (k != bin) {
      EXPECT_LT(power[k], 1e-3) << "bin " << k;
    }
  }
}

constexpr int kLanes = a2b::PowerSpectrum8::kLanes;

// Lane l's frame: noise, plus a tone in bin 3 + 5 l so that each lane's
// spectrum differs from the others'.
std::vector<float> lane_frame(int n, int lane) {
  std::mt19937 rng(1000 * n + lane);
  std::normal_distribution<float> gauss;
  std::vector<float> frame(n);
  for (int t = 0; t < n; ++t) frame[t] = gauss(rng) + 4.0f * std::cos(2 * M_PI * (3 + 5 * lane) * t / n);
  return frame;
}

class FftLaneSizes : public ::testing::TestWithParam<int> {};

TEST_P(FftLaneSizes, EveryLaneMatchesDirectDft) {
  const int n = GetParam();
  for (const int last_bin : {n / 2, n / 5}) {
    std::vector<float> frames(size_t(n) * kLanes), power(size_t(last_bin + 1) * kLanes, -1.f);
    std::vector<std::vector<float>> lanes;
    for (int l = 0; l < kLanes; ++l) {
      lanes.push_back(lane_frame(n, l));
      for (int t = 0; t < n; ++t) frames[size_t(t) * kLanes + l] = lanes[l][t];
    }
    a2b::PowerSpectrum8 spectrum(n);
    spectrum.compute(frames.data(), power.data(), last_bin);
    for (int l = 0; l < kLanes; ++l) {
      const std::vector<double> expected = direct_power(lanes[l]);
      double total = 0;
      for (double p : expected) total += p;
      const double mean = total / expected.size();
      for (int k = 0; k <= last_bin; ++k)
        ASSERT_NEAR(power[size_t(k) * kLanes + l], expected[k], 1e-5 * mean + 1e-5 * expected[k])
            << "bin " << k << " of lane " << l << ", n = " << n << ", last bin " << last_bin;
    }
  }
}

TEST_P(FftLaneSizes, OneFrameGivesItsLaneBits) {
  const int n = GetParam();
  std::vector<float> frames(size_t(n) * kLanes), power8(size_t(n / 2 + 1) * kLanes), power(n / 2 + 1);
  for (int l = 0; l < kLanes; ++l) {
    const std::vector<float> frame = lane_frame(n, l);
    for (int t = 0; t < n; ++t) frames[size_t(t) * kLanes + l] = frame[t];
  }
  a2b::PowerSpectrum8 spectrum8(n);
  spectrum8.compute(frames.data(), power8.data());
  a2b::PowerSpectrum spectrum(n);
  for (int l = 0; l < kLanes; ++l) {
    spectrum.compute(lane_frame(n, l).data(), power.data());
    for (int k = 0; k <= n / 2; ++k)
      ASSERT_EQ(power[k], power8[size_t(k) * kLanes + l]) << "bin " << k << " of lane " << l << ", n = " << n;
  }
}

INSTANTIATE_TEST_SUITE_P(PowersOfTwo, FftLaneSizes, ::testing::Values(16, 32, 64, 128, 256, 512, 1024, 2048, 4096));

}  // namespace
