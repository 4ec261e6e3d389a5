// Over real Fast DDS in one process: a raw writer under the real type name sends samples that
// do not decode; the project's readers drop and count each one and go on (issue 17). A pose
// writer deleted while its participant lives marks its robot lost.
#include <gtest/gtest.h>

#include <mutex>
#include <thread>

#include "amr/comm/converters.hpp"
#include "amr/comm/typed_pubsub.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "malformed.hpp"
#include "port_harness.hpp"
#include "raw_writer.hpp"

namespace amr::comm {
namespace {

using namespace std::chrono_literals;

template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = 10000ms) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) {
      return true;
    }
    std::this_thread::sleep_for(10ms);
  }
  return pred();
}

TEST(MalformedReader, TruncatedAndForeignSamplesAreCountedNotDeliveredAndGoodOnesStillArrive) {
  config::CommConfig c;
  c.domain_id = testing::unique_domain_id();
  auto server = std::move(make_dds_server_port(c, "server_under_test").value());
  std::mutex m;
  std::vector<traffic::Ticket> tickets;
  std::vector<Rejection> rejected;
  ServerHandlers h;
  h.on_ticket = [&](const traffic::Ticket& t) {
    std::lock_guard l(m);
    tickets.push_back(t);
  };
  h.on_rejected = [&](const Rejection& r) {
    std::lock_guard l(m);
    rejected.push_back(r);
  };
  ASSERT_TRUE(server->start(h).ok());

  auto raw = Participant::create(c, "raw").value();
  test::RawWriter w(raw, Topic::ticket, "amr::msg::Ticket");
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE(eventually([&] { return w.matched() > 0; }));
  msg::Ticket t;
  t.robot_id("amr_a");
  t.region_ids({"narrow"});
  t.session(1);
  t.seq(1);
  const auto valid = test::serialized<msg::TicketPubSubType>(t);
  // Cut after the region ids: the generated deserializer returns false there and Fast DDS
  // would hand the head of the ticket out as a valid sample (session and seq left at 0).
  std::vector<std::uint8_t> head(valid.begin(), valid.begin() + 28);
  std::vector<std::uint8_t> xcdr2 = valid;
  xcdr2[1] = 0x07;
  const auto before = reader_health("rt/ticket", "server_under_test")->malformed();
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(w.write(head));
    ASSERT_TRUE(w.write(xcdr2));
    if (i % 10 == 9) {
      w.wait_acknowledged(2000ms);  // well within the reader's history depth (64)
    }
  }
  ASSERT_TRUE(w.write(valid));
  w.wait_acknowledged(5000ms);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard l(m);
    return !tickets.empty();
  }));
  EXPECT_TRUE(eventually([&] {
    return reader_health("rt/ticket", "server_under_test")->malformed() - before == 100;
  })) << reader_health("rt/ticket", "server_under_test")->malformed() - before;
  std::lock_guard l(m);
  ASSERT_EQ(tickets.size(), 1U) << "only the whole ticket is delivered";
  EXPECT_EQ(tickets[0].seq, 1U);
  EXPECT_TRUE(rejected.empty()) << "undecodable samples never reach the converters";
}

TEST(MalformedReader, APoseWriterDeletedWhileItsParticipantLivesMarksTheRobotLost) {
  config::CommConfig c;
  c.domain_id = testing::unique_domain_id();
  auto server = std::move(make_dds_server_port(c).value());
  std::mutex m;
  std::vector<bool> liveliness;
  ServerHandlers h;
  h.on_robot_liveliness = [&](const std::string& id, bool alive) {
    std::lock_guard l(m);
    if (id == "amr_a") {
      liveliness.push_back(alive);
    }
  };
  ASSERT_TRUE(server->start(h).ok());
  ASSERT_TRUE(server->watch_robot("amr_a").ok());
  auto robot = Participant::create(c, "amr_a").value();
  auto w = std::move(
      Writer<msg::RobotPose, msg::RobotPosePubSubType>::create(robot, Topic::pose, "amr_a")
          .value());
  const auto pose = to_msg(RobotPoseSample{"amr_a", {1, 1, 0}, {}, 0.3, 1}).value();
  ASSERT_TRUE(eventually([&] {
    w->write(pose);
    std::lock_guard l(m);
    return !liveliness.empty() && liveliness.back();
  }));
  w.reset();  // the participant stays: its automatic liveliness goes on
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard l(m);
        return !liveliness.back();
      },
      5000ms))
      << "the robot is still alive after its pose writer was deleted";
}

}  // namespace
}  // namespace amr::comm
