#pragma once
// Small vector math used by every stage: a 3-vector of floats and the handful of operations the
// renderer needs. Plain data, no third-party types.

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace penumbra {

/// A 3-component float vector (points, directions, normals and RGB colours alike).
struct Vec3 {
  float x = 0, y = 0, z = 0;
  constexpr Vec3() = default;
  constexpr Vec3(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

constexpr Vec3 operator+(Vec3 a, Vec3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
constexpr Vec3 operator-(Vec3 a, Vec3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
constexpr Vec3 operator-(Vec3 a) {
  return {-a.x, -a.y, -a.z};
}
constexpr Vec3 operator*(Vec3 a, float s) {
  return {a.x * s, a.y * s, a.z * s};
}
constexpr Vec3 operator*(float s, Vec3 a) {
  return a * s;
}
constexpr Vec3 operator*(Vec3 a, Vec3 b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}
constexpr Vec3 operator/(Vec3 a, float s) {
  return {a.x / s, a.y / s, a.z / s};
}
inline Vec3& operator+=(Vec3& a, Vec3 b) {
  return a = a + b;
}
inline Vec3& operator-=(Vec3& a, Vec3 b) {
  return a = a - b;
}
inline Vec3& operator*=(Vec3& a, float s) {
  return a = a * s;
}
constexpr bool operator==(Vec3 a, Vec3 b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}
constexpr bool operator!=(Vec3 a, Vec3 b) {
  return !(a == b);
}

constexpr float dot(Vec3 a, Vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
constexpr Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3 a) {
  return std::sqrt(dot(a, a));
}
inline Vec3 normalize(Vec3 a) {
  float l = length(a);
  return l > 0 ? a / l : Vec3{};
}
inline Vec3 min(Vec3 a, Vec3 b) {
  return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
inline Vec3 max(Vec3 a, Vec3 b) {
  return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
inline float max_component(Vec3 a) {
  return std::max(a.x, std::max(a.y, a.z));
}
inline float max_abs_component(Vec3 a) {
  return std::max(std::fabs(a.x), std::max(std::fabs(a.y), std::fabs(a.z)));
}
inline bool is_finite(Vec3 a) {
  return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}

/// The largest coordinate a scene may have. Products of two coordinates then stay finite in
/// float (1e17 squared is 1e34, below float's 3.4e38), and the difference of two points (a
/// shadow ray's direction) stays within the +-1.844e18 Embree's ray setup accepts.
constexpr float kMaxCoordinate = 1e17f;

/// The largest coordinate a camera may have, after framing: a camera ray starts there, and
/// Embree refuses a ray whose origin is beyond +-1.844e18.
constexpr float kMaxCameraCoordinate = 1e18f;

/// A 64-bit mix with good avalanche (the SplitMix64 finaliser): the samplers' scrambles, the
/// tiles' order, a display image's dither.
inline uint64_t mix64(uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

/// A position with every component within +-limit (false for NaN and infinities).
inline bool is_within(Vec3 a, float limit) {
  return std::fabs(a.x) <= limit && std::fabs(a.y) <= limit && std::fabs(a.z) <= limit;
}

/// A position with every component within +-kMaxCoordinate (false for NaN and infinities).
inline bool is_valid_point(Vec3 a) {
  return is_within(a, kMaxCoordinate);
}

/// A colour (radiance, intensity) whose components are finite and >= 0.
inline bool is_nonnegative_colour(Vec3 c) {
  return is_finite(c) && c.x >= 0 && c.y >= 0 && c.z >= 0;
}

/// The largest radiance (or intensity) component a light or the sky may have: the render sums
/// many lights' contributions, each up to pi times it, and float ends at 3.4e38.
constexpr float kMaxRadiance = 1e30f;

/// A colour within [0, kMaxRadiance] in every component.
inline bool is_valid_radiance(Vec3 c) {
  return is_nonnegative_colour(c) && c.x <= kMaxRadiance && c.y <= kMaxRadiance &&
         c.z <= kMaxRadiance;
}
/// Rec.709 luminance of a linear RGB colour.
constexpr float luminance(Vec3 rgb) {
  return 0.2126f * rgb.x + 0.7152f * rgb.y + 0.0722f * rgb.z;
}

/// An axis-aligned bounding box; empty until a point is added.
struct Bounds3 {
  Vec3 lo{INFINITY, INFINITY, INFINITY};
  Vec3 hi{-INFINITY, -INFINITY, -INFINITY};
  void extend(Vec3 p) {
    lo = min(lo, p);
    hi = max(hi, p);
  }
  void extend(const Bounds3& b) {
    lo = min(lo, b.lo);
    hi = max(hi, b.hi);
  }
  bool empty() const { return lo.x > hi.x; }
  Vec3 center() const { return (lo + hi) * 0.5f; }
  Vec3 extent() const { return hi - lo; }
  float radius() const { return 0.5f * length(extent()); }
};

constexpr double kPi = 3.14159265358979323846;

/// The sRGB transfer function (IEC 61966-2-1): display-encoded [0, 1] to linear, and back
/// (clamped to [0, 1]). 8-bit colours in files (vertex colours, PNG pixels) are encoded so.
inline double srgb_decode(double v) {
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}
inline double srgb_encode(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
}

}  // namespace penumbra
