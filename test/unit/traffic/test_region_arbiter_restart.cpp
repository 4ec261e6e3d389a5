// After a server restart (issue 17): the holder's re-assertion is granted whatever waits
// before it; the restart grace grants nothing until the robots are heard from and makes a
// robot inside a region its holder; re-sent requests keep their place; tickets addressed to
// an earlier server incarnation are denied and change nothing.
#include <gtest/gtest.h>

#include "amr/traffic/journal_storage.hpp"
#include "arbiter_fixture.hpp"

namespace amr::traffic {
namespace {

using testing::reserve;
using testing::three_regions;

ArbiterConfig with_grace(double grace_s) {
  ArbiterConfig c;
  c.restart_grace_s = grace_s;
  return c;
}

TEST(ArbiterRestart, RestoredHolderReassertingIsGrantedNotQueuedBehindAHigherPriorityWaiter) {
  MemoryJournalStorage storage;
  core::SimClock clock;
  {
    ArbiterJournal journal(storage);
    RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock, &journal);
    ASSERT_TRUE(arbiter.restore().ok());
    ASSERT_EQ(arbiter.handle(reserve("holder", {"a"}, 1, 1))[0].status, ReplyStatus::granted);
  }
  ArbiterJournal journal(storage);
  RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock, &journal);
  ASSERT_TRUE(arbiter.restore().ok());
  // The waiter's re-sent request reaches the new server first, and outranks the holder.
  const auto queued = arbiter.handle(reserve("waiter", {"a"}, 1, 9));
  ASSERT_EQ(queued[0].status, ReplyStatus::queued);
  const auto mine = arbiter.handle(reserve("holder", {"a"}, 2, 1));
  ASSERT_FALSE(mine.empty());
  EXPECT_EQ(mine[0].robot_id, "holder");
  EXPECT_EQ(mine[0].status, ReplyStatus::granted) << mine[0].detail;
  EXPECT_EQ(arbiter.holder_of("a"), "holder");
  EXPECT_EQ(arbiter.region_states()[0].queue, std::vector<std::string>{"waiter"});
}

TEST(ArbiterRestart, HolderAskingForMoreKeepsItsRegionAndWaitsOnlyForTheRest) {
  core::SimClock clock;
  RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock);
  ASSERT_EQ(arbiter.handle(reserve("r1", {"a"}, 1))[0].status, ReplyStatus::granted);
  ASSERT_EQ(arbiter.handle(reserve("r2", {"b"}, 1))[0].status, ReplyStatus::granted);
  ASSERT_EQ(arbiter.handle(reserve("r3", {"a"}, 1, 9))[0].status, ReplyStatus::queued);
  // r1 asks for a + b: b is held by r2; a stays r1's, and r3 (who waits for a) does not get it.
  EXPECT_EQ(arbiter.handle(reserve("r1", {"a", "b"}, 2))[0].status, ReplyStatus::queued);
  EXPECT_EQ(arbiter.holder_of("a"), "r1");
  const auto freed = arbiter.handle(testing::release("r2", {"b"}, 2));
  bool r1_granted = false;
  for (const auto& r : freed) {
    r1_granted = r1_granted || (r.robot_id == "r1" && r.status == ReplyStatus::granted);
  }
  EXPECT_TRUE(r1_granted) << "the holder of a waits for b only";
}

TEST(ArbiterRestart, GraceGrantsNothingUntilTheRobotsAreHeardFromAndAdoptsARobotInside) {
  core::SimClock clock;
  RegionArbiter arbiter(with_grace(3.0), three_regions(), clock);
  ASSERT_TRUE(arbiter.restore().ok());
  arbiter.begin_grace({"inside", "asker"});
  ASSERT_TRUE(arbiter.in_grace());
  EXPECT_EQ(arbiter.grace_waiting_for(), (std::vector<std::string>{"asker", "inside"}));
  // Right after the restart another robot asks for the region the first one is in.
  const auto early = arbiter.handle(reserve("asker", {"a"}, 1, 5));
  ASSERT_EQ(early.size(), 1U);
  EXPECT_EQ(early[0].status, ReplyStatus::queued);
  EXPECT_EQ(early[0].reason, ReplyReason::restarting);
  EXPECT_FALSE(arbiter.holder_of("a"));
  // The robot inside reports its pose: it holds the region.
  (void)arbiter.update_robot_position("inside", {1.0, 1.0});
  EXPECT_EQ(arbiter.holder_of("a"), "inside");
  const auto notes = arbiter.take_notes();
  ASSERT_EQ(notes.size(), 1U);
  EXPECT_NE(notes[0].find("inside is inside a"), std::string::npos) << notes[0];
  // Its own re-assertion is granted at once, during the grace.
  EXPECT_EQ(arbiter.handle(reserve("inside", {"a"}, 1))[0].status, ReplyStatus::granted);
  // The asker is heard from outside: the grace ends early, the asker still waits for "inside".
  (void)arbiter.update_robot_position("asker", {5.0, 1.0});
  EXPECT_FALSE(arbiter.in_grace());
  EXPECT_EQ(arbiter.holder_of("a"), "inside");
  EXPECT_EQ(arbiter.region_states()[0].queue, std::vector<std::string>{"asker"});
}

