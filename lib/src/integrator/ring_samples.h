#pragma once
// What a block's perimeter saw of one light, sample by sample: for every light position its
// points' packets traced (or inferred), how many perimeter points have it and how many saw it
// lit. The block's interior packets take a position every perimeter point saw the same way
// without a ray (AdaptiveParams::ring_inference). Positions are exact doubles on the lattice of
// the initial patches and their midpoint splits, which every packet of the block shares.

#include <cstdint>

#include "sample_cache.h"

namespace penumbra::integrator {

class RingSamples {
 public:
  void clear() {
    table_.clear();
    points_ = proven_ = 0;
    usable_ = true;
  }
  /// Adds what `points` perimeter points saw of (s, t), `lit` of them lit.
  void add(double s, double t, uint32_t points, uint32_t lit) {
    Entry& e = table_[table_.find_or_add(s, t).first];
    e.points += points;
    e.lit += lit;
  }
  /// A perimeter point that traced the light (`proven`: lit at every position, no samples).
  void count_point(bool proven) { ++(proven ? proven_ : points_); }
  /// A perimeter point the table cannot speak for (the light below its horizon, a fallback's
  /// estimate, another lattice): nothing is inferred.
  void spoil() { usable_ = false; }
  /// The perimeter points counted so far.
  uint32_t counted() const { return points_ + proven_; }

  /// Lit (1) or dark (0) where every perimeter point saw (s, t) so; -1 otherwise.
  int agreed(double s, double t) const {
    if (!usable_ || points_ == 0) return -1;
    const int64_t i = table_.find(s, t);
    if (i < 0) return -1;
    const Entry& e = table_[uint32_t(i)];
    if (e.points != points_) return -1;
    if (e.lit == points_) return 1;
    return e.lit == 0 && proven_ == 0 ? 0 : -1;
  }

 private:
  struct Entry {
    double s = 0, t = 0;
    uint32_t points = 0;  // perimeter points that have the position
    uint32_t lit = 0;     // ... and saw it lit
  };
  PositionTable<Entry> table_;
  uint32_t points_ = 0, proven_ = 0;
  bool usable_ = true;
};

}  // namespace penumbra::integrator
