#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "amr/comm/ports.hpp"
#include "amr/comm/robot_ops.hpp"
#include "amr/dashboard/http_dashboard.hpp"
#include "amr/dashboard/site_actions.hpp"
#include "amr/dashboard/site_view.hpp"

namespace amr::dashboard {

/// The dashboard of a running site: a read-only observer of the server's topics (`site`),
/// each robot's status and plan (`operators`, watched as robots appear on /multi_robot),
/// the SiteView they feed and its HTTP face. Owns the ports so their listener threads are
/// gone before the view they write into.
class LiveDashboard {
 public:
  /// `control_socket`: the traffic server's (`amr ctl`), for the release action; the
  /// actions exist only with http.operator_actions and a socket (the simulator has none).
  LiveDashboard(std::unique_ptr<comm::SitePort> site, std::unique_ptr<comm::OperatorPort> operators,
                HttpOptions http, const std::filesystem::path& control_socket = {});
  ~LiveDashboard();
  LiveDashboard(const LiveDashboard&) = delete;
  LiveDashboard& operator=(const LiveDashboard&) = delete;

  /// Starts reading and serving; an error names what failed (the address, a port).
  core::Status start();
  void stop();
  std::string url() const { return http_.url(); }
  const SiteView& view() const noexcept { return view_; }

 private:
  void watch_new_robots();

  SiteView view_;
  std::unique_ptr<comm::SitePort> site_;
  std::unique_ptr<comm::OperatorPort> operators_;
  std::unique_ptr<OperatorActions> actions_;
  HttpDashboard http_;
  std::set<std::string> watched_;
  std::thread watcher_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
};

}  // namespace amr::dashboard
