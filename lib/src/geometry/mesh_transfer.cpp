// The memory file between the mesh-reading helper and its caller (mesh_transfer.h).

#include "mesh_transfer.h"

#include <sys/mman.h>
#include <unistd.h>

#include <new>

namespace penumbra::geometry {
namespace {

size_t aligned(size_t n) {
  return (n + kTransferAlign - 1) / kTransferAlign * kTransferAlign;
}

}  // namespace

SharedArena::SharedArena(int fd, size_t capacity) : fd_(fd) {
  if (capacity == 0 || ::ftruncate(fd, off_t(capacity)) != 0) return;
  void* p = ::mmap(nullptr, capacity, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (p == MAP_FAILED) return;  // the heap, then appended
  base_ = static_cast<char*>(p);
  capacity_ = capacity;
}

SharedArena::~SharedArena() {
  if (base_) ::munmap(base_, capacity_);
}

bool SharedArena::contains(const void* p) const {
  const char* c = static_cast<const char*>(p);
  return base_ && c >= base_ && c < base_ + capacity_;
}

void* SharedArena::do_allocate(size_t bytes, size_t alignment) {
  const size_t at = aligned(used_);
  if (base_ && alignment <= kTransferAlign && bytes <= capacity_ - std::min(at, capacity_)) {
    used_ = at + bytes;
    return base_ + at;
  }
  return ::operator new(bytes, std::align_val_t(std::max(alignment, alignof(std::max_align_t))));
}

void SharedArena::do_deallocate(void* p, size_t bytes, size_t alignment) {
  if (!contains(p)) {
    // The unsized form: clang leaves sized deallocation off by default.
    ::operator delete(p, std::align_val_t(std::max(alignment, alignof(std::max_align_t))));
    return;
  }
  // A bump allocator: only the last block can be given back (a vector that grew last).
  if (static_cast<char*>(p) + bytes == base_ + used_) used_ = size_t(static_cast<char*>(p) - base_);
}

bool SharedArena::append(const void* data, size_t bytes, uint64_t& offset) {
  offset = aligned(used_);
  if (!write_at(data, bytes, offset)) return false;
  used_ = offset + bytes;
  return true;
}

bool SharedArena::place(const void* data, size_t bytes, uint64_t& offset) {
  if (contains(data)) {
    offset = uint64_t(static_cast<const char*>(data) - base_);
    return true;
  }
  return append(data, bytes, offset);
}

bool SharedArena::write_at(const void* data, size_t bytes, uint64_t offset) {
  const char* p = static_cast<const char*>(data);
  for (size_t done = 0; done < bytes;) {
    const ssize_t w = ::pwrite(fd_, p + done, bytes - done, off_t(offset + done));
    if (w <= 0) return false;
    done += size_t(w);
  }
  return true;
}

bool SharedArena::finish(const std::string& header) {
  uint64_t offset = 0;
  if (!append(header.data(), header.size(), offset)) return false;
  // The header's offset right after it, where the reader looks (the file's last 8 bytes).
  const uint64_t end = used_;
  return write_at(&offset, 8, end) && ::ftruncate(fd_, off_t(end + 8)) == 0;
}

TransferReader::TransferReader(const char* data, size_t size) : data_(data) {
  if (size < 8) return;
  uint64_t header = 0;
  std::memcpy(&header, data + size - 8, 8);
  if (header > size - 8) return;
  header_ = at_ = size_t(header);
  end_ = size - 8;
  valid_ = true;
}

}  // namespace penumbra::geometry
