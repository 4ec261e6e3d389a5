// A robot on a site of a hundred: /multi_robot lists every robot, sorted by id, most of them far
// away. The one that stands next to this robot must reach its costmaps whatever its place in
// the list (the fleet layer held 64 ids before, so the 65th and later were dropped).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "amr/core/cost_values.hpp"
#include "node_rig.hpp"

namespace amr::robot {
namespace {

using testing::NodeRig;

TEST(RobotFleetScale, TheNeighbourIsInTheCostmapsWhenItIsTheHundredthOfTheList) {
  NodeRig rig;
  RobotNode node(rig.options(), *rig.driver, *rig.port, rig.inbox, rig.map);
  const core::Nanoseconds now{10'000'000'000};
  std::vector<comm::FleetEntry> fleet;
  for (int r = 0; r < 99; ++r) {  // outside the room, on a 2 m grid
    comm::FleetEntry e;
    e.pose.robot_id = "amr_far_" + std::to_string(100 + r);
    e.pose.pose = {10.0 + 2.0 * (r % 10), 10.0 + 2.0 * (r / 10), 0.0};
    e.pose.radius_m = 0.3;
    e.pose.stamp_ns = now.count();
    fleet.push_back(e);
  }
  comm::FleetEntry near;
  near.pose.robot_id = "amr_zz_near";  // last by id, as the server sorts
  near.pose.pose = {3.0, 2.0, 0.0};
  near.pose.radius_m = 0.3;
  near.pose.stamp_ns = now.count();
  fleet.push_back(near);
  ASSERT_TRUE(rig.server->publish_multi_robot(fleet, now.count()));
  (void)rig.bus.pump();
  node.plan_cycle(now);  // drains the inbox: the fleet goes to the layers
  for (auto* costmap : {&node.local_costmap(), &node.global_costmap()}) {
    costmap->update(now);
    const auto snapshot = costmap->acquire();
    ASSERT_TRUE(snapshot);
    EXPECT_EQ(snapshot->costs().value_at({3.0, 2.0}).value_or(0), core::kLethalCost);
  }
}

}  // namespace
}  // namespace amr::robot
