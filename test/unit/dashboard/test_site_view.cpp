#include "amr/dashboard/site_view.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "amr/core/lane_rule.hpp"

namespace amr::dashboard {
namespace {

using nlohmann::json;

comm::FleetEntry entry(const std::string& id, double x, std::int64_t stamp, bool alive = true) {
  comm::FleetEntry e;
  e.pose.robot_id = id;
  e.pose.pose = {x, 1.0, 0.5};
  e.pose.stamp_ns = stamp;
  e.alive = alive;
  return e;
}

traffic::RegionStatus state(const std::string& region, const std::string& holder,
                            std::vector<std::string> queue = {}, bool lost = false) {
  return {region, holder, lost, false, std::move(queue)};
}

std::vector<std::string> kinds(const SiteView& v) {
  std::vector<std::string> out;
  for (const auto& e : v.events()) {
    out.push_back(e.kind + ":" + e.robot + ":" + e.region);
  }
  return out;
}

std::vector<std::uint8_t> unbase64(const std::string& s) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z')
      return c - 'A';
    if (c >= 'a' && c <= 'z')
      return c - 'a' + 26;
    if (c >= '0' && c <= '9')
      return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::vector<std::uint8_t> out;
  unsigned buf = 0;
  int bits = 0;
  for (const char c : s) {
    const int v = value(c);
    if (v < 0) {
      continue;
    }
    buf = (buf << 6U) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((buf >> static_cast<unsigned>(bits)) & 0xFFU));
    }
  }
  return out;
}

TEST(SiteView, RegionStateChangesBecomeGrantQueuedReleaseAndLostEvents) {
  SiteView v([] { return std::int64_t{42}; });
  v.on_region_state({state("narrow", "amr_b")});
  v.on_region_state({state("narrow", "amr_b", {"amr_a"})});
  v.on_region_state({state("narrow", "amr_a")});
  v.on_region_state({state("narrow", "amr_a", {}, /*lost=*/true)});
  v.on_region_state({state("narrow", "")});
  EXPECT_EQ(kinds(v), (std::vector<std::string>{"grant:amr_b:narrow", "queued:amr_a:narrow",
                                                "release:amr_b:narrow", "grant:amr_a:narrow",
                                                "lost:amr_a:narrow", "release:amr_a:narrow"}));
  EXPECT_EQ(v.events().front().t_ns, 42);
  EXPECT_EQ(v.events()[1].text, "amr_a queued for narrow (held by amr_b)");
}

TEST(SiteView, RobotsJoinGetLostComeBackAndReportFaults) {
  SiteView v;
  v.on_fleet({entry("amr_a", 1.0, 10)});
  v.on_fleet({entry("amr_a", 1.0, 10, /*alive=*/false)});
  v.on_fleet({entry("amr_a", 2.0, 20)});
  comm::RobotStatusSample s;
  s.robot_id = "amr_a";
  s.faults = "left: over_current";
  v.on_status(s);
  v.on_status(s);  // the same faults again: no new event
  s.faults.clear();
  v.on_status(s);
  v.on_server_presence(true);  // the first sighting is not news
  v.on_server_presence(false);
  v.on_server_presence(true);
  EXPECT_EQ(kinds(v),
            (std::vector<std::string>{"back:amr_a:", "lost:amr_a:", "back:amr_a:", "fault:amr_a:",
                                      "fault_cleared:amr_a:", "server_lost::", "server_back::"}));
}

TEST(SiteView, KeepsTheNewestEventsOnly) {
  SiteView v;
  for (int i = 0; i < 300; ++i) {
    v.on_region_state({state("r", i % 2 == 0 ? "amr_a" : "")});
  }
  ASSERT_EQ(v.events().size(), SiteView::kMaxEvents);
  EXPECT_EQ(v.events().back().kind, "release");
}

