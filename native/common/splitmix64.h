// splitmix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number
// generators", 2014): the one generator behind every reproducible random
// number in a2b — initial weights, shuffles, dropout masks, synthetic scores
// and the MFCC's dither table — so that a seed gives the same numbers on
// every platform (std::*_distribution does not).
#pragma once

#include <cstdint>

namespace a2b {

constexpr uint64_t kSplitmix64Increment = 0x9E3779B97F4A7C15ull;  // 2^64 / φ

// The output function: a bijective mix of a 64-bit counter value.
inline uint64_t splitmix64_mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Advances `state` and returns the next number of its sequence.
inline uint64_t splitmix64(uint64_t& state) { return splitmix64_mix(state += kSplitmix64Increment); }

}  // namespace a2b
