#pragma once
// How the mesh-reading helper hands its arrays back (isolated_read.h): through a memory file
// (memfd) its caller creates, which the helper builds its arrays in, so that they are written
// once and copied once (a pipe cost three copies; on a fresh page each copy costs 2-3x its warm
// time, measured). The file's layout:
//
//   the arrays, each aligned to kTransferAlign bytes, where the helper built them
//   a header: flags, texts, and each array's offset and size, in the order both sides agree on
//   the header's offset, the last 8 bytes
//
// The reader checks every offset and size against the file, so a helper that died half-way, or
// wrote garbage, is an incomplete mesh, never a read out of bounds.

#include <array>
#include <cstdint>
#include <cstring>
#include <memory_resource>
#include <string>
#include <type_traits>
#include <vector>

namespace penumbra::geometry {

constexpr size_t kTransferAlign = 64;

/// The helper's side: a memory resource over the memory file (bump allocation; what does not
/// fit, or all of it when the file cannot be mapped, comes from the heap and is appended).
class SharedArena final : public std::pmr::memory_resource {
 public:
  /// Maps `capacity` bytes of the memory file `fd` (sparse: pages exist once touched).
  SharedArena(int fd, size_t capacity);
  ~SharedArena() override;
  SharedArena(const SharedArena&) = delete;
  SharedArena& operator=(const SharedArena&) = delete;

  /// The file offset of `bytes` at `data`: where it is, when it lies in the file; else it is
  /// appended. False when the file cannot be written.
  bool place(const void* data, size_t bytes, uint64_t& offset);
  /// Whether the memory file is mapped (else allocations come from the heap).
  bool mapped() const { return base_ != nullptr; }
  /// Writes the header and its offset after everything placed, and trims the file.
  bool finish(const std::string& header);

 private:
  void* do_allocate(size_t bytes, size_t alignment) override;
  void do_deallocate(void* p, size_t bytes, size_t alignment) override;
  bool do_is_equal(const std::pmr::memory_resource& other) const noexcept override {
    return this == &other;
  }
  bool contains(const void* p) const;
  bool append(const void* data, size_t bytes, uint64_t& offset);
  bool write_at(const void* data, size_t bytes, uint64_t offset);

  int fd_;
  char* base_ = nullptr;
  size_t capacity_ = 0, used_ = 0;
};

/// Builds the header: flags, texts, arrays (as offset and size), in order.
class TransferHeader {
 public:
  explicit TransferHeader(SharedArena& arena) : arena_(arena) {}
  void bytes(const void* data, size_t n) { text_.append(static_cast<const char*>(data), n); }
  void text(const std::string& s) {
    const uint64_t n = s.size();
    bytes(&n, 8);
    bytes(s.data(), s.size());
  }
  template <typename Vector>
  void array(const Vector& v) {
    const uint64_t size = v.size() * sizeof(v[0]);
    uint64_t offset = 0;
    if (size && !arena_.place(v.data(), size, offset)) ok_ = false;
    bytes(&offset, 8);
    bytes(&size, 8);
  }
  /// Writes it; false when the file could not be written.
  bool finish() { return ok_ && arena_.finish(text_); }

 private:
  SharedArena& arena_;
  std::string text_;
  bool ok_ = true;
};

/// The caller's side: reads a mapped memory file in the header's order.
class TransferReader {
 public:
  TransferReader(const char* data, size_t size);
  /// False when the file has no valid header.
  bool valid() const { return valid_; }
  bool bytes(void* out, size_t n) {
    if (n == 0) return true;
    if (end_ - at_ < n) return false;
    std::memcpy(out, data_ + at_, n);
    at_ += n;
    return true;
  }
  bool text(std::string& s) {
    uint64_t n = 0;
    if (!bytes(&n, 8) || n > end_ - at_) return false;
    s.assign(data_ + at_, n);
    at_ += n;
    return true;
  }
  /// An array of T (copied as elements: its offset is aligned). Keeps one element of capacity
  /// to spare: Embree can then share positions (ray_queries.h).
  template <typename T>
  bool array(std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T> && alignof(T) <= kTransferAlign);
    uint64_t offset = 0, size = 0;
    if (!bytes(&offset, 8) || !bytes(&size, 8)) return false;
    if (size == 0) return v.clear(), true;
    if (offset % kTransferAlign != 0 || offset > header_ || size > header_ - offset ||
        size % sizeof(T) != 0)
      return false;
    const T* first = reinterpret_cast<const T*>(data_ + offset);
    const size_t count = size / sizeof(T);
    v.reserve(count + 1);
    v.assign(first, first + count);
    return true;
  }

 private:
  const char* data_;
  size_t header_ = 0, at_ = 0, end_ = 0;
  bool valid_ = false;
};

}  // namespace penumbra::geometry
