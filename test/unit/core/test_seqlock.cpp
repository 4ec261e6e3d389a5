#include "amr/core/seqlock.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace amr::core {
namespace {

// A value whose fields must always agree: a torn read breaks the invariant.
struct Sample {
  std::uint64_t counter = 0;
  double twice = 0.0;
  std::uint64_t check = 0;  // ~counter
};

TEST(SeqLock, ReadersNeverSeeATornValue) {
  // The initial value must satisfy the invariant too: readers start before the first write.
  SeqLock<Sample> lock(Sample{0, 0.0, ~std::uint64_t{0}});
  std::atomic<bool> done{false};
  constexpr std::uint64_t kWrites = 200'000;
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kWrites; ++i) {
      lock.write({i, 2.0 * static_cast<double>(i), ~i});
    }
    done = true;
  });
  std::vector<std::thread> readers;
  std::atomic<std::uint64_t> torn{0};
  for (int r = 0; r < 2; ++r) {
    readers.emplace_back([&] {
      std::uint64_t last = 0;
      while (!done) {
        const Sample s = lock.read();
        if (s.check != ~s.counter || s.twice != 2.0 * static_cast<double>(s.counter) ||
            s.counter < last) {
          ++torn;
        }
        last = s.counter;
      }
    });
  }
  writer.join();
  for (auto& t : readers) {
    t.join();
  }
  EXPECT_EQ(torn.load(), 0U);
  EXPECT_EQ(lock.read().counter, kWrites);
}

TEST(TripleBuffer, ReaderGetsOnlyWholePublishedValues) {
  constexpr std::size_t kSize = 4096;
  TripleBuffer<std::vector<std::uint32_t>> buffer(std::vector<std::uint32_t>(kSize, 0));
  std::atomic<bool> done{false};
  constexpr std::uint32_t kFrames = 5000;
  std::thread writer([&] {
    for (std::uint32_t frame = 1; frame <= kFrames; ++frame) {
      auto& slot = buffer.back();
      for (auto& x : slot) {
        x = frame;
      }
      buffer.publish();
    }
    done = true;
  });
  std::uint32_t last = 0;
  std::uint64_t torn = 0;
  std::uint64_t seen = 0;
  for (;;) {
    const bool finished = done.load();  // read before fetch: nothing can be missed after it
    if (!buffer.fetch()) {
      if (finished) {
        break;
      }
      continue;
    }
    const auto& frame = buffer.front();
    for (const auto x : frame) {
      torn += x != frame.front() ? 1 : 0;
    }
    torn += frame.front() < last ? 1 : 0;
    last = frame.front();
    ++seen;
  }
  writer.join();
  EXPECT_EQ(torn, 0U);
  EXPECT_GT(seen, 0U);
  EXPECT_EQ(buffer.front().front(), kFrames);
}

}  // namespace
}  // namespace amr::core
