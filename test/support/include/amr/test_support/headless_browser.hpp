#pragma once
// A real headless Chromium for tests of the web UI, driven over the Chrome DevTools Protocol
// through --remote-debugging-pipe: no WebSocket and no extra library, just two pipes (Chromium
// reads NUL-terminated JSON messages on its fd 3 and writes them on its fd 4).
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "amr/core/result.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::test_support {

struct BrowserOptions {
  /// The page's viewport in CSS pixels (also passed as --window-size), so screenshots match.
  int width = 1400;
  int height = 900;
  /// Chromium's stdout + stderr; empty puts it in the profile directory (deleted on close).
  std::filesystem::path log;
  /// Appended after the standard flags, e.g. "--force-device-scale-factor=2".
  std::vector<std::string> extra_args;
  /// For spawning Chromium and attaching to its page, the slowest step on a loaded CI host.
  std::chrono::milliseconds startup_timeout{30000};
};

/// One Chromium process with one page attached (flat session). Every call that waits takes a
/// timeout, so a hung or dead browser fails a test instead of stalling it. Errors: timeout when
/// a deadline passes, io_error naming the log once Chromium is gone (or a navigation fails),
/// invalid_argument for an exception thrown by evaluated code, state_error for a CDP error
/// reply. Not thread-safe.
class HeadlessBrowser {
 public:
  /// Spawns $AMR_CHROMIUM if set, else `chromium` from PATH; opens a page, enables the Page,
  /// Runtime and Log domains on it and sets its viewport to width x height. A binary that
  /// cannot be found is a not_found error, so tests can skip on hosts without Chromium.
  static core::Result<std::unique_ptr<HeadlessBrowser>> launch(const BrowserOptions& options = {});

  /// Browser.close, then SIGKILL to Chromium's process group if it is not gone within 2 s;
  /// reaps it and removes the temporary profile.
  ~HeadlessBrowser();
  HeadlessBrowser(const HeadlessBrowser&) = delete;
  HeadlessBrowser& operator=(const HeadlessBrowser&) = delete;

  /// The browser process (also its process group), so tests can check it is gone.
  pid_t pid() const { return pid_; }
  const std::filesystem::path& log() const { return log_; }

  /// Loads `url` and waits for its load event; a network error (e.g. missing file) is an error.
  /// Same-document navigations (only the #fragment changes) fire no load event: use wait_for.
  core::Status navigate(const std::string& url,
                        std::chrono::milliseconds timeout = std::chrono::seconds(10));
  /// Runtime.evaluate with returnByValue and awaitPromise: the JSON value of `expression`
  /// (null for undefined; NaN, Infinity, -0 and BigInts as their JavaScript text). A thrown
  /// exception or rejected promise is an error carrying its description.
  core::Result<nlohmann::json> evaluate(
      const std::string& expression, std::chrono::milliseconds timeout = std::chrono::seconds(5));
  /// Re-evaluates `expression` every 50 ms until its value is truthy and returns that value; on
  /// timeout the error names the expression and its last value or exception. Truthiness is
  /// judged on the JSON value (false, 0, "", null are falsy), so NaN counts as true here.
  core::Result<nlohmann::json> wait_for(
      const std::string& expression, std::chrono::milliseconds timeout = std::chrono::seconds(5));
  /// Page.captureScreenshot of the viewport as PNG into `png`.
  core::Status screenshot(const std::filesystem::path& png,
                          std::chrono::milliseconds timeout = std::chrono::seconds(10));
  /// Uncaught exceptions (with their stack), console.error/console.assert calls and error log
  /// entries (e.g. a failed resource load) seen so far, oldest first. Not const: it first reads
  /// the events already waiting in the pipe, so an error from a timer that just fired counts.
  std::vector<std::string> console_errors();

  /// Any CDP command, for what the helpers above do not cover (input events, emulation, ...):
  /// its "result" object. `on_page` sends it to the page session, else to the browser.
  core::Result<nlohmann::json> command(const std::string& method, nlohmann::json params,
                                       std::chrono::milliseconds timeout, bool on_page = true);

 private:
  using Clock = std::chrono::steady_clock;

  HeadlessBrowser() = default;
  core::Status spawn(const BrowserOptions& options);  ///< and attach()
  core::Status attach(const BrowserOptions& options);
  core::Status write_message(const nlohmann::json& message, Clock::time_point deadline);
  /// Reads and dispatches messages until `done()` holds after one: a timeout error if it does
  /// not by `deadline`, an io_error naming the log once Chromium has closed its pipe.
  core::Status pump_until(Clock::time_point deadline, const std::function<bool()>& done);
  /// The reply to the awaited command into reply_; events into loaded_ and errors_.
  void dispatch(const nlohmann::json& message);
  core::Error gone(const std::string& what) const;  ///< io_error naming pid and log
  /// Whether Chromium exited within `timeout`, leaving it unreaped (its pid stays reserved).
  bool wait_exit(std::chrono::milliseconds timeout);

  TempDir profile_;
  std::filesystem::path log_;
  pid_t pid_ = -1;
  int to_browser_ = -1;
  int from_browser_ = -1;
  std::string inbox_;  ///< bytes read but not yet dispatched
  long next_id_ = 1;
  long awaited_ = 0;  ///< id of the command whose reply command() waits for
  std::optional<nlohmann::json> reply_;
  std::string session_;
  bool loaded_ = false;
  std::vector<std::string> errors_;
};

}  // namespace amr::test_support
