#pragma once
// The malformed-sample flood's fixture (test_malformed_flood*.cpp): a gate room, the server's
// and amrd's configs, raw writers that put damaged samples on a list of topics, and the
// parsers of the per-topic drop counts in the server's and amrd's status.
#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

#include "amr/comm/participant.hpp"
#include "amr/comm/qos.hpp"
#include "amr/comm/robot_ops.hpp"
#include "amr/test_support/gate_room.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "child_process.hpp"
#include "malformed.hpp"
#include "raw_writer.hpp"

namespace amr::flood {

using namespace std::chrono_literals;
using test::ChildProcess;

inline constexpr std::size_t kSamplesPerTopic = 10'000;

inline int unique_domain_id() {
  static int counter = 0;
  return 220 + (static_cast<int>(::getpid()) * 5 + counter++) % 12;
}

template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) {
      return true;
    }
    std::this_thread::sleep_for(50ms);
  }
  return pred();
}

inline std::string joined(const ChildProcess& p) {
  std::string out;
  for (const auto& l : p.lines()) {
    out += l + "\n";
  }
  return out;
}

/// One flooded topic: its valid sample (to damage) and its type name.
struct Target {
  comm::Topic topic;
  std::string robot;  ///< for the per-robot topics
  std::string type_name;
  std::vector<std::uint8_t> valid;
};

// Plain string search, not std::regex: GCC 12 reports -Wmaybe-uninitialized inside <regex>
// in the sanitizer build (-O2), an error with -Werror.

/// The decimal number at `pos` in `text`, or -1 when there is none.
inline long long number_at(const std::string& text, std::size_t pos) {
  std::size_t end = pos;
  while (end < text.size() && std::isdigit(static_cast<unsigned char>(text[end])) != 0) {
    ++end;
  }
  return end == pos ? -1 : std::stoll(text.substr(pos, end - pos));
}

/// "rt/ticket  reader=amr_traffic_server  malformed=N" in the server's status: N, or -1.
inline long long server_malformed(const std::string& status, const std::string& topic) {
  const std::string head = topic + "  reader=";
  for (std::size_t at = status.find(head); at != std::string::npos;
       at = status.find(head, at + 1)) {
    const std::size_t reader_end = status.find_first_of(" \n", at + head.size());
    if (reader_end == std::string::npos || reader_end == at + head.size()) {
      continue;
    }
    const std::string tail = "  malformed=";
    if (status.compare(reader_end, tail.size(), tail) == 0) {
      return number_at(status, reader_end + tail.size());
    }
  }
  return -1;
}

/// "rt/map 123, rt/lane_mask 4" (RobotStatus::malformed): the count of `topic`, or -1.
inline long long status_malformed(const std::string& summary, const std::string& topic) {
  const std::string item = topic + " ";
  for (std::size_t at = summary.find(item); at != std::string::npos;
       at = summary.find(item, at + 1)) {
    if (at == 0 || summary.compare(at - 2, 2, ", ") == 0) {
      return number_at(summary, at + item.size());
    }
  }
  return -1;
}

