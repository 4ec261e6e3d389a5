// Thousands of random interleavings of reserve / release / duplicate / stale tickets, robot
// crashes (inside and outside the inflation region), robot restarts, operator releases and
// server restarts (some with a corrupt journal tail), over several robots and regions.
// Invariants checked after every step:
//   - no two robots are ever told they hold the same region (from the replies they received);
//   - what a robot was told it holds, the arbiter says it holds;
// and at the end, once crashes stop, every waiting robot is served.
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>

#include "amr/traffic/region_arbiter.hpp"
#include "arbiter_fixture.hpp"

namespace amr::traffic {
namespace {

constexpr int kRobots = 5;

struct ModelRobot {
  std::string id;
  std::uint64_t session = 1;
  std::uint64_t seq = 0;
  std::int32_t priority = 0;
  bool alive = true;
  std::set<std::string> held;                       ///< what the replies told it
  std::optional<std::vector<std::string>> waiting;  ///< a reserve not yet granted
  int hold_steps = 0;
  std::optional<Ticket> last_ticket;
};

class Simulation {
 public:
  explicit Simulation(unsigned seed) : rng_(seed) {
    for (int i = 0; i < kRobots; ++i) {
      std::string id = "r";
      id += std::to_string(i);
      robots_[id].id = id;
    }
    restart_server(false);
  }

  void step(bool allow_faults) {
    clock_.advance(core::from_seconds(uniform(0.0, 0.5)));
    const int what = pick(100);
    ModelRobot& robot = random_robot();
    if (what < 35) {
      act_normally(robot);
    } else if (what < 45) {
      for (auto& [id, r] : robots_) {
        act_normally(r);
      }
    } else if (what < 52 && robot.last_ticket) {
      expect_no_change_denial(*robot.last_ticket, ReplyReason::duplicate);
    } else if (what < 57 && robot.last_ticket && robot.last_ticket->seq > 1) {
      Ticket stale = *robot.last_ticket;
      stale.seq -= 1;
      expect_no_change_denial(stale, ReplyReason::stale_seq);
    } else if (!allow_faults) {
      act_normally(robot);
    } else if (what < 67 && robot.alive) {
      crash(robot);
    } else if (what < 77 && !robot.alive) {
      revive(robot, pick(2) == 0);
    } else if (what < 80) {
      operator_release();
    } else if (what < 84) {
      restart_server(pick(3) == 0);
    } else {
      act_normally(robot);
    }
    check_invariants();
  }

  /// No more faults: revive everyone, stop new requests, and run until all are served.
  void drain() {
    for (auto& [id, r] : robots_) {
      if (!r.alive) {
        revive(r, false);
      }
    }
    for (int i = 0; i < 2000 && busy(); ++i) {
      clock_.advance(core::from_seconds(0.1));
      for (auto& [id, r] : robots_) {
        if (r.waiting || !r.held.empty()) {
          act_normally(r, /*may_request=*/false);
        }
      }
      check_invariants();
    }
    for (auto& [id, r] : robots_) {
      EXPECT_FALSE(r.waiting) << id << " was never served";
      EXPECT_TRUE(r.held.empty()) << id;
    }
    for (const auto& s : arbiter_->region_states()) {
      EXPECT_TRUE(s.holder.empty()) << s.region_id << " still held by " << s.holder;
      EXPECT_TRUE(s.queue.empty()) << s.region_id;
    }
  }

  int grants() const { return grants_; }
  int server_restarts() const { return server_restarts_; }

 private:
  bool busy() const {
    for (const auto& [id, r] : robots_) {
      if (r.waiting || !r.held.empty()) {
        return true;
      }
    }
    return false;
  }

  void act_normally(ModelRobot& r, bool may_request = true) {
    if (!r.alive) {
      return;
    }
    if (!r.held.empty() && !r.waiting) {
      if (--r.hold_steps <= 0) {
        send(r, TicketAction::release, {r.held.begin(), r.held.end()});
      }
      return;
    }
    if (!r.waiting && r.held.empty() && may_request && pick(2) == 0) {
      std::vector<std::string> wanted;
      for (const char* id : {"a", "b", "c", "d"}) {
        if (pick(3) == 0) {
          wanted.emplace_back(id);
        }
      }
      if (wanted.empty()) {
        wanted.emplace_back(std::string(1, static_cast<char>('a' + pick(4))));
      }
      r.priority = static_cast<std::int32_t>(pick(4));
      r.waiting = wanted;
      send(r, TicketAction::reserve, wanted);
    }
  }

  void send(ModelRobot& r, TicketAction action, std::vector<std::string> regions) {
    Ticket t{r.id, std::move(regions), action, r.session, ++r.seq, r.priority};
    r.last_ticket = t;
    deliver(arbiter_->handle(t));
    if (action == TicketAction::reserve && r.held.size() == t.region_ids.size()) {
      // granted at once: keep position inside
      (void)arbiter_->update_robot_position(r.id, {1.0 + 10.0 * (t.region_ids[0][0] - 'a'), 1.0});
    }
  }

