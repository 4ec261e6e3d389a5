#include "amr/test_support/headless_browser.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string_view>
#include <utility>

extern char** environ;

namespace amr::test_support {

namespace {

using nlohmann::json;
using std::chrono::milliseconds;

constexpr std::array<const char*, 6> kFlags = {"--headless",     "--no-sandbox",
                                               "--disable-gpu",  "--remote-debugging-pipe",
                                               "--no-first-run", "--no-default-browser-check"};

core::Error io_error(const std::string& what) {
  return core::make_error(core::ErrorCode::io_error, what + ": " + std::strerror(errno));
}

/// Milliseconds left until `deadline`, never negative (poll() treats negative as "forever").
int left_ms(std::chrono::steady_clock::time_point deadline) {
  const auto left = std::chrono::ceil<milliseconds>(deadline - std::chrono::steady_clock::now());
  return static_cast<int>(std::max<milliseconds::rep>(0, left.count()));
}

void close_fd(int& fd) {
  ::close(std::exchange(fd, -1));  // EBADF for -1 is harmless
}

/// RFC 4648 base64 as CDP sends binary data (screenshots); nullopt on a character outside it.
std::optional<std::string> base64_decode(const std::string& text) {
  static constexpr std::string_view kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned bits = 0;
  int count = 0;
  for (const char c : std::string_view(text).substr(0, text.find('='))) {
    const auto v = kAlphabet.find(c);
    if (v == std::string_view::npos) {
      return std::nullopt;
    }
    bits = (bits << 6) | static_cast<unsigned>(v);
    if ((count += 6) >= 8) {
      out.push_back(static_cast<char>((bits >> (count -= 8)) & 0xFFu));
    }
  }
  return out;
}

/// A Runtime.RemoteObject as one readable string (console arguments, thrown values).
std::string describe(const json& object) {
  if (object.contains("value")) {
    return object["value"].is_string() ? object["value"].get<std::string>()
                                       : object["value"].dump();
  }
  return object.value("unserializableValue", object.value("description", object.value("type", "")));
}

/// Runtime.ExceptionDetails as "Uncaught Error: message\n    at ...".
std::string describe_exception(const json& details) {
  const std::string text = details.value("text", "exception");
  return details.contains("exception") ? text + " " + describe(details["exception"]) : text;
}

/// JavaScript truthiness, as far as the JSON value shows it.
bool truthy(const json& value) {
  return !value.is_null() && value != false && value != 0 && value != "";
}

}  // namespace

core::Result<std::unique_ptr<HeadlessBrowser>> HeadlessBrowser::launch(
    const BrowserOptions& options) {
  std::unique_ptr<HeadlessBrowser> browser(new HeadlessBrowser());
  browser->log_ = options.log.empty() ? browser->profile_.path() / "chromium.log" : options.log;
  if (auto started = browser->spawn(options); !started) {
    return started.error();
  }
  return browser;
}

core::Status HeadlessBrowser::spawn(const BrowserOptions& options) {
  int to[2] = {-1, -1};
  int from[2] = {-1, -1};
  if (::pipe2(to, O_CLOEXEC) != 0 || ::pipe2(from, O_CLOEXEC) != 0) {
    return io_error("pipe2");
  }
  // The child's ends move to fds >= 10 so that dup2 onto 3 and 4 never meets its own source
  // (dup2(3, 3) would keep O_CLOEXEC) nor overwrites the other end before it is copied.
  const int child_in = ::fcntl(to[0], F_DUPFD_CLOEXEC, 10);
  const int child_out = ::fcntl(from[1], F_DUPFD_CLOEXEC, 10);
  ::close(to[0]);
  ::close(from[1]);
  to_browser_ = to[1];
  from_browser_ = from[0];
  ::fcntl(to_browser_, F_SETFL, O_NONBLOCK);  // a full pipe must not outlast a deadline
  const char* binary = std::getenv("AMR_CHROMIUM");
  std::vector<std::string> argv = {binary != nullptr && *binary != '\0' ? binary : "chromium"};
  argv.insert(argv.end(), kFlags.begin(), kFlags.end());
  argv.push_back("--user-data-dir=" + profile_.path().string());
  argv.push_back("--window-size=" + std::to_string(options.width) + "," +
                 std::to_string(options.height));
  argv.insert(argv.end(), options.extra_args.begin(), options.extra_args.end());
  argv.emplace_back("about:blank");
  std::vector<char*> args;
  for (auto& a : argv) {
    args.push_back(a.data());
  }
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_adddup2(&fa, child_in, 3);
  posix_spawn_file_actions_adddup2(&fa, child_out, 4);
  // Its own process group, so the zygote, GPU process and renderers can be killed with it.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  const int rc = posix_spawnp(&pid_, args[0], &fa, &attr, args.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&fa);
  ::close(child_in);
  ::close(child_out);
  if (rc != 0) {
    pid_ = -1;
    return core::make_error(rc == ENOENT ? core::ErrorCode::not_found : core::ErrorCode::io_error,
                            "cannot start " + argv[0] +
                                " (install chromium or set AMR_CHROMIUM): " + std::strerror(rc));
  }
  return attach(options);
}

core::Status HeadlessBrowser::attach(const BrowserOptions& options) {
  const milliseconds timeout = options.startup_timeout;
  auto reply = command("Target.createTarget", {{"url", "about:blank"}}, timeout, false);
  if (reply) {
    const json target = {{"targetId", reply->value("targetId", "")}, {"flatten", true}};
    reply = command("Target.attachToTarget", target, timeout, false);
  }
  if (!reply) {
    return reply.error();
  }
  session_ = reply->value("sessionId", "");
  // --window-size counts the window frame (Chromium 156 leaves the page 87 px less height), so
  // the viewport is set exactly; scale factor 0 keeps Chromium's own.
  json viewport = {{"width", options.width}, {"height", options.height}};
  viewport.update({{"deviceScaleFactor", 0}, {"mobile", false}});
  for (const auto& [method, params] : {std::pair{"Page.enable", json::object()},
                                       {"Runtime.enable", json::object()},
                                       {"Log.enable", json::object()},
                                       {"Emulation.setDeviceMetricsOverride", viewport}}) {
    if (auto done = command(method, params, timeout); !done) {
      return done.error();
    }
  }
  return {};
}

HeadlessBrowser::~HeadlessBrowser() {
  if (pid_ > 0) {
    (void)write_message({{"id", next_id_++}, {"method", "Browser.close"}},
                        Clock::now() + milliseconds(500));
    close_fd(from_browser_);  // unread replies must not hold up its exit (it ignores EPIPE)
    if (!wait_exit(std::chrono::seconds(2))) {
      ::kill(-pid_, SIGKILL);
      (void)wait_exit(std::chrono::seconds(5));
    }
    // The exited leader is still an unreaped zombie, so its group id cannot have been reused:
    // sweep helpers a crash may have left behind, then reap.
    ::kill(-pid_, SIGKILL);
    ::waitpid(pid_, nullptr, WNOHANG);
  }
  close_fd(to_browser_);
  close_fd(from_browser_);
}

bool HeadlessBrowser::wait_exit(milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  siginfo_t info{};
  while (::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
         info.si_pid != pid_ && Clock::now() < deadline) {
    ::usleep(5000);
  }
  return info.si_pid == pid_;
}

core::Error HeadlessBrowser::gone(const std::string& what) const {
  return core::make_error(
      core::ErrorCode::io_error,
      "Chromium (pid " + std::to_string(pid_) + ") " + what + "; see its log " + log_.string());
}

core::Status HeadlessBrowser::write_message(const json& message, Clock::time_point deadline) {
  const std::string data = message.dump() + '\0';
  // SIGPIPE blocked while writing: a dead Chromium gives EPIPE instead of killing the test.
  sigset_t pipe_set;
  sigset_t old_set;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old_set);
  core::Status status;
  for (std::size_t done = 0; done < data.size() && status.ok();) {
    const ssize_t n = ::write(to_browser_, data.data() + done, data.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EAGAIN) {
      pollfd p{to_browser_, POLLOUT, 0};
      if (::poll(&p, 1, left_ms(deadline)) == 0) {
        status = core::make_error(core::ErrorCode::timeout, "Chromium does not read its pipe");
      }
    } else if (n < 0 && errno != EINTR) {
      status = gone(errno == EPIPE ? "exited" : "refused a write");
    }
  }
  if (!status.ok()) {
    const timespec now{};
    (void)sigtimedwait(&pipe_set, nullptr, &now);  // drop the SIGPIPE our write raised
  }
  pthread_sigmask(SIG_SETMASK, &old_set, nullptr);
  return status;
}

