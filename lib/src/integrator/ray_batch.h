#pragma once
// Collects shadow rays from anywhere (many points to one light sample, or one point to many) and
// traces them 16 at a time, writing each result as a bit into the caller's visibility mask.
// Narrower packets are used for the last few rays, and single rays alone, since Embree's wide
// traversal with few active lanes costs more than a narrow one.

#include <cstdint>

#include "../backend/ray_queries.h"

namespace penumbra::integrator {

using LaneMask = uint16_t;

class RayBatch {
 public:
  RayBatch(const backend::RayQueries& rays, backend::QueryCounters& counters)
      : rays_(rays), counters_(counters) {}

  /// Queues a ray from `origin` to `target` (callers flush() before reading results); when traced,
  /// `*mask |= bit` if it is unblocked and
  /// `(*tests)++` counts it for the point that owns it.
  void add(Vec3 origin, Vec3 target, LaneMask* mask, LaneMask bit, uint32_t* tests) {
    Vec3 d = target - origin;
    float dist = length(d);
    if (!(dist > 0)) {
      *mask |= bit;
      return;
    }
    if (count_ == 0) packet_.clear();
    // Stop just short of the light: it is not geometry, but a surface it lies on may be.
    packet_.set(count_, origin, d / dist, dist * (1 - 1e-4f));
    slot_[count_] = mask;
    bit_[count_] = bit;
    tests_[count_] = tests;
    if (++count_ == 16) flush();
  }

  /// Queues a shadow ray from a surface point's `origin` to `target`, unless the target lies
  /// below the surface's horizon (the plane through `horizon_point` with `horizon_normal`,
  /// ShadingPoint's): there the surface itself blocks it, and no ray is traced or counted. A
  /// smooth mesh's shading normal can lean past its facet's, and a ray into the facet starts on
  /// it: it would hit or miss the facet by rounding, pixels black or lit at random.
  void add_from_surface(Vec3 origin, Vec3 horizon_point, Vec3 horizon_normal, Vec3 target,
                        LaneMask* mask, LaneMask bit, uint32_t* tests) {
    if (dot(horizon_normal, target - horizon_point) > 0) add(origin, target, mask, bit, tests);
  }

  /// Queues a ray from `origin` along the unit direction `dir` to infinity (a sky direction).
  void add_direction(Vec3 origin, Vec3 dir, LaneMask* mask, LaneMask bit, uint32_t* tests) {
    if (count_ == 0) packet_.clear();
    packet_.set(count_, origin, dir, INFINITY);
    slot_[count_] = mask;
    bit_[count_] = bit;
    tests_[count_] = tests;
    if (++count_ == 16) flush();
  }

  void flush() {
    if (count_ == 0) return;
    if (count_ == 1) {
      backend::Ray r{{packet_.org_x[0], packet_.org_y[0], packet_.org_z[0]},
                     {packet_.dir_x[0], packet_.dir_y[0], packet_.dir_z[0]},
                     0,
                     packet_.tfar[0]};
      packet_.occluded[0] = rays_.occluded(r, counters_);
    } else if (count_ <= 4) {
      narrow<4>();
    } else if (count_ <= 8) {
      narrow<8>();
    } else {
      rays_.occluded(packet_, counters_);
    }
    for (int i = 0; i < count_; ++i) {
      ++*tests_[i];
      if (!packet_.occluded[i]) *slot_[i] |= bit_[i];
    }
    count_ = 0;
  }

 private:
  template <int N>
  void narrow() {
    backend::ShadowPacket<N> p;
    for (int i = 0; i < N; ++i) {
      p.org_x[i] = packet_.org_x[i], p.org_y[i] = packet_.org_y[i], p.org_z[i] = packet_.org_z[i];
      p.dir_x[i] = packet_.dir_x[i], p.dir_y[i] = packet_.dir_y[i], p.dir_z[i] = packet_.dir_z[i];
      p.tnear[i] = packet_.tnear[i], p.tfar[i] = packet_.tfar[i];
      p.valid[i] = i < count_ ? -1 : 0;
    }
    rays_.occluded(p, counters_);
    for (int i = 0; i < count_; ++i) packet_.occluded[i] = p.occluded[i];
  }

  const backend::RayQueries& rays_;
  backend::QueryCounters& counters_;
  backend::ShadowPacket<16> packet_;
  LaneMask* slot_[16];
  LaneMask bit_[16];
  uint32_t* tests_[16];
  int count_ = 0;
};

}  // namespace penumbra::integrator
