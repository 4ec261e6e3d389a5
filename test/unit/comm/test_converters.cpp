#include "amr/comm/converters.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace amr::comm {
namespace {

msg::Grid8 valid_grid8() {
  msg::Grid8 m;
  m.geometry().width(4);
  m.geometry().height(3);
  m.geometry().resolution_m(0.1);
  m.data().assign(12, 7);
  m.version(3);
  return m;
}

TEST(Converters, PoseRoundTrip) {
  RobotPoseSample p{"amr_a", {1.5, -2.0, 0.3}, {0.4, -0.2}, 0.3, 123};
  const auto m = to_msg(p);
  ASSERT_TRUE(m.ok());
  const auto back = from_msg(*m);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->pose, p.pose);
  EXPECT_EQ(back->twist, p.twist);
  EXPECT_EQ(back->stamp_ns, 123);
}

TEST(Converters, BadPosesAreRejectedWithAReason) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  msg::RobotPose m = to_msg(RobotPoseSample{"amr_a", {}, {}, 0.3, 1}).value();
  auto expect_rejected = [](const msg::RobotPose& bad, const std::string& words) {
    const auto r = from_msg(bad);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, core::ErrorCode::invalid_argument);
    EXPECT_NE(r.error().message.find(words), std::string::npos) << r.error().message;
  };
  msg::RobotPose bad = m;
  bad.x_m(nan);
  expect_rejected(bad, "non-finite");
  bad = m;
  bad.w_radps(inf);
  expect_rejected(bad, "non-finite");
  bad = m;
  bad.radius_m(0.0);
  expect_rejected(bad, "radius_m");
  bad = m;
  bad.robot_id("amr/../x");
  expect_rejected(bad, "robot_id");
  bad = m;
  bad.robot_id("");
  expect_rejected(bad, "robot_id");
}

TEST(Converters, GridRoundTripKeepsGeometry) {
  const auto g = from_msg(valid_grid8());
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->grid.width(), 4);
  EXPECT_EQ(g->grid.height(), 3);
  EXPECT_EQ(g->version, 3U);
  const auto m = to_msg(*g);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->data(), valid_grid8().data());
  EXPECT_DOUBLE_EQ(m->geometry().resolution_m(), 0.1);
}

TEST(Converters, InconsistentOrOversizedGridsAreRejected) {
  msg::Grid8 m = valid_grid8();
  m.data().pop_back();
  auto r = from_msg(m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("11 cells"), std::string::npos) << r.error().message;

  m = valid_grid8();
  m.geometry().width(0);
  EXPECT_FALSE(from_msg(m).ok());

  m = valid_grid8();
  m.geometry().width(200000);
  m.geometry().height(200000);
  r = from_msg(m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("oversized"), std::string::npos) << r.error().message;

  m = valid_grid8();
  m.geometry().resolution_m(std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(from_msg(m).ok());
  m = valid_grid8();
  m.geometry().origin_x_m(std::numeric_limits<double>::infinity());
  EXPECT_FALSE(from_msg(m).ok());
}

TEST(Converters, LaneAnglesOutOfRangeAreRejected) {
  msg::Grid16 m;
  m.geometry().width(2);
  m.geometry().height(1);
  m.geometry().resolution_m(0.05);
  m.data() = {0, 35999};
  EXPECT_TRUE(from_msg(m).ok());
  m.data() = {65535, 36000};
  const auto r = from_msg(m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("data[1]"), std::string::npos) << r.error().message;
}

TEST(Converters, RegionsAreValidated) {
  msg::RegionList m;
  msg::RegionDef d;
  d.id("narrow");
  for (auto [x, y] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}}) {
    msg::Point2 p;
    p.x_m(x);
    p.y_m(y);
    d.vertices().push_back(p);
  }
  d.margin_m(0.4);
  m.regions().push_back(d);
  const auto ok = from_msg(m);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->regions[0].id, "narrow");
  EXPECT_TRUE(to_msg(*ok).ok());

  m.regions().push_back(d);  // duplicate id
  EXPECT_FALSE(from_msg(m).ok());
  m.regions().pop_back();
  m.regions()[0].vertices().pop_back();  // two points: no area
  EXPECT_FALSE(from_msg(m).ok());
  m.regions()[0] = d;
  m.regions()[0].margin_m(-1.0);
  EXPECT_FALSE(from_msg(m).ok());
}

TEST(Converters, TicketsAndRepliesRoundTrip) {
  traffic::Ticket t{"amr_a", {"a", "b"}, traffic::TicketAction::release, 9, 10, -2};
  const auto back = from_msg(to_msg(t).value());
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->region_ids, t.region_ids);
  EXPECT_EQ(back->action, t.action);
  EXPECT_EQ(back->priority, -2);

  traffic::TicketReply r{
      "amr_a", {"a"}, 9, 10, traffic::ReplyStatus::denied, traffic::ReplyReason::stale_seq,
      0,       "old"};
  const auto rb = from_msg(to_msg(r).value());
  ASSERT_TRUE(rb.ok());
  EXPECT_EQ(rb->reason, traffic::ReplyReason::stale_seq);
  EXPECT_EQ(rb->status, traffic::ReplyStatus::denied);

  msg::TicketReply bad = to_msg(r).value();
  bad.reason("because");
  EXPECT_FALSE(from_msg(bad).ok());
  msg::Ticket bad_ticket = to_msg(t).value();
  bad_ticket.action(static_cast<msg::TicketAction>(7));
  EXPECT_FALSE(from_msg(bad_ticket).ok());
}

TEST(Converters, RegionStateRoundTrip) {
  std::vector<traffic::RegionStatus> s{{"a", "amr_a", true, false, {"amr_b", "amr_c"}},
                                       {"b", "", false, false, {}}};
  const auto back = from_msg(to_msg(s, 5).value());
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, s);
}

}  // namespace
}  // namespace amr::comm
