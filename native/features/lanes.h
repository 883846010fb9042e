// The vectorised building blocks the feature sets share (MFCC-28 and the
// semitone spectrum): eight frames at once, one per SIMD lane, as
// PowerSpectrum8 lays them out ([index][lane]).
#pragma once

#include <cstdint>

#include "features/fft.h"

namespace a2b {

constexpr int kLanes = PowerSpectrum8::kLanes;

// out[i] = ln(max(in[i], ε)) for positive normal floats, vectorised: Cephes'
// logf (mantissa in [√½, √2), a degree-9 polynomial), within 2 ulp of
// std::log over [ε, FLT_MAX] (tests/native/test_mfcc.cpp checks it).
void log_floored(const float* in, float* out, int n);

// raw[i][l] = samples[start[l] + i] · scale + noise[noise_start[l] + i]
// (noise may be null), with per-lane Σ x and Σ x² in double; every window
// must lie inside the signal. AVX2 when the CPU has it.
void load_frames8(const float* samples, const int64_t* start, const float* noise, const int64_t* noise_start,
                  float scale, int n, float* raw, double* sum, double* sum_squares);

// out[l] = Σ_k weights[k] · power[k][l]
void weighted_sum8(const float* weights, int count, const float* power, float* out);

// frames[i][l] = (frames[i][l] − mean[l]) · window[i], i < n, in place (a
// frame set is 128 KB for the semitone set: one buffer halves what goes
// through the cache)
void remove_mean_and_window8(float* frames, const float* mean, const float* window, int n);

// rise[i] = max(0, now[i] − before[i]), i < n
void positive_rise(const float* before, const float* now, int n, float* rise);

}  // namespace a2b
