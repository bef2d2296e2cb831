// SPDX-License-Identifier: AGPL-3.0-or-later
// Lock-free hand-off between the simulator's threads (STYLE.md: snapshots through a lock-free
// buffer, never a shared live buffer). Both are wait-free for their single writer and reader,
// allocate nothing after construction and use std::atomic only.
#pragma once
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace tetdrill::haptics {

/// Triple buffer: one writer publishes whole values of T, one reader always gets the newest
/// complete value. Neither side ever waits. T must be trivially copyable.
template <typename T>
class TripleBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "TripleBuffer holds plain snapshots");

 public:
  TripleBuffer() = default;
  explicit TripleBuffer(const T& initial) { slots_.fill(initial); }

  /// Writer: publishes v (copies it into the writer's slot and swaps that slot to the middle).
  void write(const T& v) {
    slots_[back_] = v;
    back_ = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel) &
            kIndex;
  }
  /// Reader: the newest published value (the previous one again when nothing new came).
  /// `fresh` tells whether it is new since the last read.
  const T& read(bool* fresh = nullptr) {
    const bool isNew = (middle_.load(std::memory_order_relaxed) & kFresh) != 0;
    if (isNew) {
      front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    }
    if (fresh != nullptr) *fresh = isNew;
    return slots_[front_];
  }

 private:
  static constexpr std::uint8_t kIndex = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;
  std::array<T, 3> slots_{};
  std::uint8_t back_ = 0;                // writer only
  std::atomic<std::uint8_t> middle_{1};  // shared
  std::uint8_t front_ = 2;               // reader only
};

/// Bounded single-producer single-consumer ring of trivially copyable items. push() fails (returns
/// false) when full instead of waiting; the producer decides what that means.
template <typename T>
class SpscQueue {
  static_assert(std::is_trivially_copyable_v<T>, "SpscQueue holds plain items");

 public:
  /// capacity is rounded up to a power of two.
  explicit SpscQueue(std::size_t capacity) {
    std::size_t c = 2;
    while (c < capacity) c <<= 1;
    items_.resize(c);
    mask_ = c - 1;
  }
  bool push(const T& v) {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    if (h - tailCache_ > mask_) {
      tailCache_ = tail_.load(std::memory_order_acquire);
      if (h - tailCache_ > mask_) return false;
    }
    items_[h & mask_] = v;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  bool pop(T& out) {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == headCache_) {
      headCache_ = head_.load(std::memory_order_acquire);
      if (t == headCache_) return false;
    }
    out = items_[t & mask_];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }
  [[nodiscard]] std::size_t capacity() const { return mask_ + 1; }

 private:
  std::vector<T> items_;
  std::size_t mask_ = 0;
  alignas(64) std::atomic<std::size_t> head_{0};
  std::size_t tailCache_ = 0;  // producer's view of tail
  alignas(64) std::atomic<std::size_t> tail_{0};
  std::size_t headCache_ = 0;  // consumer's view of head
};

/// Changed root tets for the renderer: a bounded queue of ids plus a per-root generation counter
/// (bumped on every change) so that a consumer that missed ids after an overflow can still find
/// what changed by comparing generations.
class ChangedRootChannel {
 public:
  ChangedRootChannel(std::size_t numRoots, std::size_t queueCapacity)
      : queue_(queueCapacity), generation_(numRoots) {}

  /// Producer (collision thread).
  void publish(std::uint32_t root) {
    if (root >= generation_.size()) return;
    generation_[root].fetch_add(1, std::memory_order_release);
    if (!queue_.push(root)) overflowed_.store(true, std::memory_order_release);
  }
  /// Consumer: next changed root id; false when the queue is empty.
  bool pop(std::uint32_t& root) { return queue_.pop(root); }
  /// Consumer: true (once) when ids were dropped; then scan generations to resynchronise.
  bool takeOverflow() { return overflowed_.exchange(false, std::memory_order_acq_rel); }
  [[nodiscard]] std::uint32_t generation(std::uint32_t root) const {
    return generation_[root].load(std::memory_order_acquire);
  }
  [[nodiscard]] std::size_t numRoots() const { return generation_.size(); }

 private:
  SpscQueue<std::uint32_t> queue_;
  std::vector<std::atomic<std::uint32_t>> generation_;
  std::atomic<bool> overflowed_{false};
};

}  // namespace tetdrill::haptics