  void deliver(const std::vector<TicketReply>& replies) {
    for (const auto& reply : replies) {
      ModelRobot& r = robots_.at(reply.robot_id);
      if (reply.seq != 0 && reply.session != r.session) {
        continue;  // for an earlier run of this robot; the restart released it all
      }
      switch (reply.status) {
        case ReplyStatus::granted:
          for (const auto& id : reply.region_ids) {
            for (const auto& [other_id, other] : robots_) {
              ASSERT_TRUE(other_id == r.id || !other.held.contains(id))
                  << "region " << id << " granted to " << r.id << " while " << other_id
                  << " holds it";
            }
            r.held.insert(id);
          }
          r.waiting.reset();
          r.hold_steps = 1 + pick(4);
          ++grants_;
          break;
        case ReplyStatus::released:
          for (const auto& id : reply.region_ids) {
            r.held.erase(id);
          }
          if (reply.reason == ReplyReason::none) {
            r.waiting.reset();
          }
          break;
        case ReplyStatus::queued:
          break;
        case ReplyStatus::denied:
          ADD_FAILURE() << "unexpected denial for " << r.id << ": " << reply.detail;
          break;
      }
    }
  }

  void expect_no_change_denial(const Ticket& t, ReplyReason reason) {
    const auto version = arbiter_->version();
    const auto replies = arbiter_->handle(t);
    ASSERT_EQ(replies.size(), 1U);
    EXPECT_EQ(replies[0].status, ReplyStatus::denied);
    EXPECT_EQ(replies[0].reason, reason);
    EXPECT_EQ(arbiter_->version(), version);
  }

  void crash(ModelRobot& r) {
    // Half the time the robot had already driven out of its regions (release not sent).
    const bool left = pick(2) == 0;
    const core::Vec2 where = left ? core::Vec2{5.0, 50.0} : core::Vec2{1.0, 1.0};
    if (!r.held.empty()) {
      const char first = r.held.begin()->at(0);
      (void)arbiter_->update_robot_position(
          r.id, left ? where : core::Vec2{1.0 + 10.0 * (first - 'a'), 1.0});
    }
    r.alive = false;
    deliver(arbiter_->set_robot_alive(r.id, false));
  }

  void revive(ModelRobot& r, bool new_session) {
    r.alive = true;
    if (!new_session) {
      deliver(arbiter_->set_robot_alive(r.id, true));
      // Reconcile with /region_state (as RegionClient does): a request the server forgot
      // while the robot was away (server restart) is sent again.
      if (r.waiting) {
        bool queued = false;
        for (const auto& s : arbiter_->region_states()) {
          queued = queued || std::find(s.queue.begin(), s.queue.end(), r.id) != s.queue.end();
        }
        if (!queued) {
          send(r, TicketAction::reserve, *r.waiting);
        }
      }
      return;
    }
    // The robot process restarted: a new session, nothing remembered. It releases whatever
    // the server still holds or queues for it (as RegionClient does from /region_state).
    r.session += 1;
    r.seq = 0;
    r.waiting.reset();
    std::vector<std::string> mine;
    for (const auto& s : arbiter_->region_states()) {
      const bool queued = std::find(s.queue.begin(), s.queue.end(), r.id) != s.queue.end();
      if (s.holder == r.id || queued) {
        mine.push_back(s.region_id);
      }
    }
    if (!mine.empty()) {
      send(r, TicketAction::release, mine);
    }
    r.held.clear();
    deliver(arbiter_->set_robot_alive(r.id, true));
  }

  void operator_release() {
    const std::string id(1, static_cast<char>('a' + pick(4)));
    auto replies = arbiter_->operator_release(id);
    if (replies.ok()) {
      deliver(*replies);
    }
  }

  void restart_server(bool corrupt_tail) {
    arbiter_.reset();
    journal_.reset();
    if (corrupt_tail) {
      storage_.contents() += "deadbeef grant a intruder";
    }
    journal_ = std::make_unique<ArbiterJournal>(storage_, 64);
    auto regions = testing::three_regions();
    regions.push_back(testing::square_region("d", 30.0));
    arbiter_ = std::make_unique<RegionArbiter>(ArbiterConfig{}, regions, clock_, journal_.get());
    ASSERT_TRUE(arbiter_->restore().ok());
    ++server_restarts_;
    // Robots re-assert what they hold and re-send what they wait for.
    for (auto& [id, r] : robots_) {
      if (!r.alive) {
        continue;
      }
      if (r.waiting) {
        send(r, TicketAction::reserve, *r.waiting);
      } else if (!r.held.empty()) {
        send(r, TicketAction::reserve, {r.held.begin(), r.held.end()});
      }
    }
  }

  void check_invariants() {
    for (const auto& [id, r] : robots_) {
      for (const auto& region : r.held) {
        ASSERT_EQ(arbiter_->holder_of(region), id) << "robot believes it holds " << region;
      }
    }
  }

  ModelRobot& random_robot() {
    auto it = robots_.begin();
    std::advance(it, pick(kRobots));
    return it->second;
  }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }

  std::mt19937 rng_;
  core::SimClock clock_;
  MemoryJournalStorage storage_;
  std::unique_ptr<ArbiterJournal> journal_;
  std::unique_ptr<RegionArbiter> arbiter_;
  std::map<std::string, ModelRobot> robots_;
  int grants_ = 0;
  int server_restarts_ = 0;
};

class ArbiterRandomized : public ::testing::TestWithParam<unsigned> {};

TEST_P(ArbiterRandomized, OneHolderAlwaysAndEveryoneServed) {
  Simulation sim(GetParam());
  for (int i = 0; i < 3000 && !::testing::Test::HasFatalFailure(); ++i) {
    sim.step(true);
  }
  sim.drain();
  EXPECT_GT(sim.grants(), 300);
  EXPECT_GT(sim.server_restarts(), 20);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ArbiterRandomized, ::testing::Values(1U, 2U, 3U, 42U, 1234U));

}  // namespace
}  // namespace amr::traffic
