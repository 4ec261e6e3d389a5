#include "amr/traffic/arbiter_journal.hpp"

#include <gtest/gtest.h>

#include "amr/test_support/temp_dir.hpp"
#include "amr/traffic/region_arbiter.hpp"
#include "arbiter_fixture.hpp"

namespace amr::traffic {
namespace {

using testing::release;
using testing::reserve;
using testing::three_regions;

TEST(ArbiterJournal, RecordsRoundTripIncludingOddIds) {
  for (const std::string& id :
       std::vector<std::string>{"r1", "robot with space", "100%", "", "ümlaut\n"}) {
    JournalRecord r;
    r.kind = JournalRecord::Kind::grant;
    r.robot_id = id;
    r.region_id = "reg " + id;
    const std::string line = ArbiterJournal::encode(r);
    ASSERT_EQ(line.back(), '\n');
    EXPECT_EQ(line.find('\n'), line.size() - 1);
    JournalRecord back;
    ASSERT_TRUE(ArbiterJournal::decode(std::string_view(line).substr(0, line.size() - 1), back));
    EXPECT_EQ(back.robot_id, id);
    EXPECT_EQ(back.region_id, "reg " + id);
  }
}

TEST(ArbiterJournal, FlippedByteIsDetected) {
  JournalRecord r;
  r.kind = JournalRecord::Kind::cursor;
  r.robot_id = "r1";
  r.cursor = {3, 42};
  std::string line = ArbiterJournal::encode(r);
  line.pop_back();
  for (std::size_t i = 0; i < line.size(); ++i) {
    std::string bad = line;
    bad[i] = static_cast<char>(bad[i] ^ 0x01);
    JournalRecord out;
    EXPECT_FALSE(ArbiterJournal::decode(bad, out)) << "byte " << i;
  }
}

TEST(ArbiterJournal, GrantsSurviveARestart) {
  MemoryJournalStorage storage;
  core::SimClock clock;
  {
    ArbiterJournal journal(storage);
    RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock, &journal);
    ASSERT_TRUE(arbiter.restore().ok());
    (void)arbiter.handle(reserve("r1", {"a"}, 1));
    (void)arbiter.handle(reserve("r2", {"b", "c"}, 4));
    (void)arbiter.handle(reserve("r3", {"a"}, 1));  // queued: not journaled
  }
  ArbiterJournal journal(storage);
  RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock, &journal);
  const auto replay = arbiter.restore();
  ASSERT_TRUE(replay.ok());
  EXPECT_EQ(replay->dropped_bytes, 0U);
  EXPECT_EQ(arbiter.holder_of("a"), "r1");
  EXPECT_EQ(arbiter.holder_of("b"), "r2");
  EXPECT_EQ(arbiter.holder_of("c"), "r2");
  const auto states = arbiter.region_states();
  EXPECT_TRUE(states[0].holder_unconfirmed);
  EXPECT_TRUE(states[0].holder_lost);
  // Cursors survived: an old ticket replayed by the network is still stale.
  EXPECT_EQ(arbiter.handle(reserve("r2", {"a"}, 4))[0].reason, ReplyReason::duplicate);
  // Re-assertion confirms the holder.
  EXPECT_EQ(arbiter.handle(reserve("r1", {"a"}, 2))[0].status, ReplyStatus::granted);
  EXPECT_FALSE(arbiter.region_states()[0].holder_lost);
  // The queue was not journaled; the waiter's re-sent request queues again.
  EXPECT_EQ(arbiter.handle(reserve("r3", {"a"}, 2))[0].status, ReplyStatus::queued);
}

TEST(ArbiterJournal, TornAndCorruptTailsAreCutAndReported) {
  MemoryJournalStorage storage;
  core::SimClock clock;
  {
    ArbiterJournal journal(storage);
    RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock, &journal);
    ASSERT_TRUE(arbiter.restore().ok());
    (void)arbiter.handle(reserve("r1", {"a"}, 1));
  }
  const std::string good = storage.contents();
  for (const std::string& tail : {std::string("0badf00d grant b r2"),    // torn: no newline
                                  std::string("0badf00d grant b r2\n"),  // bad CRC
                                  std::string("\n"), std::string("garbage\n")}) {
    storage.contents() = good + tail;
    ArbiterJournal journal(storage);
    RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock, &journal);
    const auto replay = arbiter.restore();
    ASSERT_TRUE(replay.ok());
    EXPECT_EQ(replay->dropped_bytes, tail.size());
    EXPECT_FALSE(replay->problem.empty());
    EXPECT_EQ(arbiter.holder_of("a"), "r1");
    EXPECT_FALSE(arbiter.holder_of("b"));
    EXPECT_EQ(storage.contents(), good) << "the cut journal is compacted to the good records";
  }
}

TEST(ArbiterJournal, StorageFailureDeniesAndChangesNothing) {
  MemoryJournalStorage storage;
  core::SimClock clock;
  ArbiterJournal journal(storage);
  RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock, &journal);
  ASSERT_TRUE(arbiter.restore().ok());
  storage.set_fail_appends(true);
  const auto r = arbiter.handle(reserve("r1", {"a"}, 1));
  ASSERT_EQ(r.size(), 1U);
  EXPECT_EQ(r[0].status, ReplyStatus::denied);
  EXPECT_EQ(r[0].reason, ReplyReason::storage_error);
  EXPECT_FALSE(arbiter.holder_of("a"));
  storage.set_fail_appends(false);
  EXPECT_EQ(arbiter.handle(reserve("r1", {"a"}, 1))[0].status, ReplyStatus::granted);
}

TEST(ArbiterJournal, RestoreDropsRegionsNoLongerConfigured) {
  MemoryJournalStorage storage;
  core::SimClock clock;
  {
    ArbiterJournal journal(storage);
    RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock, &journal);
    ASSERT_TRUE(arbiter.restore().ok());
    (void)arbiter.handle(reserve("r1", {"c"}, 1));
  }
  auto regions = three_regions();
  regions.pop_back();
  ArbiterJournal journal(storage);
  RegionArbiter arbiter(ArbiterConfig{}, regions, clock, &journal);
  const auto replay = arbiter.restore();
  ASSERT_TRUE(replay.ok());
  EXPECT_NE(replay->problem.find("'c'"), std::string::npos);
  EXPECT_FALSE(arbiter.holder_of("c"));
}

TEST(ArbiterJournal, FileStorageSurvivesReopenAndCompacts) {
  test_support::TempDir dir;
  const auto path = dir.path() / "arbiter.journal";
  core::SimClock clock;
  {
    FileJournalStorage storage(path);
    ArbiterJournal journal(storage, 8);  // compact often
    RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock, &journal);
    ASSERT_TRUE(arbiter.restore().ok());
    std::uint64_t seq = 1;
    for (int i = 0; i < 20; ++i) {
      (void)arbiter.handle(reserve("r1", {"a"}, seq++));
      (void)arbiter.handle(release("r1", {"a"}, seq++));
    }
    (void)arbiter.handle(reserve("r1", {"b"}, seq++));
  }
  FileJournalStorage storage(path);
  ArbiterJournal journal(storage);
  RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock, &journal);
  const auto replay = arbiter.restore();
  ASSERT_TRUE(replay.ok());
  EXPECT_LT(replay->records, 16U) << "compaction keeps the file short";
  EXPECT_EQ(arbiter.holder_of("b"), "r1");
  EXPECT_FALSE(arbiter.holder_of("a"));
  EXPECT_EQ(arbiter.handle(reserve("r1", {"a"}, 41))[0].reason, ReplyReason::duplicate);
}

}  // namespace
}  // namespace amr::traffic
