// Bad input on the wire: raw writers bypass the sender-side checks; the receiving port must
// reject each sample with a reason and keep what it accepted before.
#include <gtest/gtest.h>

#include <cmath>

#include "amr/comm/converters.hpp"
#include "amr/comm/typed_pubsub.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "port_harness.hpp"

namespace amr::comm {
namespace {

using namespace std::chrono_literals;

template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = 8000ms) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) {
      return true;
    }
    std::this_thread::sleep_for(10ms);
  }
  return pred();
}

TEST(WireRejections, ServerRejectsBadPosesAndKeepsGoodOnes) {
  config::CommConfig c;
  c.domain_id = testing::unique_domain_id();
  auto server = std::move(make_dds_server_port(c).value());
  std::mutex m;
  std::vector<RobotPoseSample> poses;
  std::vector<Rejection> rejected;
  ServerHandlers h;
  h.on_pose = [&](const RobotPoseSample& p) {
    std::lock_guard l(m);
    poses.push_back(p);
  };
  h.on_rejected = [&](const Rejection& r) {
    std::lock_guard l(m);
    rejected.push_back(r);
  };
  ASSERT_TRUE(server->start(h).ok());
  ASSERT_TRUE(server->watch_robot("amr_a").ok());

  auto raw = Participant::create(c, "raw").value();
  auto w = std::move(
      Writer<msg::RobotPose, msg::RobotPosePubSubType>::create(raw, Topic::pose, "amr_a").value());
  ASSERT_TRUE(eventually([&] { return w->matched() > 0; }));
  msg::RobotPose good = to_msg(RobotPoseSample{"amr_a", {1, 1, 0}, {}, 0.3, 1}).value();
  msg::RobotPose nan_pose = good;
  nan_pose.x_m(std::nan(""));
  msg::RobotPose impostor = good;
  impostor.robot_id("amr_b");
  ASSERT_TRUE(eventually([&] {
    w->write(good);
    std::lock_guard l(m);
    return !poses.empty();
  }));
  ASSERT_TRUE(eventually([&] {
    w->write(nan_pose);
    w->write(impostor);
    std::lock_guard l(m);
    return rejected.size() >= 2;
  }));
  std::lock_guard l(m);
  for (const auto& p : poses) {
    EXPECT_TRUE(core::is_finite(p.pose));
    EXPECT_EQ(p.robot_id, "amr_a");
  }
  bool saw_nan = false;
  bool saw_impostor = false;
  for (const auto& r : rejected) {
    saw_nan = saw_nan || r.reason.find("non-finite") != std::string::npos;
    saw_impostor = saw_impostor || r.reason.find("amr_b") != std::string::npos;
    EXPECT_EQ(r.topic, Topic::pose);
  }
  EXPECT_TRUE(saw_nan);
  EXPECT_TRUE(saw_impostor);
}

TEST(WireRejections, RobotRejectsInconsistentGridAndKeepsThePrevious) {
  config::CommConfig c;
  c.domain_id = testing::unique_domain_id();
  auto robot = std::move(make_dds_robot_port(c, "amr_a").value());
  std::mutex m;
  std::vector<Grid8Sample> masks;
  std::vector<Rejection> rejected;
  RobotHandlers h;
  h.on_prohibition_mask = [&](const Grid8Sample& g) {
    std::lock_guard l(m);
    masks.push_back(g);
  };
  h.on_rejected = [&](const Rejection& r) {
    std::lock_guard l(m);
    rejected.push_back(r);
  };
  ASSERT_TRUE(robot->start(h).ok());

  auto raw = Participant::create(c, "raw").value();
  auto w = std::move(
      Writer<msg::Grid8, msg::Grid8PubSubType>::create(raw, Topic::prohibition_mask).value());
  msg::Grid8 good;
  good.version(1);
  good.geometry().width(4);
  good.geometry().height(4);
  good.geometry().resolution_m(0.1);
  good.data().assign(16, 100);
  ASSERT_TRUE(w->write(good));
  ASSERT_TRUE(eventually([&] {
    std::lock_guard l(m);
    return !masks.empty();
  }));
  msg::Grid8 bad = good;
  bad.version(2);
  bad.data().resize(15);
  ASSERT_TRUE(w->write(bad));
  ASSERT_TRUE(eventually([&] {
    std::lock_guard l(m);
    return !rejected.empty();
  }));
  std::lock_guard l(m);
  ASSERT_EQ(masks.size(), 1U);
  EXPECT_EQ(masks[0].version, 1U);
  EXPECT_EQ(rejected[0].topic, Topic::prohibition_mask);
  EXPECT_NE(rejected[0].reason.find("15 cells"), std::string::npos) << rejected[0].reason;
}

}  // namespace
}  // namespace amr::comm
