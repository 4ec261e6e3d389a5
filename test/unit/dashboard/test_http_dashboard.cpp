// The dashboard's HTTP face over real sockets (cpp-httplib's client): files, API, the live
// stream's rate cap, and every refusal of the operator actions.
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <nlohmann/json.hpp>

#include "amr/config/config_error.hpp"
#include "amr/dashboard/http_dashboard.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "amr/traffic/traffic_config.hpp"

namespace amr::dashboard {
namespace {

using nlohmann::json;

class FakeActions final : public OperatorActions {
 public:
  core::Result<std::string> release(const std::string& region,
                                    const std::string& lost_holder) override {
    released.push_back(region + " of " + lost_holder);
    return "ok released " + region;
  }
  core::Result<std::string> send_goal(const std::string& robot, const core::Pose2& goal) override {
    goals.emplace_back(robot, goal);
    if (robot == "amr_bad") {
      return core::make_error(core::ErrorCode::invalid_argument, "goal rejected by amr_bad");
    }
    return "goal accepted by " + robot;
  }
  std::vector<std::string> released;
  std::vector<std::pair<std::string, core::Pose2>> goals;
};

constexpr const char* kToken = "0123456789abcdef-secret";

class HttpDashboardTest : public ::testing::Test {
 protected:
  void start(bool actions_on, double rate_hz = 10.0) {
    web_.write("index.html", "<!doctype html><title>AMR site</title>");
    HttpOptions o;
    o.port = 0;
    o.web_root = web_.path();
    o.operator_actions = actions_on;
    o.token = kToken;
    o.rate_hz = rate_hz;
    http_ = std::make_unique<HttpDashboard>(view_, &actions_, o);
    ASSERT_TRUE(http_->start());
    client_ = std::make_unique<httplib::Client>("127.0.0.1", http_->port());
    client_->set_read_timeout(std::chrono::seconds(10));
    comm::FleetEntry a;
    a.pose.robot_id = "amr_a";
    a.alive = false;
    comm::FleetEntry b;
    b.pose.robot_id = "amr_b";
    view_.on_fleet({a, b});
    view_.on_region_state({{"dock", "amr_a", true, false, {}},
                           {"narrow", "amr_b", false, false, {"amr_a"}},
                           {"aisle", "", false, false, {}}});
  }

  httplib::Result post(const std::string& path, const json& body, const std::string& token) {
    httplib::Headers h;
    if (!token.empty()) {
      h.emplace("Authorization", "Bearer " + token);
    }
    return client_->Post(path.c_str(), h, body.dump(), "application/json");
  }

  static std::string error_of(const httplib::Result& r) {
    return json::parse(r->body).value("error", std::string());
  }

