// e^x in float without libm's call, so that loops of it vectorise: the LSTM's
// gates (model/kernels.cpp) and the piano's heard notes (features/heard_notes.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace a2b {

// Cephes' expf: x = n ln2 + r, |r| ≤ ln2/2, e^r by a degree-6 polynomial,
// 2^n by building the exponent bits. Relative error ~1e-7 on [-87, 88].
inline float exp_approx(float x) {
  x = std::min(88.0f, std::max(-87.0f, x));
  const float n = std::nearbyint(x * 1.44269504088896341f);
  const float r = x - n * 0.693359375f + n * 2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const float e = p * r * r + r + 1.0f;
  const int32_t bits = (static_cast<int32_t>(n) + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, 4);
  return e * scale;
}

}  // namespace a2b
