// PowerSpectrum against a direct double-precision DFT, on sizes from 16 to
// 4096 (odd and even powers of four), random frames.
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

}  // namespace