  SiteView view_;
  FakeActions actions_;
  test_support::TempDir web_;
  std::unique_ptr<HttpDashboard> http_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(HttpDashboardTest, ServesThePageSiteAndState) {
  start(false);
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("AMR site"), std::string::npos);
  auto site = client_->Get("/api/site");
  ASSERT_TRUE(site);
  EXPECT_FALSE(json::parse(site->body)["operator_actions"].get<bool>());
  auto state = client_->Get("/api/state");
  ASSERT_TRUE(state);
  EXPECT_EQ(json::parse(state->body)["robots"].size(), 2U);
  EXPECT_EQ(http_->url(), "http://127.0.0.1:" + std::to_string(http_->port()) + "/");
}

TEST_F(HttpDashboardTest, ASecondDashboardOnTheSamePortIsRefusedNamingTheAddress) {
  start(false);
  HttpOptions o;
  o.port = http_->port();
  o.web_root = web_.path();
  HttpDashboard second(view_, nullptr, o);
  auto ok = second.start();
  ASSERT_FALSE(ok) << "two listeners on one port would split the browsers between them";
  EXPECT_NE(ok.error().message.find("127.0.0.1:" + std::to_string(http_->port())),
            std::string::npos)
      << ok.error().message;
  o.web_root = web_.path() / "nowhere";
  o.port = 0;
  HttpDashboard no_page(view_, nullptr, o);
  auto missing = no_page.start();
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("no index.html in"), std::string::npos);
}

TEST_F(HttpDashboardTest, TheLiveStreamSendsStateAtMostAtItsRate) {
  start(false, /*rate_hz=*/10.0);
  std::atomic<bool> stop{false};
  std::thread pump([&] {  // changes at ~1 kHz: far faster than the cap
    for (int i = 0; !stop; ++i) {
      comm::FleetEntry e;
      e.pose.robot_id = "amr_b";
      e.pose.stamp_ns = i;
      view_.on_fleet({e});
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  int messages = 0;
  std::string first;
  std::string buffer;
  const auto t0 = std::chrono::steady_clock::now();
  auto r = client_->Get("/api/live", [&](const char* data, std::size_t n) {
    buffer.append(data, n);
    for (auto at = buffer.find("\n\n"); at != std::string::npos; at = buffer.find("\n\n")) {
      const std::string msg = buffer.substr(0, at);
      buffer.erase(0, at + 2);
      if (msg.rfind("event: live\ndata: ", 0) == 0) {
        if (++messages == 1) {
          first = msg.substr(18);
        }
      }
    }
    return std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(1500);
  });
  stop = true;
  pump.join();
  ASSERT_GE(messages, 1);
  EXPECT_EQ(json::parse(first)["robots"].size(), 2U);
  EXPECT_LE(messages, 17) << "1.5 s at 10 Hz, one at once";
}

TEST_F(HttpDashboardTest, OnlyKMaxStreamsPagesAreLiveAtOnceAndTheApiStillAnswers) {
  start(false);
  std::atomic<bool> hold{true};
  std::atomic<int> open{0};
  std::vector<std::thread> pages;
  for (int i = 0; i < HttpDashboard::kMaxStreams; ++i) {
    pages.emplace_back([&] {
      httplib::Client c("127.0.0.1", http_->port());
      bool counted = false;
      (void)c.Get("/api/live", [&](const char*, std::size_t) {
        if (!counted) {
          counted = true;
          ++open;
        }
        return hold.load();
      });
    });
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (open < HttpDashboard::kMaxStreams && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(open, HttpDashboard::kMaxStreams);
  auto ninth = client_->Get("/api/live");
  ASSERT_TRUE(ninth);
  EXPECT_EQ(ninth->status, 503);
  EXPECT_NE(error_of(ninth).find("too many open dashboards"), std::string::npos);
  auto api = client_->Get("/api/state");
  ASSERT_TRUE(api);
  EXPECT_EQ(api->status, 200) << "the API keeps its threads";
  hold = false;
  view_.on_region_state({});  // a change: each stream writes, sees hold false and ends
  for (auto& t : pages) {
    t.join();
  }
}

TEST_F(HttpDashboardTest, ActionsOffAreRefusedWhateverTheToken) {
  start(false);
  auto r = post("/api/release", {{"region", "dock"}}, kToken);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_NE(error_of(r).find("operator actions are off"), std::string::npos);
  EXPECT_TRUE(actions_.released.empty());
}

TEST_F(HttpDashboardTest, AMissingOrBadTokenIsRefusedAndNothingChanges) {
  start(true);
  auto missing = post("/api/release", {{"region", "dock"}}, "");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 401);
  EXPECT_NE(error_of(missing).find("missing token"), std::string::npos);
  auto bad = post("/api/release", {{"region", "dock"}}, "0123456789abcdef-secreT");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 403);
  EXPECT_EQ(error_of(bad), "bad token");
  auto short_one = post("/api/goal", {{"robot", "amr_b"}, {"x", 1}, {"y", 1}}, "0123");
  ASSERT_TRUE(short_one);
  EXPECT_EQ(short_one->status, 403);
  EXPECT_TRUE(actions_.released.empty());
  EXPECT_TRUE(actions_.goals.empty());
}

TEST_F(HttpDashboardTest, WithTheTokenALostRobotsRegionIsReleased) {
  start(true);
  auto r = post("/api/release", {{"region", "dock"}}, kToken);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body)["message"], "ok released dock");
  EXPECT_EQ(actions_.released, std::vector<std::string>{"dock of amr_a"});
}

TEST_F(HttpDashboardTest, OnlyARegionHeldByALostRobotIsReleased) {
  start(true);
  auto alive = post("/api/release", {{"region", "narrow"}}, kToken);
  ASSERT_TRUE(alive);
  EXPECT_EQ(alive->status, 409);
  EXPECT_NE(error_of(alive).find("held by amr_b, which is alive"), std::string::npos);
  auto free = post("/api/release", {{"region", "aisle"}}, kToken);
  ASSERT_TRUE(free);
  EXPECT_EQ(free->status, 409);
  auto unknown = post("/api/release", {{"region", "moon"}}, kToken);
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
  auto no_region = post("/api/release", {{"regio", "dock"}}, kToken);
  ASSERT_TRUE(no_region);
  EXPECT_EQ(no_region->status, 400);
  EXPECT_NE(error_of(no_region).find("region: expected"), std::string::npos);
  EXPECT_TRUE(actions_.released.empty());
}

TEST_F(HttpDashboardTest, AGoalIsCheckedFieldByFieldThenSent) {
  start(true);
  auto bad_y = post("/api/goal", {{"robot", "amr_b"}, {"x", 1.0}, {"y", "two"}}, kToken);
  ASSERT_TRUE(bad_y);
  EXPECT_EQ(bad_y->status, 400);
  EXPECT_NE(error_of(bad_y).find("y: expected a finite number"), std::string::npos);
  auto stranger = post("/api/goal", {{"robot", "amr_z"}, {"x", 1.0}, {"y", 2.0}}, kToken);
  ASSERT_TRUE(stranger);
  EXPECT_EQ(stranger->status, 404);
  auto not_json = client_->Post("/api/goal", {{"Authorization", std::string("Bearer ") + kToken}},
                                "{x", "application/json");
  ASSERT_TRUE(not_json);
  EXPECT_EQ(not_json->status, 400);
  EXPECT_TRUE(actions_.goals.empty());
  auto ok = post("/api/goal", {{"robot", "amr_b"}, {"x", 1.5}, {"y", 2.5}, {"yaw", 0.25}}, kToken);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  ASSERT_EQ(actions_.goals.size(), 1U);
  EXPECT_EQ(actions_.goals[0].first, "amr_b");
  EXPECT_DOUBLE_EQ(actions_.goals[0].second.y, 2.5);
  EXPECT_DOUBLE_EQ(actions_.goals[0].second.yaw, 0.25);
}

TEST(DashboardAddress, ParsesHostAndPortAndNamesTheFieldWhenWrong) {
  auto ok = parse_address("127.0.0.1:8080", "dashboard.address");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->first, "127.0.0.1");
  EXPECT_EQ(ok->second, 8080);
  for (const char* bad : {"127.0.0.1", ":80", "host:", "host:99999", "host:8o"}) {
    auto r = parse_address(bad, "dashboard.address");
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().message.find("dashboard.address: expected HOST:PORT"), std::string::npos);
  }
}

TEST(DashboardConfig, ActionsWithoutATokenAreAConfigErrorNamingTheField) {
  test_support::TempDir dir;
  const auto file =
      dir.write("traffic.yaml", "dashboard:\n  operator_actions: true\n  token: short\n");
  try {
    (void)traffic::load_traffic_config(file);
    FAIL() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("dashboard.token"), std::string::npos) << e.what();
  }
  const auto good = dir.write("good.yaml",
                              "dashboard:\n  address: 0.0.0.0:9000\n  operator_actions: true\n"
                              "  token_file: token.txt\n");
  const auto c = traffic::load_traffic_config(good);
  EXPECT_EQ(c.dashboard.address, "0.0.0.0:9000");
  EXPECT_EQ(c.dashboard.token_file, dir.path() / "token.txt");
}

}  // namespace
}  // namespace amr::dashboard
