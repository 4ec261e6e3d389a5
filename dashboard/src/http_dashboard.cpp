#include "amr/dashboard/http_dashboard.hpp"

#include <httplib.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "safe_json.hpp"

namespace amr::dashboard {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

void answer(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(safe_dump(body), "application/json");
}

void refuse(const httplib::Request& req, httplib::Response& res, int status,
            const std::string& why) {
  std::fprintf(stderr, "amr dashboard: refused %s %s from %s: %s\n", req.method.c_str(),
               req.path.c_str(), req.remote_addr.c_str(), why.c_str());
  answer(res, status, {{"ok", false}, {"error", why}});
}

/// Equal strings in a time that does not depend on where they first differ.
bool same_secret(const std::string& a, const std::string& b) {
  unsigned diff = a.size() == b.size() ? 0U : 1U;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned>(a[i] ^ (i < b.size() ? b[i] : 0));
  }
  return diff == 0U;
}

std::optional<double> number_field(const json& body, const char* key) {
  const auto it = body.find(key);
  if (it == body.end() || !it->is_number()) {
    return std::nullopt;
  }
  const double v = it->get<double>();
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

}  // namespace

HttpDashboard::HttpDashboard(SiteView& view, OperatorActions* actions, HttpOptions options)
    : view_(view), actions_(actions), options_(std::move(options)) {}

HttpDashboard::~HttpDashboard() {
  stop();
}

std::string HttpDashboard::url() const {
  std::string u = "http://";
  u.append(options_.host).append(":").append(std::to_string(port_)).append("/");
  return u;
}

