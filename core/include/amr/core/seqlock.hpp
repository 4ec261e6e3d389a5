#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace amr::core {

/// Latest-value buffer for a small trivially copyable T: one writer, any number of readers.
///
/// Real-time safe on both sides: write() is wait-free; read() is lock-free (it retries only
/// while a write overlaps it) and neither allocates. The value is kept as atomic words so the
/// concurrent copy is not a data race (ThreadSanitizer-clean), unlike a plain seqlock.
/// Typical use: the control loop publishes odometry; the velocity command crosses the other way.
template <class T>
class SeqLock {
  static_assert(std::is_trivially_copyable_v<T>, "SeqLock holds trivially copyable values");
  static constexpr std::size_t kWords =
      (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);

 public:
  explicit SeqLock(const T& initial = T{}) noexcept { write(initial); }

  /// Single writer only. Wait-free, no allocation.
  void write(const T& value) noexcept {
    std::array<std::uint64_t, kWords> words{};
    std::memcpy(words.data(), &value, sizeof(T));
    const std::uint64_t seq = sequence_.load(std::memory_order_relaxed);
    sequence_.store(seq + 1, std::memory_order_relaxed);  // odd: write in progress
    // Release stores (not a fence: TSan does not model fences) keep the odd sequence ahead of
    // every word, so a reader that sees a new word also sees the write in progress.
    for (std::size_t i = 0; i < kWords; ++i) {
      words_[i].store(words[i], std::memory_order_release);
    }
    sequence_.store(seq + 2, std::memory_order_release);
  }

  /// Any thread. Returns a value that was written whole by one write().
  T read() const noexcept {
    std::array<std::uint64_t, kWords> words{};
    std::uint64_t before = 0;
    std::uint64_t after = 0;
    do {
      before = sequence_.load(std::memory_order_acquire);
      // Acquire loads keep the second sequence read after every word read.
      for (std::size_t i = 0; i < kWords; ++i) {
        words[i] = words_[i].load(std::memory_order_acquire);
      }
      after = sequence_.load(std::memory_order_relaxed);
    } while ((before & 1U) != 0 || before != after);
    T value{};
    std::memcpy(static_cast<void*>(&value), words.data(), sizeof(T));
    return value;
  }

  /// Number of completed writes (the initial value counts as one).
  std::uint64_t version() const noexcept { return sequence_.load(std::memory_order_acquire) / 2; }

 private:
  std::atomic<std::uint64_t> sequence_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

/// Triple buffer for large values (grids, scans): one writer, one reader, both wait-free.
/// The writer fills back(), then publish(); the reader calls fetch() and reads front().
/// Each side owns its slot exclusively, so no copy happens under contention and neither side
/// ever blocks the other. No allocation after construction.
template <class T>
class TripleBuffer {
 public:
  TripleBuffer() = default;
  explicit TripleBuffer(const T& initial) : slots_{initial, initial, initial} {}

  /// Writer side: the slot to fill.
  T& back() noexcept { return slots_[back_]; }
  /// Writer side: makes back() the newest value; the writer gets a fresh slot.
  void publish() noexcept {
    const std::uint32_t previous = middle_.exchange(back_ | kFreshBit, std::memory_order_acq_rel);
    back_ = previous & kIndexMask;
  }

  /// Reader side: takes the newest published value if there is one; true when it changed.
  bool fetch() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFreshBit) == 0) {
      return false;
    }
    const std::uint32_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = previous & kIndexMask;
    return true;
  }
  /// Reader side: the value taken by the last fetch().
  const T& front() const noexcept { return slots_[front_]; }
  T& front() noexcept { return slots_[front_]; }

 private:
  static constexpr std::uint32_t kFreshBit = 4;
  static constexpr std::uint32_t kIndexMask = 3;
  std::array<T, 3> slots_{};
  std::uint32_t back_ = 0;                // writer-owned
  std::atomic<std::uint32_t> middle_{1};  // shared
  std::uint32_t front_ = 2;               // reader-owned
};

}  // namespace amr::core
