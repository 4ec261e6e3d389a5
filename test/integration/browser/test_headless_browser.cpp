#include <gtest/gtest.h>
#include <signal.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "amr/test_support/headless_browser.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace {

using amr::test_support::BrowserOptions;
using amr::test_support::HeadlessBrowser;
using amr::test_support::TempDir;
using namespace std::chrono_literals;

// A page that finishes after its load event, the way the web UI fills in data.
constexpr const char* kLatePage = R"(<!doctype html>
<html><body><h1>static</h1>
<script>
  setTimeout(() => {
    const p = document.createElement('p');
    p.id = 'late';
    p.textContent = 'ready';
    document.body.appendChild(p);
  }, 300);
</script></body></html>)";

bool process_gone(pid_t pid) {
  return ::kill(pid, 0) == -1 && errno == ESRCH;
}

/// Processes of group `pgid` that still run. Zombies do not count: helpers orphaned by a
/// SIGKILLed browser are reparented to init, which reaps them in its own time.
int running_in_group(pid_t pgid) {
  int running = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", ec)) {
    std::ifstream in(entry.path() / "stat");
    std::string stat;
    std::getline(in, stat);
    const auto comm_end = stat.rfind(')');
    if (comm_end == std::string::npos) {
      continue;
    }
    std::istringstream fields(stat.substr(comm_end + 1));  // state ppid pgrp ...
    char state = '?';
    long ppid = 0;
    long pgrp = 0;
    fields >> state >> ppid >> pgrp;
    running += pgrp == pgid && state != 'Z' ? 1 : 0;
  }
  return running;
}

/// The group empties shortly after the browser: its helpers see their parent go.
bool group_stops(pid_t pgid) {
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (running_in_group(pgid) > 0 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(20ms);
  }
  return running_in_group(pgid) == 0;
}

class HeadlessBrowserTest : public ::testing::Test {
 protected:
  void SetUp() override {
    BrowserOptions options;
    options.width = 800;
    options.height = 600;
    options.log = dir_.path() / "chromium.log";
    auto launched = HeadlessBrowser::launch(options);
    if (!launched.ok() && launched.error().code == amr::core::ErrorCode::not_found) {
      GTEST_SKIP() << "no Chromium (package chromium, installed by scripts/setup): "
                   << launched.error().message;
    }
    ASSERT_TRUE(launched.ok()) << launched.error().message;
    browser_ = std::move(launched).value();
  }

  /// Loads `html` from a file in dir_ (file:// avoids data: URL escaping).
  void load(const std::string& html) {
    const auto page = dir_.write("page.html", html);
    const auto loaded = browser_->navigate("file://" + page.string(), 10s);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  }

  TempDir dir_;
  std::unique_ptr<HeadlessBrowser> browser_;
};

TEST_F(HeadlessBrowserTest, WaitForSeesAnElementAddedAfterTheLoadEvent) {
  ASSERT_NO_FATAL_FAILURE(load(kLatePage));
  const auto start = std::chrono::steady_clock::now();
  const auto text = browser_->wait_for("document.querySelector('#late')?.textContent", 5s);
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_EQ(*text, "ready");
  EXPECT_LT(std::chrono::steady_clock::now() - start, 2s);
  const auto title = browser_->evaluate("document.querySelector('h1').textContent", 5s);
  ASSERT_TRUE(title.ok()) << title.error().message;
  EXPECT_EQ(*title, "static");
}

