#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "amr/core/result.hpp"
#include "amr/dashboard/operator_actions.hpp"
#include "amr/dashboard/site_view.hpp"

namespace httplib {
class Server;
}

namespace amr::dashboard {

struct HttpOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                 ///< 0: any free port (port() tells which)
  double rate_hz = 10.0;           ///< [Hz] live messages per browser, at most
  std::filesystem::path web_root;  ///< index.html and the page's scripts and style
  /// Empty: actions are refused ("off"). Otherwise the Bearer token every action must carry.
  std::string token;
  bool operator_actions = false;
};

/// The dashboard's HTTP face (cpp-httplib): the page's files, GET /api/site, GET /api/state,
/// GET /api/live (Server-Sent Events, one `live` message per change at most rate_hz), and
/// the operator actions POST /api/release and POST /api/goal, each refused unless actions
/// are on and the request carries the token. Every refusal is logged to stderr with the
/// client's address. Its own threads; stop() (or the destructor) ends them.
class HttpDashboard {
 public:
  HttpDashboard(SiteView& view, OperatorActions* actions, HttpOptions options);
  ~HttpDashboard();
  HttpDashboard(const HttpDashboard&) = delete;
  HttpDashboard& operator=(const HttpDashboard&) = delete;

  /// Binds and starts serving; an error names the address (in use, not local, ...).
  core::Status start();
  void stop();
  int port() const noexcept { return port_; }
  /// "http://HOST:PORT/"
  std::string url() const;
  /// Open pages at once (each holds one of the 16 HTTP threads); more are answered 503.
  static constexpr int kMaxStreams = 8;

 private:
  void routes();

  SiteView& view_;
  OperatorActions* actions_;
  HttpOptions options_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  std::atomic<int> streams_{0};  ///< open /api/live streams
  int port_ = 0;
};

/// Splits "HOST:PORT" (port 0..65535); the error names `field` and what was expected.
core::Result<std::pair<std::string, int>> parse_address(const std::string& address,
                                                        const std::string& field);
/// The page's files next to the executable: <exe>/../share/amr/dashboard (the build tree and
/// an install both lay them out so), or $AMR_DASHBOARD_WEB.
std::filesystem::path default_web_root();

}  // namespace amr::dashboard
