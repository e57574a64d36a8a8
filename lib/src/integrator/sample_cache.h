#pragma once
// The adaptive estimator's per-packet cache of visibility samples. Corner samples are found by
// their exact parameter position: neighbouring patches compute shared corners from the same
// doubles, so equal positions are equal keys. A flat open-addressing table, reused across
// packets (no allocation per sample once it has grown).

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

#include "ray_batch.h"
#include "sampler.h"

namespace penumbra::integrator {

// Visibility of one light position from every lane of a packet.
struct Sample {
  double s, t;
  LaneMask visible = 0;
  uint32_t level_stamp = 0;
};

// A table of entries found by their exact light position (entries with members s and t), open
// addressing over a flat array of slots: what the cache below and a block's perimeter table
// (ring_samples.h) both are. `Storage` keeps the entries (a StableVector where pointers into them
// must stay valid while more are added).
template <class Entry, class Storage = std::vector<Entry>>
class PositionTable {
 public:
  void clear() {
    entries_.clear();
    std::fill(slots_.begin(), slots_.end(), kEmpty);
  }
  // An entry nobody else shares (the cache's jittered samples).
  uint32_t add(double s, double t) {
    entries_.push_back(Entry{s, t});
    return uint32_t(entries_.size() - 1);
  }
  // Returns the index of the entry at (s, t) and whether it is new.
  std::pair<uint32_t, bool> find_or_add(double s, double t) {
    if (2 * (entries_.size() + 1) > slots_.size()) grow();
    const size_t mask = slots_.size() - 1;
    for (size_t i = hash(s, t) & mask;; i = (i + 1) & mask) {
      if (slots_[i] == kEmpty) {
        slots_[i] = add(s, t);
        return {slots_[i], true};
      }
      const Entry& x = entries_[slots_[i]];
      if (x.s == s && x.t == t) return {slots_[i], false};
    }
  }
  // The index of the entry at (s, t), or -1 when there is none.
  int64_t find(double s, double t) const {
    if (slots_.empty()) return -1;
    const size_t mask = slots_.size() - 1;
    for (size_t i = hash(s, t) & mask;; i = (i + 1) & mask) {
      if (slots_[i] == kEmpty) return -1;
      const Entry& x = entries_[slots_[i]];
      if (x.s == s && x.t == t) return slots_[i];
    }
  }
  Entry& operator[](uint32_t i) { return entries_[i]; }
  const Entry& operator[](uint32_t i) const { return entries_[i]; }
  uint32_t size() const { return uint32_t(entries_.size()); }

 private:
  static constexpr uint32_t kEmpty = ~0u;
  static size_t hash(double s, double t) {
    uint64_t ks, kt;
    std::memcpy(&ks, &s, 8);
    std::memcpy(&kt, &t, 8);
    return size_t(mix64(ks ^ (kt * 0x9e3779b97f4a7c15ull)));
  }
  void grow() {
    std::vector<uint32_t> old;
    old.swap(slots_);
    slots_.assign(std::max<size_t>(64, 2 * old.size()), kEmpty);
    const size_t mask = slots_.size() - 1;
    for (uint32_t idx : old) {
      if (idx == kEmpty) continue;
      size_t i = hash(entries_[idx].s, entries_[idx].t) & mask;
      while (slots_[i] != kEmpty) i = (i + 1) & mask;
      slots_[i] = idx;
    }
  }
  std::vector<uint32_t> slots_;
  Storage entries_;
};

// Entries in chunks of fixed size that are kept when cleared: their addresses stay valid while
// more are added (queued rays hold pointers to samples' masks), and a packet's samples reuse the
// memory of the packet before (a deque freed and allocated its blocks again at every packet).
template <class T, size_t kChunk = 256>
class StableVector {
 public:
  void push_back(const T& value) {
    if (size_ == chunks_.size() * kChunk) chunks_.push_back(std::make_unique<T[]>(kChunk));
    chunks_[size_ / kChunk][size_ % kChunk] = value;
    ++size_;
  }
  void clear() { size_ = 0; }
  size_t size() const { return size_; }
  T& operator[](size_t i) { return chunks_[i / kChunk][i % kChunk]; }
  const T& operator[](size_t i) const { return chunks_[i / kChunk][i % kChunk]; }

 private:
  std::vector<std::unique_ptr<T[]>> chunks_;
  size_t size_ = 0;
};

using SampleCache = PositionTable<Sample, StableVector<Sample>>;

}  // namespace penumbra::integrator