TEST_F(HeadlessBrowserTest, EvaluateReturnsJsonValues) {
  ASSERT_NO_FATAL_FAILURE(load("<p>values</p>"));
  const auto value = [&](const std::string& expression) {
    auto r = browser_->evaluate(expression, 5s);
    EXPECT_TRUE(r.ok()) << expression << ": " << (r.ok() ? "" : r.error().message);
    return r.ok() ? *r : nlohmann::json("<error>");
  };
  EXPECT_EQ(value("6 * 7"), 42);
  EXPECT_DOUBLE_EQ(value("1 / 4").get<double>(), 0.25);
  EXPECT_EQ(value("'a' + 'b'"), "ab");
  EXPECT_EQ(value("true"), true);
  EXPECT_TRUE(value("null").is_null());
  EXPECT_TRUE(value("undefined").is_null());
  EXPECT_EQ(value("({n: 1, list: [1, 'two', {three: 3}]})"),
            nlohmann::json::parse(R"({"n": 1, "list": [1, "two", {"three": 3}]})"));
  EXPECT_EQ(value("new Promise(resolve => setTimeout(() => resolve('later'), 50))"), "later");
  EXPECT_EQ(value("NaN"), "NaN");
  // Messages larger than a pipe buffer, both ways.
  EXPECT_EQ(value("'" + std::string(200'000, 'a') + "'.length"), 200'000);
  EXPECT_EQ(value("'xyz'.repeat(400000)").get<std::string>().size(), 1'200'000U);
  EXPECT_EQ(value("[window.innerWidth, window.innerHeight]"), nlohmann::json::parse("[800, 600]"));
}

TEST_F(HeadlessBrowserTest, AThrownExceptionIsAnErrorWithItsMessage) {
  ASSERT_NO_FATAL_FAILURE(load("<p>throws</p>"));
  const auto thrown = browser_->evaluate("throw new Error('kaboom')", 5s);
  ASSERT_FALSE(thrown.ok());
  EXPECT_NE(thrown.error().message.find("kaboom"), std::string::npos) << thrown.error().message;
  const auto rejected = browser_->evaluate("Promise.reject(new TypeError('nope'))", 5s);
  ASSERT_FALSE(rejected.ok());
  EXPECT_NE(rejected.error().message.find("TypeError: nope"), std::string::npos)
      << rejected.error().message;
  const auto after = browser_->evaluate("1 + 1", 5s);  // the session survives both
  ASSERT_TRUE(after.ok()) << after.error().message;
  EXPECT_EQ(*after, 2);
}

TEST_F(HeadlessBrowserTest, WaitForTimesOutNamingTheExpressionAndItsLastValue) {
  ASSERT_NO_FATAL_FAILURE(load("<p>never</p>"));
  const auto start = std::chrono::steady_clock::now();
  const auto never = browser_->wait_for("document.querySelectorAll('p').length - 1", 400ms);
  const auto took = std::chrono::steady_clock::now() - start;
  ASSERT_FALSE(never.ok());
  EXPECT_EQ(never.error().code, amr::core::ErrorCode::timeout);
  EXPECT_NE(never.error().message.find("querySelectorAll('p').length - 1"), std::string::npos);
  EXPECT_NE(never.error().message.find("last value 0"), std::string::npos) << never.error().message;
  EXPECT_GE(took, 400ms);
  EXPECT_LT(took, 1500ms);
}

TEST_F(HeadlessBrowserTest, NavigatingToAMissingFileIsAnError) {
  ASSERT_NO_FATAL_FAILURE(load("<p>here</p>"));
  const auto missing = browser_->navigate("file://" + (dir_.path() / "missing.html").string(), 10s);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("ERR_FILE_NOT_FOUND"), std::string::npos)
      << missing.error().message;
}

TEST_F(HeadlessBrowserTest, ScreenshotWritesAPngOfTheWindowSize) {
  ASSERT_NO_FATAL_FAILURE(load("<body style='background:#208040'><h1>shot</h1></body>"));
  const auto png = dir_.path() / "shot.png";
  const auto shot = browser_->screenshot(png);
  ASSERT_TRUE(shot.ok()) << shot.error().message;
  std::ifstream in(png, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000U);
  EXPECT_LT(bytes.size(), 5'000'000U);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // IHDR: big-endian width and height at bytes 16..23.
  const auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    }
    return v;
  };
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(be32(16), 800U);
  EXPECT_EQ(be32(20), 600U);
}

TEST_F(HeadlessBrowserTest, ConsoleErrorsSeesUncaughtExceptionsAndConsoleError) {
  ASSERT_NO_FATAL_FAILURE(load(R"(<script>
    console.log('fine');
    console.error('bad thing', 7);
    setTimeout(() => { throw new Error('page-boom'); }, 100);
    setTimeout(() => { document.title = 'done'; }, 150);
  </script>)"));
  const auto done = browser_->wait_for("document.title === 'done'", 5s);
  ASSERT_TRUE(done.ok()) << done.error().message;
  const auto errors = browser_->console_errors();
  std::string all;
  for (const auto& e : errors) {
    all += e + "\n";
  }
  EXPECT_EQ(errors.size(), 2U) << all;
  EXPECT_NE(all.find("console.error: bad thing 7"), std::string::npos) << all;
  EXPECT_NE(all.find("Error: page-boom"), std::string::npos) << all;
  EXPECT_EQ(all.find("fine"), std::string::npos) << all;
}

TEST_F(HeadlessBrowserTest, DestructionLeavesNoChromiumBehind) {
  ASSERT_NO_FATAL_FAILURE(load("<p>bye</p>"));
  const pid_t pid = browser_->pid();
  ASSERT_GT(pid, 0);
  ASSERT_EQ(::kill(pid, 0), 0);
  const auto start = std::chrono::steady_clock::now();
  browser_.reset();
  EXPECT_LT(std::chrono::steady_clock::now() - start, 2s);  // closed, not killed after 2 s
  EXPECT_TRUE(process_gone(pid));
  EXPECT_TRUE(group_stops(pid)) << running_in_group(pid) << " helpers of group " << pid << " left";
}

TEST_F(HeadlessBrowserTest, ADeadChromiumIsAnErrorNamingTheLog) {
  ASSERT_NO_FATAL_FAILURE(load("<p>killed</p>"));
  const pid_t pid = browser_->pid();
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  const auto after = browser_->evaluate("1", 5s);
  ASSERT_FALSE(after.ok());
  EXPECT_EQ(after.error().code, amr::core::ErrorCode::io_error);
  EXPECT_NE(after.error().message.find(browser_->log().string()), std::string::npos)
      << after.error().message;
  const auto waited = browser_->wait_for("1", 5s);  // no polling a dead browser until timeout
  ASSERT_FALSE(waited.ok());
  EXPECT_EQ(waited.error().code, amr::core::ErrorCode::io_error);
  browser_.reset();
  EXPECT_TRUE(process_gone(pid));
  EXPECT_TRUE(group_stops(pid)) << running_in_group(pid) << " helpers of group " << pid << " left";
}

}  // namespace