core::Status HeadlessBrowser::pump_until(Clock::time_point deadline,
                                         const std::function<bool()>& done) {
  while (!done()) {
    if (const auto nul = inbox_.find('\0'); nul != std::string::npos) {
      dispatch(json::parse(std::string_view(inbox_).substr(0, nul), nullptr, false));
      inbox_.erase(0, nul + 1);
      continue;
    }
    if (from_browser_ < 0) {
      return gone("exited");
    }
    pollfd p{from_browser_, POLLIN, 0};
    const int ready = ::poll(&p, 1, left_ms(deadline));  // EINTR: read() below is skipped
    if (ready == 0) {
      return core::make_error(core::ErrorCode::timeout, "timed out");
    }
    std::array<char, 65536> chunk{};
    const ssize_t n = ready < 0 ? -1 : ::read(from_browser_, chunk.data(), chunk.size());
    if (n > 0) {
      inbox_.append(chunk.data(), static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      close_fd(from_browser_);  // end of file: Chromium is gone
    }
  }
  return {};
}

void HeadlessBrowser::dispatch(const json& message) {
  if (message.is_object() && message.contains("id") && message["id"] == awaited_) {
    reply_ = message;
  }
  if (!message.is_object() || message.contains("id")) {
    return;  // not JSON, or a reply (late ones, to commands that timed out, are dropped)
  }
  const std::string method = message.value("method", "");
  json params = message.value("params", json::object());  // non-const: [] yields null if absent
  if (method == "Page.loadEventFired") {
    loaded_ = true;
  } else if (method == "Runtime.exceptionThrown") {
    errors_.push_back(describe_exception(params["exceptionDetails"]));
  } else if (method == "Runtime.consoleAPICalled" &&
             (params["type"] == "error" || params["type"] == "assert")) {
    std::string line = "console." + params["type"].get<std::string>() + ":";
    for (const auto& arg : params["args"]) {
      line += " " + describe(arg);
    }
    errors_.push_back(line);
  } else if (method == "Log.entryAdded" && params["entry"]["level"] == "error") {
    errors_.push_back("log: " + params["entry"].value("text", "") + " " +
                      params["entry"].value("url", ""));
  }
}

core::Result<json> HeadlessBrowser::command(const std::string& method, json params,
                                            milliseconds timeout, bool on_page) {
  const auto deadline = Clock::now() + timeout;
  awaited_ = next_id_++;
  reply_.reset();
  json message = {{"id", awaited_}, {"method", method}};
  message["params"] = params.is_null() ? json::object() : std::move(params);
  if (on_page) {
    message["sessionId"] = session_;
  }
  core::Status done = write_message(message, deadline);
  done = done ? pump_until(deadline, [this] { return reply_.has_value(); }) : done;
  if (!done) {
    return core::make_error(
        done.error().code,
        method + " (timeout " + std::to_string(timeout.count()) + " ms): " + done.error().message);
  }
  if (reply_->contains("error")) {
    return core::make_error(core::ErrorCode::state_error,
                            method + " failed: " + (*reply_)["error"].dump());
  }
  return reply_->value("result", json::object());
}

core::Status HeadlessBrowser::navigate(const std::string& url, milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  loaded_ = false;
  auto started = command("Page.navigate", {{"url", url}}, timeout);
  if (!started) {
    return started.error();
  }
  if (started->contains("errorText")) {
    return core::make_error(core::ErrorCode::io_error,  // e.g. net::ERR_FILE_NOT_FOUND
                            "navigate " + url + ": " + (*started)["errorText"].get<std::string>());
  }
  if (auto loaded = pump_until(deadline, [this] { return loaded_; }); !loaded) {
    return core::make_error(loaded.error().code,
                            "navigate " + url + ": no load event: " + loaded.error().message);
  }
  return {};
}

core::Result<json> HeadlessBrowser::evaluate(const std::string& expression, milliseconds timeout) {
  auto reply = command(
      "Runtime.evaluate",
      {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}}, timeout);
  if (!reply) {
    return reply.error();
  }
  if (reply->contains("exceptionDetails")) {
    return core::make_error(
        core::ErrorCode::invalid_argument,
        "`" + expression + "` threw: " + describe_exception((*reply)["exceptionDetails"]));
  }
  const json result = reply->value("result", json::object());
  return result.contains("value") ? result["value"] : result.value("unserializableValue", json());
}

