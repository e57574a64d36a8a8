#pragma once
// Deterministic quasi-random numbers. Every sample is a pure function of (seed, pixel, purpose,
// index), so an image never depends on thread count or tile order. Sequences are Sobol'
// (0,2)-sequences with hash-based Owen scrambling (Burley 2020, "Practical Hash-based Owen
// Scrambling"): stratified for every power-of-two prefix and decorrelated between pixels.
// Samplers know nothing of lights.

#include <cstdint>

#include "penumbra/math.h"

namespace penumbra::integrator {

using penumbra::mix64;  // the SplitMix64 finaliser (penumbra/math.h)

/// A seed for one purpose (light index, bounce) at one pixel.
inline uint64_t pixel_seed(uint64_t seed, uint32_t px, uint32_t py, uint32_t purpose) {
  return mix64(mix64(mix64(seed + 0x9e3779b97f4a7c15ull) ^ ((uint64_t(py) << 32) | px)) ^ purpose);
}

inline uint32_t reverse_bits(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

/// Owen scrambling of a 32-bit fixed-point value by a seed.
inline uint32_t owen_scramble(uint32_t x, uint32_t seed) {
  x = reverse_bits(x);
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return reverse_bits(x);
}

inline float to_unit_float(uint32_t x) {
  // 24 bits keep the result strictly below 1 in float.
  return float(x >> 8) * (1.0f / 16777216.0f);
}

/// Second dimension of the Sobol' sequence for index i (the first is reverse_bits(i)).
inline uint32_t sobol_dimension1(uint32_t i) {
  uint32_t v = 1u << 31, x = 0;
  for (; i; i >>= 1, v ^= v >> 1)
    if (i & 1) x ^= v;
  return x;
}

struct Sample2 {
  float u, v;
};

/// The i-th point of a scrambled 2-D Sobol' sequence; `seed` selects the scramble.
inline Sample2 sobol2(uint32_t i, uint64_t seed) {
  uint32_t s0 = uint32_t(seed), s1 = uint32_t(seed >> 32);
  return {to_unit_float(owen_scramble(reverse_bits(i), s0)),
          to_unit_float(owen_scramble(sobol_dimension1(i), s1 ^ 0x68bc21ebu))};
}

/// The i-th point of a scrambled van der Corput sequence (1-D, stratified for any 2^k prefix).
inline float sobol1(uint32_t i, uint64_t seed) {
  return to_unit_float(owen_scramble(reverse_bits(i), uint32_t(seed ^ (seed >> 32))));
}

}  // namespace penumbra::integrator
