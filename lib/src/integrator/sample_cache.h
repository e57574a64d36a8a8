#pragma once
// The adaptive estimator's per-packet cache of visibility samples. Corner samples are found by
// their exact parameter position: neighbouring patches compute shared corners from the same
// doubles, so equal positions are equal keys. A flat open-addressing table, reused across
// packets (no allocation per sample once it has grown).

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <deque>
#include <utility>
#include <vector>

#include "ray_batch.h"
#include "sampler.h"

namespace penumbra::integrator {

// The table slot of a light position (exact doubles: shared corners are equal keys).
inline size_t position_hash(double s, double t) {
  uint64_t ks, kt;
  std::memcpy(&ks, &s, 8);
  std::memcpy(&kt, &t, 8);
  return size_t(mix64(ks ^ (kt * 0x9e3779b97f4a7c15ull)));
}

// Visibility of one light position from every lane of a packet.
struct Sample {
  double s, t;
  LaneMask visible = 0;
  uint32_t level_stamp = 0;
};

class SampleCache {
 public:
  void clear() {
    samples_.clear();
    std::fill(slots_.begin(), slots_.end(), kEmpty);
  }
  // A sample nobody else shares (jittered mode).
  uint32_t add(double s, double t) {
    samples_.push_back({s, t, 0, 0});
    return uint32_t(samples_.size() - 1);
  }
  // Returns the index of the sample at (s, t) and whether it is new.
  std::pair<uint32_t, bool> find_or_add(double s, double t) {
    if (2 * (samples_.size() + 1) > slots_.size()) grow();
    const size_t mask = slots_.size() - 1;
    for (size_t i = hash(s, t) & mask;; i = (i + 1) & mask) {
      if (slots_[i] == kEmpty) {
        slots_[i] = add(s, t);
        return {slots_[i], true};
      }
      const Sample& x = samples_[slots_[i]];
      if (x.s == s && x.t == t) return {slots_[i], false};
    }
  }
  // The index of the sample at (s, t), or -1 when there is none.
  int64_t find(double s, double t) const {
    if (slots_.empty()) return -1;
    const size_t mask = slots_.size() - 1;
    for (size_t i = hash(s, t) & mask;; i = (i + 1) & mask) {
      if (slots_[i] == kEmpty) return -1;
      const Sample& x = samples_[slots_[i]];
      if (x.s == s && x.t == t) return slots_[i];
    }
  }
  Sample& operator[](uint32_t i) { return samples_[i]; }
  const Sample& operator[](uint32_t i) const { return samples_[i]; }
  uint32_t size() const { return uint32_t(samples_.size()); }

 private:
  static constexpr uint32_t kEmpty = ~0u;
  static size_t hash(double s, double t) { return position_hash(s, t); }
  void grow() {
    std::vector<uint32_t> old;
    old.swap(slots_);
    slots_.assign(std::max<size_t>(64, 2 * old.size()), kEmpty);
    const size_t mask = slots_.size() - 1;
    for (uint32_t idx : old) {
      if (idx == kEmpty) continue;
      size_t i = hash(samples_[idx].s, samples_[idx].t) & mask;
      while (slots_[i] != kEmpty) i = (i + 1) & mask;
      slots_[i] = idx;
    }
  }
  std::vector<uint32_t> slots_;
  // A deque: queued rays hold pointers to samples' masks while more samples are added.
  std::deque<Sample> samples_;
};

}  // namespace penumbra::integrator