TEST(ArbiterRestart, WithoutNamedRobotsTheWholeGraceRunsThenQueuedRequestsAreServed) {
  core::SimClock clock;
  RegionArbiter arbiter(with_grace(2.0), three_regions(), clock);
  arbiter.begin_grace({});
  EXPECT_EQ(arbiter.handle(reserve("r1", {"b"}, 1))[0].status, ReplyStatus::queued);
  (void)arbiter.update_robot_position("r1", {5.0, 1.0});  // heard, but nobody was named
  EXPECT_TRUE(arbiter.in_grace());
  clock.advance(core::from_seconds(1.9));
  EXPECT_TRUE(arbiter.tick().empty());
  EXPECT_TRUE(arbiter.in_grace());
  clock.advance(core::from_seconds(0.2));
  const auto ripe = arbiter.tick();
  EXPECT_FALSE(arbiter.in_grace());
  ASSERT_EQ(ripe.size(), 1U);
  EXPECT_EQ(ripe[0].robot_id, "r1");
  EXPECT_EQ(ripe[0].status, ReplyStatus::granted);
  EXPECT_EQ(arbiter.holder_of("b"), "r1");
}

// The CI failure of test_integration_server_restart under load: the holder's re-assertion and a
// waiter's request came before the holder's pose (the server matches a pose reader only after a
// robot's first ticket); had the grace run out then, the waiter would have got the region the
// holder was still in.
TEST(ArbiterRestart, TheGraceWaitsForThePoseOfEveryRobotThatAskedUpToTwiceItsLength) {
  core::SimClock clock;
  RegionArbiter arbiter(with_grace(2.0), three_regions(), clock);
  arbiter.begin_grace({});
  Ticket waiter = reserve("waiter", {"a"}, 1, 9);
  waiter.waited = core::from_seconds(5.0);
  EXPECT_EQ(arbiter.handle(waiter)[0].status, ReplyStatus::queued);
  EXPECT_EQ(arbiter.handle(reserve("holder", {"a"}, 1))[0].status, ReplyStatus::queued);
  (void)arbiter.update_robot_position("waiter", {5.0, 1.0});
  clock.advance(core::from_seconds(2.5));
  EXPECT_TRUE(arbiter.tick().empty()) << "granted while the holder's pose was on the way";
  EXPECT_TRUE(arbiter.in_grace());
  EXPECT_FALSE(arbiter.holder_of("a"));
  // The holder's pose: inside a. It holds a, its own request is granted, the grace is over.
  const auto heard = arbiter.update_robot_position("holder", {1.0, 1.0});
  EXPECT_FALSE(arbiter.in_grace());
  EXPECT_EQ(arbiter.holder_of("a"), "holder");
  bool holder_granted = false;
  for (const auto& r : heard) {
    EXPECT_FALSE(r.robot_id == "waiter" && r.status == ReplyStatus::granted);
    holder_granted = holder_granted || (r.robot_id == "holder" && r.status == ReplyStatus::granted);
  }
  EXPECT_TRUE(holder_granted);
  EXPECT_EQ(arbiter.region_states()[0].queue, std::vector<std::string>{"waiter"});
}

TEST(ArbiterRestart, ARobotThatAsksAndNeverReportsHoldsTheGraceBackOnlyToTwiceItsLength) {
  core::SimClock clock;
  RegionArbiter arbiter(with_grace(2.0), three_regions(), clock);
  arbiter.begin_grace({});
  EXPECT_EQ(arbiter.handle(reserve("silent", {"a"}, 1))[0].status, ReplyStatus::queued);
  EXPECT_EQ(arbiter.handle(reserve("r2", {"b"}, 1))[0].status, ReplyStatus::queued);
  (void)arbiter.update_robot_position("r2", {5.0, 1.0});
  clock.advance(core::from_seconds(3.9));
  EXPECT_TRUE(arbiter.tick().empty());
  EXPECT_TRUE(arbiter.in_grace());
  clock.advance(core::from_seconds(0.2));
  const auto served = arbiter.tick();
  EXPECT_FALSE(arbiter.in_grace());
  EXPECT_EQ(served.size(), 2U);
  EXPECT_EQ(arbiter.holder_of("a"), "silent");
  EXPECT_EQ(arbiter.holder_of("b"), "r2");
}

