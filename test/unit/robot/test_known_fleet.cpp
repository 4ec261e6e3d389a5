// With relay_radius_m the server sends near lists and deltas, not the whole fleet each time:
// a robot must add each sample to what it knows instead of replacing it.
#include "amr/robot/known_fleet.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace amr::robot {
namespace {

comm::FleetEntry entry(const std::string& id, double x, std::int64_t stamp, bool alive = true) {
  comm::FleetEntry e;
  e.pose.robot_id = id;
  e.pose.pose = {x, 0.0, 0.0};
  e.pose.radius_m = 0.3;
  e.pose.stamp_ns = stamp;
  e.alive = alive;
  return e;
}

std::vector<std::string> ids(const std::vector<comm::FleetEntry>& fleet) {
  std::vector<std::string> out;
  for (const auto& e : fleet) {
    out.push_back(e.pose.robot_id);
  }
  return out;
}

TEST(MergeFleet, EntriesMergeByIdSortedTheNewerStampWins) {
  std::vector<comm::FleetEntry> known;
  merge_fleet(known, {entry("amr_c", 3, 10), entry("amr_a", 1, 10)});
  merge_fleet(known, {entry("amr_b", 2, 10)});
  EXPECT_EQ(ids(known), (std::vector<std::string>{"amr_a", "amr_b", "amr_c"}));
  merge_fleet(known, {entry("amr_a", 5, 11), entry("amr_c", 9, 9)});
  EXPECT_EQ(known[0].pose.pose.x, 5.0) << "newer";
  EXPECT_EQ(known[2].pose.pose.x, 3.0) << "an older pose (a late delta) does not go back";
  merge_fleet(known, {entry("amr_b", 2, 10, false)});
  EXPECT_FALSE(known[1].alive) << "the same stamp brings the liveliness change";
}

TEST(KnownFleet, AWholeListEachTimeGivesThatListAndADeltaAddsToIt) {
  KnownFleet fleet;
  const core::Nanoseconds t0{1'000'000'000};
  const std::vector<comm::FleetEntry> whole{entry("amr_a", 1, 1), entry("amr_b", 2, 1)};
  fleet.merge(whole, t0);
  ASSERT_EQ(fleet.entries().size(), whole.size());
  for (std::size_t i = 0; i < whole.size(); ++i) {
    EXPECT_EQ(fleet.entries()[i].pose.robot_id, whole[i].pose.robot_id);
    EXPECT_EQ(fleet.entries()[i].pose.pose.x, whole[i].pose.pose.x);
  }
  fleet.merge({entry("amr_b", 7, 2)}, t0 + std::chrono::milliseconds(100));
  EXPECT_EQ(ids(fleet.entries()), (std::vector<std::string>{"amr_a", "amr_b"}));
  EXPECT_EQ(fleet.entries()[1].pose.pose.x, 7.0);
}

TEST(KnownFleet, ARobotNoSampleMentionsForFiveSecondsIsForgotten) {
  KnownFleet fleet;
  const core::Nanoseconds t0{1'000'000'000};
  fleet.merge({entry("amr_a", 1, 1), entry("amr_gone", 2, 1)}, t0);
  const auto step = std::chrono::seconds(1);
  for (int i = 1; i <= 5; ++i) {
    fleet.merge({entry("amr_a", 1, 1 + i)}, t0 + i * step);  // only amr_a is mentioned
  }
  EXPECT_EQ(ids(fleet.entries()), (std::vector<std::string>{"amr_a", "amr_gone"}))
      << "5 s is not yet more than forget_after()";
  fleet.merge({entry("amr_a", 1, 7)}, t0 + 5 * step + std::chrono::milliseconds(1));
  EXPECT_EQ(ids(fleet.entries()), (std::vector<std::string>{"amr_a"}));
}

// A robot whose stamps went back (restarted with an earlier clock) must not stay frozen at its
// old pose: its entry is forgotten, then taken afresh.
TEST(KnownFleet, AnEntryWhoseStampsWentBackIsForgottenThenTakenAfresh) {
  KnownFleet fleet;
  const core::Nanoseconds t0{1'000'000'000};
  fleet.merge({entry("amr_a", 1, 1000)}, t0);
  const auto step = std::chrono::seconds(1);
  for (int i = 1; i <= 5; ++i) {
    fleet.merge({entry("amr_a", 9, 10 + i)}, t0 + i * step);  // older stamps, the new pose
    ASSERT_EQ(fleet.entries().size(), 1U);
    EXPECT_EQ(fleet.entries()[0].pose.pose.x, 1.0) << "an older stamp is not taken";
  }
  fleet.merge({entry("amr_a", 9, 16)}, t0 + 6 * step);
  EXPECT_TRUE(fleet.entries().empty()) << "not taken for more than 5 s: forgotten";
  fleet.merge({entry("amr_a", 9, 17)}, t0 + 7 * step);
  ASSERT_EQ(fleet.entries().size(), 1U);
  EXPECT_EQ(fleet.entries()[0].pose.pose.x, 9.0) << "forgotten after 5 s, then taken afresh";
  ASSERT_NE(fleet.find("amr_a"), nullptr);
  EXPECT_EQ(fleet.find("nobody"), nullptr);
}

}  // namespace
}  // namespace amr::robot
