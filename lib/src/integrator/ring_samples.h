#pragma once
// What a block's perimeter saw of one light, sample by sample: for every light position its
// points' packets traced (or inferred), how many perimeter points have it and how many saw it
// lit. The block's interior packets take a position every perimeter point saw the same way
// without a ray (AdaptiveParams::ring_inference). Positions are exact doubles on the lattice of
// the initial patches and their midpoint splits, which every packet of the block shares.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sample_cache.h"

namespace penumbra::integrator {

class RingSamples {
 public:
  struct Entry {
    double s = 0, t = 0;
    uint32_t points = 0;  // perimeter points that have the position
    uint32_t lit = 0;     // ... and saw it lit
  };
  void clear() {
    entries_.clear();
    std::fill(slots_.begin(), slots_.end(), kEmpty);
    points_ = proven_ = 0;
    usable_ = true;
  }
  /// Adds what `points` perimeter points saw of (s, t), `lit` of them lit.
  void add(double s, double t, uint32_t points, uint32_t lit) {
    if (2 * (entries_.size() + 1) > slots_.size()) grow();
    const size_t mask = slots_.size() - 1;
    for (size_t i = position_hash(s, t) & mask;; i = (i + 1) & mask) {
      if (slots_[i] == kEmpty) {
        slots_[i] = uint32_t(entries_.size());
        entries_.push_back({s, t, 0, 0});
      }
      Entry& e = entries_[slots_[i]];
      if (e.s == s && e.t == t) {
        e.points += points;
        e.lit += lit;
        return;
      }
    }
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
    if (!usable_ || points_ == 0 || slots_.empty()) return -1;
    const size_t mask = slots_.size() - 1;
    for (size_t i = position_hash(s, t) & mask;; i = (i + 1) & mask) {
      if (slots_[i] == kEmpty) return -1;
      const Entry& e = entries_[slots_[i]];
      if (e.s != s || e.t != t) continue;
      if (e.points != points_) return -1;
      if (e.lit == points_) return 1;
      return e.lit == 0 && proven_ == 0 ? 0 : -1;
    }
  }

 private:
  static constexpr uint32_t kEmpty = ~0u;
  void grow() {
    slots_.assign(std::max<size_t>(64, 2 * slots_.size()), kEmpty);
    const size_t mask = slots_.size() - 1;
    for (uint32_t idx = 0; idx < entries_.size(); ++idx) {
      size_t i = position_hash(entries_[idx].s, entries_[idx].t) & mask;
      while (slots_[i] != kEmpty) i = (i + 1) & mask;
      slots_[i] = idx;
    }
  }
  std::vector<uint32_t> slots_;
  std::vector<Entry> entries_;
  uint32_t points_ = 0, proven_ = 0;
  bool usable_ = true;
};

}  // namespace penumbra::integrator