TEST(SiteView, LiveJsonCarriesRobotsStatusPlansRegionsAndReceiptTimes) {
  std::int64_t now = 1'000;
  SiteView v([&] { return now; });
  v.on_fleet({entry("amr_b", 3.0, 500), entry("amr_a", 1.0, 400)});
  comm::PlanSample plan;
  plan.robot_id = "amr_a";
  for (int i = 0; i < 1000; ++i) {
    plan.poses.push_back({i * 0.01, 0.0, 0.0});
  }
  v.on_plan(plan);
  comm::RobotStatusSample s;
  s.robot_id = "amr_a";
  s.state = "waiting_for_region";
  s.waiting_for = "narrow";
  s.loc_std_xy_m = 0.03;
  v.on_status(s);
  v.on_region_state({state("narrow", "amr_b", {"amr_a"})});
  now = 2'000;
  v.on_fleet({entry("amr_b", 3.1, 600), entry("amr_a", 1.0, 400)});  // only amr_b moved

  const json j = json::parse(v.live_json());
  ASSERT_EQ(j["robots"].size(), 2U);
  const json& a = j["robots"][0];
  const json& b = j["robots"][1];
  EXPECT_EQ(a["id"], "amr_a");
  EXPECT_EQ(a["status"]["state"], "waiting_for_region");
  EXPECT_EQ(a["status"]["waiting_for"], "narrow");
  EXPECT_EQ(a["pose_rx_ns"], 1'000);  // its pose did not change
  EXPECT_EQ(b["pose_rx_ns"], 2'000);
  EXPECT_EQ(b["pose_stamp_ns"], 600);
  EXPECT_TRUE(b["status"].is_null());
  EXPECT_LE(a["plan"].size(), 201U);
  EXPECT_GE(a["plan"].size(), 100U);
  EXPECT_DOUBLE_EQ(a["plan"].back()[0].get<double>(), 9.99);  // the goal end is kept
  EXPECT_EQ(j["regions"][0]["holder"], "amr_b");
  EXPECT_EQ(j["regions"][0]["queue"], json::array({"amr_a"}));
  EXPECT_EQ(j["seq"].get<std::uint64_t>(), v.seq());
}

TEST(SiteView, SiteJsonHasTheCellsLaneArrowsAndRegionsAndChangesVersion) {
  SiteView v;
  comm::Grid8Sample map;
  map.grid = core::Grid<std::uint8_t>(core::GridGeometry{5, 3, 0.1, {1.0, 2.0, 0.0}}, 0);
  map.grid.at({4, 2}) = 254;
  map.grid.at({0, 0}) = 255;
  v.set_map(map);
  comm::Grid16Sample lanes;
  lanes.grid =
      core::Grid<std::uint16_t>(core::GridGeometry{20, 20, 0.1, {0.0, 0.0, 0.0}}, core::kNoLane);
  for (int x = 0; x < 20; ++x) {
    lanes.grid.at({x, 10}) = 9000;  // 90 degrees: +y
  }
  v.set_lanes(lanes);
  comm::RegionsSample regions;
  const std::vector<core::Vec2> corners{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  regions.regions.push_back(
      core::Region{"narrow", *core::ConvexPolygon::from_points(corners), 0.5, {}});
  const auto before = json::parse(v.site_json())["site_version"].get<std::uint64_t>();
  v.set_regions(regions);

  const json j = json::parse(v.site_json());
  EXPECT_GT(j["site_version"].get<std::uint64_t>(), before);
  EXPECT_TRUE(j["keepout"].is_null());
  EXPECT_EQ(unbase64(j["map"]["cells"]), map.grid.cells());
  EXPECT_EQ(j["map"]["origin"], json::array({1.0, 2.0}));
  const auto lane_flags = unbase64(j["lanes"]["cells"]);
  ASSERT_EQ(lane_flags.size(), 400U);
  EXPECT_EQ(lane_flags[10 * 20 + 3], 1);
  EXPECT_EQ(lane_flags[0], 0);
  ASSERT_FALSE(j["lanes"]["arrows"].empty());
  for (const auto& arrow : j["lanes"]["arrows"]) {
    EXPECT_NEAR(arrow[1].get<double>(), 1.05, 1e-9);  // on the lane row's centre
    EXPECT_NEAR(arrow[2].get<double>(), M_PI / 2, 1e-6);
  }
  EXPECT_EQ(j["regions"][0]["id"], "narrow");
  EXPECT_EQ(j["regions"][0]["polygon"].size(), 4U);
}

TEST(SiteView, BytesThatAreNotUtf8InAStatusDoNotBreakTheJson) {
  SiteView v;
  comm::RobotStatusSample s;
  s.robot_id = "amr_a";
  s.state = "driving";
  s.last_problem = std::string("bad \xff\xfe bytes");
  s.faults = std::string("\xc3");
  v.on_status(s);
  std::string text;
  ASSERT_NO_THROW(text = v.live_json());
  const json j = json::parse(text);
  EXPECT_EQ(j["robots"][0]["status"]["last_problem"], "bad \xEF\xBF\xBD\xEF\xBF\xBD bytes");
  ASSERT_NO_THROW((void)v.site_json());
}

TEST(SiteView, WaitChangeWakesOnAnInputFromAnotherThread) {
  SiteView v;
  const auto seen = v.seq();
  std::thread t([&] { v.on_fleet({entry("amr_a", 1.0, 1)}); });
  EXPECT_TRUE(v.wait_change(seen, std::chrono::seconds(10)));
  t.join();
  EXPECT_FALSE(v.wait_change(v.seq(), std::chrono::milliseconds(1)));
}

TEST(SiteView, ARegionWithoutStateIsFreeAndAnUnknownOneIsNone) {
  SiteView v;
  comm::RegionsSample regions;
  const std::vector<core::Vec2> corners{{0, 0}, {1, 0}, {1, 1}};
  regions.regions.push_back(
      core::Region{"dock", *core::ConvexPolygon::from_points(corners), 0.5, {}});
  v.set_regions(regions);
  ASSERT_TRUE(v.region("dock"));
  EXPECT_TRUE(v.region("dock")->holder.empty());
  EXPECT_FALSE(v.region("nowhere"));
}

}  // namespace
}  // namespace amr::dashboard