core::Result<json> HeadlessBrowser::wait_for(const std::string& expression, milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  std::string last;
  for (;;) {
    auto value = evaluate(expression, milliseconds(left_ms(deadline)));
    if (value && truthy(*value)) {
      return value;
    }
    if (value || value.error().code != core::ErrorCode::timeout || last.empty()) {
      last = value ? "last value " + value->dump() : "last error: " + value.error().message;
    }  // a final evaluation cut short by the deadline says less than the one before it
    if (left_ms(deadline) == 0) {
      break;
    }
    const auto pause = std::min(deadline, Clock::now() + milliseconds(50));
    if (auto idle = pump_until(pause, [] { return false; });
        idle.error().code == core::ErrorCode::io_error) {
      return idle.error();  // no point in polling a browser that is gone
    }
  }
  return core::make_error(core::ErrorCode::timeout, "wait_for `" + expression + "`: not truthy " +
                                                        "after " + std::to_string(timeout.count()) +
                                                        " ms; " + last);
}

core::Status HeadlessBrowser::screenshot(const std::filesystem::path& png, milliseconds timeout) {
  auto shot = command("Page.captureScreenshot", {{"format", "png"}}, timeout);
  if (!shot) {
    return shot.error();
  }
  const auto bytes = base64_decode(shot->value("data", ""));
  if (!bytes || bytes->empty()) {
    return core::make_error(core::ErrorCode::parse_error, "screenshot: bad base64 from Chromium");
  }
  if (!(std::ofstream(png, std::ios::binary) << *bytes)) {
    return io_error("screenshot: cannot write " + png.string());
  }
  return {};
}

std::vector<std::string> HeadlessBrowser::console_errors() {
  (void)pump_until(Clock::now(), [] { return false; });  // only what is already in the pipe
  return errors_;
}

}  // namespace amr::test_support