class MalformedFlood : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = unique_domain_id();
    comm_.domain_id = domain_;
    test_support::write_gate_room(dir_);
    socket_ = (dir_.path() / "ctl.sock").string();
    dir_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain_) +
                                   "}\nmap: room.yaml\nregions: regions.yaml\nrobots: [amr_a]\n"
                                   "control_socket: ctl.sock\n");
    dir_.write("robot.yaml",
               "control: {lock_memory: false, rate_hz: 50, tpdo_miss_limit: 25}\n"
               "costmap: {layers: [static, obstacle, inflation, region]}\n"
               "amcl: {min_particles: 100, max_particles: 300}\n");
  }

  /// Both processes with the ROS 2 face on (comm.ros2), and this test's participants too, so
  /// the raw writers find the product's own map and scan where the face moves them.
  void enable_ros2_face() {
    comm_.ros2.enabled = true;
    dir_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain_) +
                                   ", ros2: {enabled: true}}\nmap: room.yaml\n"
                                   "regions: regions.yaml\nrobots: [amr_a]\n"
                                   "control_socket: ctl.sock\n");
    dir_.write("robot.yaml",
               "comm: {ros2: {enabled: true}}\n"
               "control: {lock_memory: false, rate_hz: 50, tpdo_miss_limit: 25}\n"
               "costmap: {layers: [static, obstacle, inflation, region]}\n"
               "amcl: {min_particles: 100, max_particles: 300}\n");
  }

  /// amrd of amr_a on emulated wheel modules, reading scans, once it says it is ready.
  std::unique_ptr<ChildProcess> start_amrd() const {
    auto amrd = std::make_unique<ChildProcess>(
        std::vector<std::string>{AMR_AMRD, "--config", (dir_.path() / "robot.yaml").string(),
                                 "--robot", "amr_a", "--can", "virtual", "--lidar", "topic",
                                 "--pose", "1,1.5,0", "--domain", std::to_string(domain_),
                                 "--rt-priority", "0"},
        true);
    EXPECT_TRUE(amrd->wait_line("amrd: ready", 40s, true)) << joined(*amrd);
    return amrd;
  }

  /// The DDS name a target has for this test's participants.
  std::string name_of(const Target& t) const {
    return comm::dds_name(t.topic, t.robot, comm_.ros2.enabled);
  }

  /// amrd is alive after a flood: it accepts goal `seq` and reports its pose. Returns what its
  /// status says it dropped ("rt/map 10000, ..."), "" after a failure (reported).
  std::string amrd_alive_and_dropped(const ChildProcess& amrd, std::uint64_t seq) {
    auto op = std::move(comm::make_dds_operator_port(comm_, "flood_operator").value());
    std::mutex m;
    std::optional<comm::RobotStatusSample> last;
    int poses = 0;
    EXPECT_TRUE(op->watch_status("amr_a", [&](const comm::RobotStatusSample& s) {
                    std::lock_guard lock(m);
                    last = s;
                  }).ok());
    EXPECT_TRUE(op->watch_pose("amr_a", [&](const comm::RobotPoseSample&) {
                    std::lock_guard lock(m);
                    ++poses;
                  }).ok());
    EXPECT_TRUE(eventually([&] { return op->goal_readers("amr_a") > 0; }, 15s));
    comm::GoalSample goal{"amr_a", seq, 0, {2.0, 1.5, 0.0}};
    EXPECT_TRUE(op->send_goal(goal).ok());
    const bool alive = eventually(
        [&] {
          std::lock_guard lock(m);
          return last && last->goal_seq == seq && last->goal_result == "accepted" && poses > 3;
        },
        20s);
    EXPECT_TRUE(alive) << joined(amrd);
    std::lock_guard lock(m);
    return alive ? last->malformed : std::string();
  }

  /// Writes kSamplesPerTopic malformed samples on each target; returns how many were written.
  std::map<std::string, std::size_t> flood(const std::vector<Target>& targets) {
    auto raw = comm::Participant::create(comm_, "malformed_writer").value();
    std::vector<std::unique_ptr<test::RawWriter>> writers;
    for (const auto& t : targets) {
      writers.push_back(std::make_unique<test::RawWriter>(raw, t.topic, t.type_name, t.robot));
      EXPECT_TRUE(writers.back()->ok()) << writers.back()->name();
    }
    for (const auto& w : writers) {
      EXPECT_TRUE(eventually([&] { return w->matched() > 0; }, 15s))
          << w->name() << ": no reader matched";
    }
    std::mt19937 rng(17);
    std::map<std::string, std::size_t> written;
    for (std::size_t k = 0; k < targets.size(); ++k) {
      auto& w = *writers[k];
      const bool reliable = comm::topic_qos(targets[k].topic).reliable;
      for (std::size_t i = 0; i < kSamplesPerTopic; ++i) {
        if (w.write(test::malformed(targets[k].valid, i, rng))) {
          ++written[w.name()];
        }
        // Paced, so that the readers see the flood rather than a history dropping it:
        // reliable topics wait for the acknowledgements every 50 samples (the readers keep
        // the last 64), best-effort ones yield.
        if (i % 50 == 49) {
          if (reliable) {
            w.wait_acknowledged(2000ms);
          } else {
            std::this_thread::sleep_for(2ms);
          }
        }
      }
      if (reliable) {
        w.wait_acknowledged(5000ms);
      }
    }
    return written;
  }

  int domain_ = 0;
  config::CommConfig comm_;
  test_support::TempDir dir_;
  std::string socket_;
};

}  // namespace amr::flood