core::Status HttpDashboard::start() {
  const std::string where = options_.host + ":" + std::to_string(options_.port);
  if (!std::filesystem::is_regular_file(options_.web_root / "index.html")) {
    return core::make_error(core::ErrorCode::not_found,
                            "dashboard: no index.html in " + options_.web_root.string() +
                                " (the page's files; set AMR_DASHBOARD_WEB or --web-root)");
  }
  server_ = std::make_unique<httplib::Server>();
  // Each open page holds one thread for its live stream; the API keeps the rest.
  server_->new_task_queue = [] { return new httplib::ThreadPool(16); };
  server_->set_write_timeout(std::chrono::seconds(2));
  // An idle keep-alive connection holds a thread too: let it go after a second.
  server_->set_keep_alive_timeout(1);
  // cpp-httplib's default adds SO_REUSEPORT, which lets a second dashboard bind the same
  // port silently and take half the browsers: address reuse after a restart only.
  server_->set_socket_options([](socket_t sock) {
    const int yes = 1;
    (void)::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  if (!server_->set_mount_point("/", options_.web_root.string())) {
    return core::make_error(core::ErrorCode::io_error,
                            "dashboard: cannot serve " + options_.web_root.string());
  }
  routes();
  if (options_.port == 0) {
    port_ = server_->bind_to_any_port(options_.host);
  } else {
    port_ = server_->bind_to_port(options_.host, options_.port) ? options_.port : -1;
  }
  if (port_ <= 0) {
    return core::make_error(
        core::ErrorCode::io_error,
        "dashboard: cannot listen on " + where + " (in use, or not an address of this machine)");
  }
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  // Server::stop() before the loop runs is lost (cpp-httplib 0.11) and stop() would then
  // wait for ever: start() returns only once the loop is up.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!server_->is_running()) {
    if (std::chrono::steady_clock::now() > give_up) {
      return core::make_error(core::ErrorCode::timeout,
                              "dashboard: " + where + ": the HTTP loop did not start in 10 s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return {};
}

void HttpDashboard::stop() {
  stopping_ = true;
  if (server_) {
    server_->stop();
  }
  if (thread_.joinable()) {
    thread_.join();
  }
}

void HttpDashboard::routes() {
  auto& s = *server_;
  s.Get("/api/site", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(view_.site_json(), "application/json");
  });
  s.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(view_.live_json(), "application/json");
  });
  s.Get("/api/live", [this](const httplib::Request& req, httplib::Response& res) {
    // Each stream holds an HTTP thread for as long as the page is open: a cap keeps threads
    // for the API (and the actions) however many pages are open.
    if (streams_.fetch_add(1) >= kMaxStreams) {
      streams_.fetch_sub(1);
      refuse(req, res, 503,
             "too many open dashboards (" + std::to_string(kMaxStreams) +
                 " live streams at most): close one");
      return;
    }
    res.set_header("Cache-Control", "no-store");
    struct Stream {
      std::uint64_t seen = 0;
      bool first = true;
      Clock::time_point last{};
    };
    auto st = std::make_shared<Stream>();
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.0 / options_.rate_hz));
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, st, period](std::size_t, httplib::DataSink& sink) {
          try {
            if (stopping_) {
              return false;
            }
            if (!st->first && !view_.wait_change(st->seen, std::chrono::seconds(1))) {
              // Nothing new for a second: a comment line finds a browser that left.
              static constexpr char kKeepAlive[] = ": keep-alive\n\n";
              return !stopping_ && sink.write(kKeepAlive, sizeof(kKeepAlive) - 1);
            }
            // At most rate_hz: a change sooner than that waits and goes out with the next.
            const auto due = st->last + period;
            if (Clock::now() < due) {
              std::this_thread::sleep_until(due);
            }
            st->first = false;
            st->last = Clock::now();
            std::string msg = "event: live\ndata: ";
            msg.append(view_.live_json(&st->seen)).append("\n\n");
            return !stopping_ && sink.write(msg.data(), msg.size());
          } catch (const std::exception& e) {
            // Outside cpp-httplib's handler guard: an escaping exception would end the process.
            std::fprintf(stderr, "amr dashboard: live stream ended: %s\n", e.what());
            return false;
          }
        },
        [this](bool) { streams_.fetch_sub(1); });
  });
  auto guarded = [this](auto&& action) {
    return [this, action](const httplib::Request& req, httplib::Response& res) {
      if (!options_.operator_actions || actions_ == nullptr) {
        refuse(req, res, 403,
               "operator actions are off (traffic.yaml dashboard.operator_actions: true and a "
               "token turn them on)");
        return;
      }
      const std::string auth = req.get_header_value("Authorization");
      static constexpr std::string_view kBearer = "Bearer ";
      if (auth.empty() || auth.rfind(kBearer, 0) != 0 || auth.size() == kBearer.size()) {
        refuse(req, res, 401,
               "missing token: send the header Authorization: Bearer <dashboard token>");
        return;
      }
      if (!same_secret(auth.substr(kBearer.size()), options_.token)) {
        refuse(req, res, 403, "bad token");
        return;
      }
      const json body = json::parse(req.body, nullptr, false);
      if (body.is_discarded() || !body.is_object()) {
        refuse(req, res, 400, "body: expected a JSON object");
        return;
      }
      action(req, res, body);
    };
  };
  s.Post("/api/release",
         guarded([this](const httplib::Request& req, httplib::Response& res, const json& body) {
           const auto it = body.find("region");
           if (it == body.end() || !it->is_string() || it->get<std::string>().empty()) {
             refuse(req, res, 400, "region: expected a region id (string)");
             return;
           }
           const std::string region = it->get<std::string>();
           const auto state = view_.region(region);
           if (!state) {
             refuse(req, res, 404, "region " + region + ": not one of the site's regions");
             return;
           }
           if (state->holder.empty()) {
             refuse(req, res, 409, "region " + region + " is free: nothing to release");
             return;
           }
           if (!state->holder_lost) {
             refuse(req, res, 409,
                    "region " + region + " is held by " + state->holder +
                        ", which is alive: only a region held by a lost robot is released here");
             return;
           }
           auto done = actions_->release(region, state->holder);
           if (!done) {
             refuse(req, res, 502, done.error().message);
             return;
           }
           std::fprintf(stderr, "amr dashboard: %s released %s (held by lost %s): %s\n",
                        req.remote_addr.c_str(), region.c_str(), state->holder.c_str(),
                        done->c_str());
           answer(res, 200, {{"ok", true}, {"message", *done}});
         }));
  s.Post("/api/goal",
         guarded([this](const httplib::Request& req, httplib::Response& res, const json& body) {
           const auto it = body.find("robot");
           if (it == body.end() || !it->is_string()) {
             refuse(req, res, 400, "robot: expected a robot id (string)");
             return;
           }
           const std::string robot = it->get<std::string>();
           if (!view_.robot(robot)) {
             refuse(req, res, 404, "robot " + robot + ": not on this site");
             return;
           }
           const auto x = number_field(body, "x");
           const auto y = number_field(body, "y");
           const auto yaw = body.contains("yaw") ? number_field(body, "yaw") : 0.0;
           if (!x || !y || !yaw) {
             refuse(req, res, 400,
                    std::string(!x   ? "x"
                                : !y ? "y"
                                     : "yaw") +
                        ": expected a finite number (map frame, m / rad)");
             return;
           }
           auto done = actions_->send_goal(robot, {*x, *y, *yaw});
           if (!done) {
             refuse(req, res, 502, done.error().message);
             return;
           }
           std::fprintf(stderr, "amr dashboard: %s sent %s to (%.2f, %.2f, %.2f): %s\n",
                        req.remote_addr.c_str(), robot.c_str(), *x, *y, *yaw, done->c_str());
           answer(res, 200, {{"ok", true}, {"message", *done}});
         }));
}

core::Result<std::pair<std::string, int>> parse_address(const std::string& address,
                                                        const std::string& field) {
  const auto colon = address.rfind(':');
  const auto bad = [&] {
    return core::make_error(
        core::ErrorCode::invalid_argument,
        field + ": expected HOST:PORT (port 0..65535), got \"" + address + "\"");
  };
  if (colon == std::string::npos || colon == 0 || colon + 1 == address.size()) {
    return bad();
  }
  char* end = nullptr;
  const std::string port_text = address.substr(colon + 1);
  const long port = std::strtol(port_text.c_str(), &end, 10);
  if (*end != '\0' || port < 0 || port > 65535) {
    return bad();
  }
  return std::pair{address.substr(0, colon), static_cast<int>(port)};
}

std::filesystem::path default_web_root() {
  if (const char* env = std::getenv("AMR_DASHBOARD_WEB"); env != nullptr && *env != '\0') {
    return env;
  }
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path("share/amr/dashboard")
            : exe.parent_path().parent_path() / "share" / "amr" / "dashboard";
}

}  // namespace amr::dashboard
