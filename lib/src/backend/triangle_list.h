#pragma once
// Triangles by their corners in structure-of-arrays order: nine arrays of coordinates (a.x, a.y,
// a.z, b.x, ..., c.z), so that a region query tests a run of them at once in SIMD lanes
// (shaft.h's). Every array is readable up to a whole number of kLanes past the last triangle, so
// a vector loop needs no scalar tail (it ignores the lanes past the end, whatever they hold).

#include <array>
#include <cstddef>
#include <vector>

#include "penumbra/math.h"

namespace penumbra::backend {

/// A triangle by its corners.
struct Triangle {
  Vec3 a, b, c;
};

/// The most SIMD lanes a test over triangles uses (AVX-512's 16 floats): arrays are padded to a
/// multiple of it.
constexpr size_t kLanes = 16;
constexpr size_t padded(size_t count) {
  return (count + kLanes - 1) / kLanes * kLanes;
}

/// A run of triangles to test: coord[k][i] is coordinate k of triangle i, readable up to
/// padded(count) from coord[k].
struct TriangleSpan {
  std::array<const float*, 9> coord{};
  size_t count = 0;
  /// Triangles [first, first + count); `first` a multiple of kLanes, so the padding holds.
  TriangleSpan sub(size_t first, size_t n) const {
    TriangleSpan s;
    for (int k = 0; k < 9; ++k) s.coord[size_t(k)] = coord[size_t(k)] + first;
    s.count = n;
    return s;
  }
};

/// A growable list of triangles in that layout: a shaft's candidate occluders.
class TriangleList {
 public:
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  void clear() { size_ = 0; }  // keeps the storage
  void push_back(const Triangle& t) {
    if (size_ == coord_[0].size())
      for (auto& c : coord_) c.resize(padded(size_ + 1), 0.0f);
    const float v[9] = {t.a.x, t.a.y, t.a.z, t.b.x, t.b.y, t.b.z, t.c.x, t.c.y, t.c.z};
    for (size_t k = 0; k < 9; ++k) coord_[k][size_] = v[k];
    ++size_;
  }
  Triangle operator[](size_t i) const {
    auto at = [&](size_t k) { return coord_[k][i]; };
    return {{at(0), at(1), at(2)}, {at(3), at(4), at(5)}, {at(6), at(7), at(8)}};
  }
  TriangleSpan span() const {
    TriangleSpan s;
    for (size_t k = 0; k < 9; ++k) s.coord[k] = coord_[k].data();
    s.count = size_;
    return s;
  }

 private:
  std::array<std::vector<float>, 9> coord_;  // each at least padded(size_) long
  size_t size_ = 0;
};

}  // namespace penumbra::backend
