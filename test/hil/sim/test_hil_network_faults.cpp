// The network rows of the fault campaign (issue 17, label `faults`), in the HIL VM: the
// multi-process fleet of narrow_path with the traffic server in a network namespace of its
// own, so that every robot <-> server message crosses a veth pair as UDP (FleetOptions::
// server_netns; on one host Fast DDS would use shared memory, which netem never sees), and
// netem on both ends of the veth. Figures go to stdout ("fault ...:" lines) for
// docs/reliability.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "fault_checks.hpp"
#include "server_ticket_log.hpp"
#include "world_only_fleet.hpp"

namespace amr::hil {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

/// The release tickets of `robot` for `region` in the ticket log, and whether one of them was
/// answered `released`.
std::pair<int, bool> releases(const std::string& log, const std::string& region,
                              const std::string& robot) {
  return {count(log, "release " + region + " by " + robot + " "),
          count(log, "released " + region + " for " + robot) > 0};
}

/// What the truth trace says about one robot between `from` and `to`.
struct Window {
  int samples = 0;
  int inside = 0;  ///< samples with its centre inside the region polygon
  double distance_m = 0.0;
  std::optional<Clock::time_point> entered;  ///< first sample inside
  std::optional<Clock::time_point> left;     ///< first sample outside, after one inside
  std::optional<Clock::time_point> stopped;  ///< start of the first 0.5 s below 0.02 m/s
};

Window window(const std::vector<TruthPose>& truth, const std::string& robot,
              const core::Region& region, Clock::time_point from, Clock::time_point to) {
  Window w;
  const TruthPose* prev = nullptr;
  std::optional<Clock::time_point> slow_since;
  bool was_inside = false;
  for (const TruthPose& p : truth) {
    if (p.robot != robot || p.t < from || p.t > to) {
      continue;
    }
    ++w.samples;
    const bool inside = region.contains(p.position);
    w.inside += inside ? 1 : 0;
    if (inside && !w.entered) {
      w.entered = p.t;
    }
    if (was_inside && !inside && !w.left) {
      w.left = p.t;
    }
    was_inside = inside;
    if (prev != nullptr) {
      w.distance_m += std::hypot(p.position.x - prev->position.x, p.position.y - prev->position.y);
    }
    prev = &p;
    if (std::abs(p.speed_m_s) < 0.02) {
      if (!slow_since) {
        slow_since = p.t;
      }
      if (!w.stopped && p.t - *slow_since >= 500ms) {
        w.stopped = slow_since;
      }
    } else {
      slow_since.reset();
    }
  }
  return w;
}

/// Both robots finish, never touch, never share the region (true poses), and enter it in the
/// order the server granted it, each once.
void expect_clean_run(const WorldOnlyFleet& f, const json& m,
                      const std::vector<std::string>& order) {
  EXPECT_TRUE(m.at("completed").get<bool>()) << m.dump(2) << f.logs();
  EXPECT_EQ(m.at("collisions").get<int>(), 0) << m.dump(2);
  EXPECT_EQ(m.at("region_violations").get<int>(), 0) << m.dump(2);
  EXPECT_LE(m.at("regions").at("narrow").at("max_occupancy").get<int>(), 1) << m.dump(2);
  const auto entries = m.at("regions").at("narrow").at("entries").get<std::vector<std::string>>();
  EXPECT_EQ(entries, grant_order(f.server_log(), "narrow")) << m.dump(2) << f.server_log();
  EXPECT_EQ(entries.size(), 2U) << m.dump(2);
  if (entries.size() == 2) {
    EXPECT_NE(entries[0], entries[1]) << m.dump(2);
  }
  EXPECT_EQ(order, entries) << m.dump(2);
}

TEST(HilNetworkFaults, LossAndDelayBetweenRobotsAndServer) {
  FleetOptions o{"narrow_path", 153, kFaultOverlay, false, true, "loss 10% delay 50ms"};
  // amrd waits 30 s for /map by default. The 51 KB map goes out as UDP datagrams that the
  // veth's 1500-byte MTU cuts into ~35 IP fragments, all of which must arrive: at 10 % loss
  // one try in ~40 does (0.9^35), Fast DDS repairs every 100 ms, and in one run of six that
  // took longer than 30 s and amrd gave up (docs/reliability.md). The row is about the
  // region protocol under loss: the robots wait for their map as long as it takes, and the
  // test reports how long that was.
  o.amrd_args = {"--map-timeout-s", "240"};
  WorldOnlyFleet f(o);
  const auto t_start = Clock::now();
  ASSERT_TRUE(f.start()) << f.logs();
  const double ready_s = seconds_since(t_start);
  ASSERT_TRUE(f.wait_run_finished(900s));
  const json m = f.metrics();
  const std::string log = f.server_log();
  const auto [dropped, sent] = f.netem_dropped_sent();
  const auto order = grant_order(log, "narrow");
  std::string per_robot;
  for (const std::string& id : f.robot_ids()) {
    const auto [release_tickets, released] = releases(log, "narrow", id);
    const auto req = first_request_s(log, "narrow", id);
    const auto grant = grant_time_s(log, "narrow", id);
    char line[256];
    std::snprintf(line, sizeof line,
                  "; %s: requested %.3f s, granted %.3f s, %d reserve / %d release tickets, "
                  "released %s",
                  id.c_str(), req.value_or(-1.0), grant.value_or(-1.0),
                  count(log, "reserve narrow by " + id + " "), release_tickets,
                  released ? "yes" : "no");
    per_robot += line;
    EXPECT_TRUE(grant.has_value()) << id << " never granted\n" << log;
    EXPECT_TRUE(released) << id << " never released\n" << log;
  }
  std::printf(
      "fault netem loss 10%% delay 50ms (both ends of the veth, whole run): ready after %.1f s; "
      "netem dropped %ld of %ld packets (%.1f %%); grant order %s%s; metrics %s\n",
      ready_s, dropped, dropped + sent,
      dropped + sent > 0
          ? 100.0 * static_cast<double>(dropped) / static_cast<double>(dropped + sent)
          : 0.0,
      json(order).dump().c_str(), per_robot.c_str(), m.dump().c_str());
  // The traffic did cross the veth, and netem did drop some of it.
  EXPECT_GT(sent, 1000) << f.netem_stats();
  EXPECT_GT(dropped, 0) << f.netem_stats();
  expect_clean_run(f, m, order);
  f.shut_down();
}

TEST(HilNetworkFaults, PartitionWhileARegionIsHeldAndAnotherRobotWaits) {
  FleetOptions o{"narrow_path", 154, kFaultOverlay, false, true, ""};
  WorldOnlyFleet f(o);
  const auto t_start = Clock::now();
  ASSERT_TRUE(f.start()) << f.logs();
  const double ready_s = seconds_since(t_start);  // on the clean veth
  const core::Region* narrow = f.region("narrow");
  ASSERT_NE(narrow, nullptr);
  const std::string holder = wait_for_holder_inside(f, "narrow", 240s);
  ASSERT_FALSE(holder.empty()) << f.logs();
  const std::string waiter = other_robot(f, holder);
  // The other robot waits: its reserve has reached the server, which has not granted it.
  ASSERT_TRUE(wait_until(
      [&] { return first_request_s(f.server_log(), "narrow", waiter).has_value(); }, 10s))
      << waiter << " has not asked for narrow yet\n"
      << f.server_log();
  const int grants_before = count(f.server_log(), "granted narrow to ");

  // 5 s without a packet between robots and server, both ways.
  ASSERT_TRUE(f.netem("loss 100%"));
  const auto t_cut = Clock::now();
  int polls = 0, kept = 0;
  std::optional<double> holder_lost_s, waiter_lost_s;
  while (Clock::now() - t_cut < 5s) {
    const auto h = f.holder("narrow");
    ++polls;
    kept += h.value_or("?") == holder ? 1 : 0;
    EXPECT_NE(h.value_or("?"), waiter) << "granted to " << waiter << " during the partition";
    for (auto [id, lost] :
         {std::pair{&holder, &holder_lost_s}, std::pair{&waiter, &waiter_lost_s}}) {
      if (!*lost) {
        const auto s = f.robot_status(*id);
        if (s && !s->alive) {
          *lost = seconds_since(t_cut);
        }
      }
    }
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(f.netem(""));
  const auto t_heal = Clock::now();
  const double partition_s = seconds(t_heal - t_cut);

  // Recovery: the server hears both robots again, then the waiting robot gets the region.
  std::optional<double> alive_s;
  if (wait_until(
          [&] {
            const auto a = f.robot_status(holder);
            const auto b = f.robot_status(waiter);
            return a && a->alive && b && b->alive;
          },
          120s)) {
    alive_s = seconds_since(t_heal);
  }
  std::optional<double> waiter_granted_s;
  if (wait_until([&] { return f.holder("narrow").value_or("") == waiter; }, 240s)) {
    waiter_granted_s = seconds_since(t_heal);
  }
  ASSERT_TRUE(f.wait_run_finished(600s));
  const json m = f.metrics();
  const std::string log = f.server_log();
  const auto truth = f.truth();
  const Window h = window(truth, holder, *narrow, t_cut, t_heal);
  const Window w = window(truth, waiter, *narrow, t_cut, t_heal);
  const auto end = Clock::now();
  const Window h_after = window(truth, holder, *narrow, t_heal, end);
  const Window w_after = window(truth, waiter, *narrow, t_heal, end);
  const auto since_cut = [&](const std::optional<Clock::time_point>& t) {
    return t ? seconds(*t - t_cut) : -1.0;
  };
  const auto since_heal = [&](const std::optional<Clock::time_point>& t) {
    return t ? seconds(*t - t_heal) : -1.0;
  };
  std::printf(
      "fault partition (netem loss 100%% both ends) %.2f s (robots ready %.1f s after start, "
      "clean veth): %s held narrow (inside), %s waited; "
      "server kept %s as holder in %d of %d polls; server marked %s LOST after %.2f s, %s after "
      "%.2f s (-1: not within the partition); %s in the partition: %.2f m driven, left the "
      "region after %.2f s, stopped after %.2f s (-1: not); %s: %d of %d true poses inside, "
      "%.2f m driven; after healing: both alive after %.2f s, %s out of the region (true pose) "
      "after %.2f s, %s granted after %.2f s (first status poll showing it), inside after %.2f "
      "s; grants of narrow before %d, after %d; grant order %s; metrics %s\n",
      partition_s, ready_s, holder.c_str(), waiter.c_str(), holder.c_str(), kept, polls,
      holder.c_str(), holder_lost_s.value_or(-1.0), waiter.c_str(), waiter_lost_s.value_or(-1.0),
      holder.c_str(), h.distance_m, since_cut(h.left), since_cut(h.stopped), waiter.c_str(),
      w.inside, w.samples, w.distance_m, alive_s.value_or(-1.0), holder.c_str(),
      h.left ? seconds(*h.left - t_heal) : since_heal(h_after.left), waiter.c_str(),
      waiter_granted_s.value_or(-1.0), since_heal(w_after.entered), grants_before,
      count(log, "granted narrow to "), json(grant_order(log, "narrow")).dump().c_str(),
      m.dump().c_str());
  // The waiting robot never enters without its grant (true poses, throughout the partition).
  EXPECT_GT(w.samples, 0) << "no true poses of " << waiter << " in the partition";
  EXPECT_EQ(w.inside, 0) << waiter << " entered narrow during the partition";
  // The holder keeps its grant (the server never gives the region away while it cannot hear
  // the holder: a lost holder keeps it), or stops.
  EXPECT_TRUE(kept == polls || h.stopped.has_value())
      << holder << " lost its grant and did not stop: kept in " << kept << " of " << polls
      << " polls\n"
      << f.logs();
  EXPECT_GT(h.samples, 0);
  // Nor afterwards before the holder is out (true poses: the holder's exit comes first).
  if (w_after.entered && (h.left || h_after.left)) {
    EXPECT_GT(*w_after.entered, h.left ? *h.left : *h_after.left)
        << waiter << " entered before " << holder << " was out";
  }
  // After healing: both heard again, the waiting robot granted, both finish.
  EXPECT_TRUE(alive_s.has_value()) << f.logs();
  EXPECT_TRUE(waiter_granted_s.has_value()) << f.logs();
  for (const std::string& id : {holder, waiter}) {
    EXPECT_TRUE(releases(log, "narrow", id).second) << id << " never released\n" << log;
  }
  expect_clean_run(f, m, {holder, waiter});
  f.shut_down();
}

}  // namespace
}  // namespace amr::hil