TEST(ArbiterRestart, ARobotInsideARegionHeldByTheJournalsHolderDoesNotTakeIt) {
  MemoryJournalStorage storage;
  core::SimClock clock;
  {
    ArbiterJournal journal(storage);
    RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock, &journal);
    ASSERT_TRUE(arbiter.restore().ok());
    (void)arbiter.handle(reserve("holder", {"a"}, 1));
  }
  ArbiterJournal journal(storage);
  RegionArbiter arbiter(with_grace(3.0), three_regions(), clock, &journal);
  ASSERT_TRUE(arbiter.restore().ok());
  arbiter.begin_grace({});
  EXPECT_EQ(arbiter.grace_waiting_for(), std::vector<std::string>{"holder"});
  (void)arbiter.update_robot_position("intruder", {1.0, 1.0});
  EXPECT_EQ(arbiter.holder_of("a"), "holder");
  const auto notes = arbiter.take_notes();
  ASSERT_EQ(notes.size(), 1U);
  EXPECT_NE(notes[0].find("held by holder"), std::string::npos) << notes[0];
  (void)arbiter.update_robot_position("holder", {1.5, 1.0});
  EXPECT_FALSE(arbiter.in_grace()) << "the restored holder was the only one to hear from";
}

TEST(ArbiterRestart, ReSentRequestsKeepTheirOldOrder) {
  core::SimClock clock;
  clock.advance(core::from_seconds(100.0));
  RegionArbiter arbiter(with_grace(1.0), three_regions(), clock);
  arbiter.begin_grace({});
  (void)arbiter.handle(reserve("holder", {"a"}, 1));
  (void)arbiter.update_robot_position("holder", {1.0, 1.0});
  // Same priority; "first" had waited 8 s before the crash, "second" 3 s, and "second"'s
  // re-sent request arrives first.
  Ticket second = reserve("second", {"a"}, 1, 2);
  second.waited = core::from_seconds(3.0);
  Ticket first = reserve("first", {"a"}, 1, 2);
  first.waited = core::from_seconds(8.0);
  (void)arbiter.handle(second);
  (void)arbiter.handle(first);
  EXPECT_EQ(arbiter.region_states()[0].queue, (std::vector<std::string>{"first", "second"}));
}

TEST(ArbiterRestart, AClaimedWaitCountsOnlyUpToTheCap) {
  core::SimClock clock;
  RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock);
  ASSERT_EQ(arbiter.handle(reserve("holder", {"b"}, 1))[0].status, ReplyStatus::granted);
  ASSERT_EQ(arbiter.handle(reserve("veteran", {"b"}, 1))[0].status, ReplyStatus::queued);
  clock.advance(core::from_seconds(700.0));
  // Claims to have waited for ages: counted as max_waited_s (600 s), less than the veteran's
  // real 700 s.
  Ticket wild = reserve("wild", {"b"}, 1);
  wild.waited = core::from_seconds(1e9);
  (void)arbiter.handle(wild);
  EXPECT_EQ(arbiter.region_states()[1].queue, (std::vector<std::string>{"veteran", "wild"}));
}

TEST(ArbiterRestart, TicketForAnotherIncarnationIsDeniedAndChangesNothing) {
  core::SimClock clock;
  RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock);
  arbiter.set_epoch(200);
  Ticket stale = reserve("r1", {"a"}, 5);
  stale.server_epoch = 100;
  const auto before = arbiter.region_states();
  const auto version = arbiter.version();
  const auto r = arbiter.handle(stale);
  ASSERT_EQ(r.size(), 1U);
  EXPECT_EQ(r[0].status, ReplyStatus::denied);
  EXPECT_EQ(r[0].reason, ReplyReason::stale_epoch);
  EXPECT_NE(r[0].detail.find("incarnation 100"), std::string::npos) << r[0].detail;
  EXPECT_EQ(arbiter.region_states(), before);
  EXPECT_EQ(arbiter.version(), version);
  // The cursor did not move: the same seq for this incarnation (or unknown) is executed.
  stale.server_epoch = 200;
  EXPECT_EQ(arbiter.handle(stale)[0].status, ReplyStatus::granted);
  Ticket unknown = reserve("r2", {"b"}, 1);
  EXPECT_EQ(arbiter.handle(unknown)[0].status, ReplyStatus::granted) << "epoch 0 = not known yet";
}

}  // namespace
}  // namespace amr::traffic
