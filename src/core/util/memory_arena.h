// Bump allocator for per-sample objects (BSDFs, BxDFs): one per worker,
// Reset() after each camera sample, so the hot path never calls malloc.
#pragma once
#include <cstddef>
#include <algorithm>
#include <cstdlib>
#include <new>
#include <utility>
#include <vector>

namespace lsc {

class MemoryArena {
 public:
  explicit MemoryArena(size_t blockSize = 64 * 1024) : blockSize_(blockSize) {}
  ~MemoryArena() {
    for (auto &b : blocks_) std::free(b.first);
  }
  MemoryArena(const MemoryArena &) = delete;
  MemoryArena &operator=(const MemoryArena &) = delete;

  void *Alloc(size_t n) {
    n = (n + 15) & ~size_t(15);
    if (cur_ + n > curSize_) NextBlock(n);
    void *p = static_cast<char *>(curBlock_) + cur_;
    cur_ += n;
    return p;
  }
  // Objects allocated here must be trivially destructible or not need
  // destruction (their destructors are never run).
  template <typename T, typename... Args>
  T *New(Args &&...args) {
    return new (Alloc(sizeof(T))) T(std::forward<Args>(args)...);
  }
  void Reset() {
    blockIndex_ = 0;
    if (!blocks_.empty()) {
      curBlock_ = blocks_[0].first;
      curSize_ = blocks_[0].second;
    } else {
      curBlock_ = nullptr;
      curSize_ = 0;
    }
    cur_ = 0;
  }

 private:
  void NextBlock(size_t n) {
    // Reuse the next block if it is large enough, else allocate.
    while (blockIndex_ + 1 < blocks_.size()) {
      ++blockIndex_;
      if (blocks_[blockIndex_].second >= n) {
        curBlock_ = blocks_[blockIndex_].first;
        curSize_ = blocks_[blockIndex_].second;
        cur_ = 0;
        return;
      }
    }
    size_t size = std::max(n, blockSize_);
    void *b = std::aligned_alloc(64, (size + 63) & ~size_t(63));
    if (!b) throw std::bad_alloc();
    blocks_.emplace_back(b, size);
    blockIndex_ = blocks_.size() - 1;
    curBlock_ = b;
    curSize_ = size;
    cur_ = 0;
  }
  size_t blockSize_;
  std::vector<std::pair<void *, size_t>> blocks_;
  size_t blockIndex_ = 0;
  void *curBlock_ = nullptr;
  size_t curSize_ = 0, cur_ = 0;
};

}  // namespace lsc
