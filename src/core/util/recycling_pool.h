// RecyclingPool: work items handed out and returned by the stages of a TBB
// pipeline (the render driver's tiles, bdpt's units, mlt's chains). A
// pipeline with n tokens has at most n items in flight, so at most n are
// ever made; each keeps its buffers (a tile's film, a splat list) from one
// use to the next instead of allocating them per work item.
#pragma once
#include <memory>
#include <mutex>
#include <vector>

namespace lsc {

template <typename T>
class RecyclingPool {
 public:
  // A free item, or a new (default-constructed) one.
  T *Acquire() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) {
      items_.push_back(std::make_unique<T>());
      return items_.back().get();
    }
    T *item = free_.back();
    free_.pop_back();
    return item;
  }
  void Release(T *item) {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(item);
  }
  // Every item made so far (not thread-safe: after the pipeline).
  const std::vector<std::unique_ptr<T>> &Items() const { return items_; }

 private:
  std::vector<std::unique_ptr<T>> items_;
  std::vector<T *> free_;
  std::mutex mutex_;
};

}  // namespace lsc
