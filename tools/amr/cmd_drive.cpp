// `amr drive`: the robot's real control loop (DriveController in a PeriodicLoop thread) on a
// SocketCAN interface, fed twist / e-stop / recovery commands from stdin or a script, printing
// every supervisor and wheel-module transition and the loop's timing.
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "amr/config/robot_config.hpp"
#include "amr/control/control_event_log.hpp"
#include "amr/control/drive_controller.hpp"
#include "amr/control/periodic_loop.hpp"
#include "amr/firmware_if/wheel_module_driver.hpp"
#include "amr/hal/socket_can_bus.hpp"
#include "args.hpp"
#include "command_registry.hpp"

namespace {

using namespace amr;

constexpr const char* kUsage =
    "usage: amr drive --iface IF [--script FILE] [--config robot.yaml] [--nodes L,R]\n"
    "                 [--rate HZ] [--cmd-rate HZ] [--cmd-timeout-s S] [--seconds S]\n"
    "                 [--heartbeat-ms MS] [--consumer-ms MS] [--sdo-timeout-s S]\n"
    "                 [--tpdo-deadline-ms MS] [--tpdo-miss-limit N] [--rt-priority P]\n"
    "                 [--cpu N] [--no-mlock]\n"
    "\n"
    "Boots the two wheel modules (left, right) on SocketCAN interface IF and runs the robot's\n"
    "real control loop: DriveController (CiA 402 driver, odometry, limits, safety supervisor)\n"
    "in a fixed-rate PeriodicLoop thread. Commands come from stdin, or from FILE (checked\n"
    "whole before the bus is opened), one per line, '#' starts a comment:\n"
    "  twist V W            stream the velocity command V [m/s], W [rad/s] at --cmd-rate,\n"
    "                       as the planner does (twist 0 0 holds the robot, fresh)\n"
    "  silence              stop streaming: the command goes stale after cmd_timeout\n"
    "  estop on|off         the emergency-stop input\n"
    "  recover              request recovery from the fault state (never automatic)\n"
    "  wait S               pause S seconds before the next command\n"
    "  until STATE [S]      pause until the supervisor enters STATE (booting, ready, driving,\n"
    "                       stopping, fault), at most S seconds (10); exit 1 on timeout\n"
    "  status               print state, odometry and commanded twist\n"
    "  stats                print the loop's timing statistics\n"
    "  quit                 end (so do the end of the input, --seconds S and SIGINT/SIGTERM)\n"
    "Output, one line per event (t: seconds since start, CLOCK_MONOTONIC; wall: CLOCK_REALTIME,\n"
    "the clock of candump's timestamps):\n"
    "  t=T wall=W cycle=N state A -> B reason=\"R\" mode=M x=X v=V\n"
    "  t=T wall=W cycle=N module node=K 402=\"S\" lost=0|1 fault=\"F\" v=VEL\n"
    "  t=T wall=W input LINE\n"
    "  stats cycles=N overruns=N period_us p50=.. p99=.. max=.. wake_us ... exec_us ...\n"
    "Defaults come from --config (robot.yaml: can, wheels, control) or the built-in ones;\n"
    "flags override them. --tpdo-deadline-ms defaults to 40 % of the period; a module whose\n"
    "TPDOs miss it --tpdo-miss-limit cycles in a row (control.tpdo_miss_limit) stops the robot.\n"
    "--rt-priority 0\n"
    "runs SCHED_OTHER; --no-mlock skips mlockall (sanitizer builds reserve terabytes).\n"
    "Exit status: 0, 1 when the modules do not boot or an `until` times out, 2 on bad usage.\n";

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

/// One input command, parsed.
struct Step {
  enum class Kind { twist, silence, estop, recover, wait, until, status, stats, quit };
  Kind kind = Kind::quit;
  double v = 0.0;
  double w = 0.0;
  bool on = false;
  double seconds = 0.0;  ///< wait: the pause; until: the timeout
  control::SafetyState state = control::SafetyState::ready;
  std::string text;  ///< the line, trimmed
};

std::optional<double> finite_number(const std::string& word) {
  char* end = nullptr;
  const double v = std::strtod(word.c_str(), &end);
  if (word.empty() || end != word.c_str() + word.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

std::optional<control::SafetyState> state_named(const std::string& word) {
  using control::SafetyState;
  for (SafetyState s : {SafetyState::booting, SafetyState::ready, SafetyState::driving,
                        SafetyState::stopping, SafetyState::fault}) {
    if (word == control::to_string(s)) {
      return s;
    }
  }
  return std::nullopt;
}

/// Parses one line; nullopt with `error` set on a mistake, nullopt with `error` empty for a
/// blank or comment line.
std::optional<Step> parse_step(const std::string& raw, std::string& error) {
  error.clear();
  const std::string line = raw.substr(0, raw.find('#'));
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) {
    words.push_back(w);
  }
  if (words.empty()) {
    return std::nullopt;
  }
  Step s;
  for (const auto& w : words) {
    s.text += (s.text.empty() ? "" : " ") + w;
  }
  const std::string& verb = words[0];
  const std::size_t args = words.size() - 1;
  auto fail = [&](const std::string& expected) {
    error = "\"" + s.text + "\": expected " + expected;
    return std::nullopt;
  };
  if (verb == "twist") {
    s.kind = Step::Kind::twist;
    const auto v = args == 2 ? finite_number(words[1]) : std::nullopt;
    const auto w = args == 2 ? finite_number(words[2]) : std::nullopt;
    if (!v || !w) {
      return fail("twist V W with V [m/s] and W [rad/s] finite numbers");
    }
    s.v = *v;
    s.w = *w;
  } else if (verb == "estop") {
    s.kind = Step::Kind::estop;
    if (args != 1 || (words[1] != "on" && words[1] != "off")) {
      return fail("estop on or estop off");
    }
    s.on = words[1] == "on";
  } else if (verb == "wait") {
    s.kind = Step::Kind::wait;
    const auto t = args == 1 ? finite_number(words[1]) : std::nullopt;
    if (!t || *t < 0.0) {
      return fail("wait S with S >= 0 seconds");
    }
    s.seconds = *t;
  } else if (verb == "until") {
    s.kind = Step::Kind::until;
    const auto st = args >= 1 && args <= 2 ? state_named(words[1]) : std::nullopt;
    const auto t = args == 2 ? finite_number(words[2]) : std::optional<double>(10.0);
    if (!st || !t || *t <= 0.0) {
      return fail(
          "until STATE [S] with STATE one of booting, ready, driving, stopping, fault and "
          "S > 0 seconds");
    }
    s.state = *st;
    s.seconds = *t;
  } else {
    const std::pair<const char*, Step::Kind> bare[] = {{"silence", Step::Kind::silence},
                                                       {"recover", Step::Kind::recover},
                                                       {"status", Step::Kind::status},
                                                       {"stats", Step::Kind::stats},
                                                       {"quit", Step::Kind::quit}};
    bool known = false;
    for (const auto& [name, kind] : bare) {
      if (verb == name) {
        known = true;
        s.kind = kind;
      }
    }
    if (!known) {
      return fail(
          "one of twist, silence, estop, recover, wait, until, status, stats, quit (amr help "
          "drive)");
    }
    if (args != 0) {
      return fail(verb + " without arguments");
    }
  }
  return s;
}

/// Reads lines from stdin without blocking the caller for more than `timeout_ms`.
class StdinLines {
 public:
  /// Waits up to `timeout_ms` for input; appends complete lines. False once at end of input.
  bool poll(int timeout_ms, std::vector<std::string>& lines) {
    if (eof_) {
      return false;
    }
    pollfd pfd{STDIN_FILENO, POLLIN, 0};
    if (::poll(&pfd, 1, timeout_ms) <= 0) {
      return true;
    }
    char buf[512];
    const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
    if (n <= 0) {
      eof_ = true;
      if (!pending_.empty()) {
        lines.push_back(pending_);
      }
      return false;
    }
    pending_.append(buf, static_cast<std::size_t>(n));
    for (auto nl = pending_.find('\n'); nl != std::string::npos; nl = pending_.find('\n')) {
      lines.push_back(pending_.substr(0, nl));
      pending_.erase(0, nl + 1);
    }
    return true;
  }

 private:
  std::string pending_;
  bool eof_ = false;
};

/// Monotonic -> realtime, so lines can be matched with candump's timestamps.
class WallClock {
 public:
  explicit WallClock(const core::Clock& clock) {
    timespec rt{};
    clock_gettime(CLOCK_REALTIME, &rt);
    const auto mono = clock.now();
    offset_s_ = static_cast<double>(rt.tv_sec) + static_cast<double>(rt.tv_nsec) * 1e-9 -
                core::to_seconds(mono);
  }
  double wall(core::Nanoseconds mono) const { return core::to_seconds(mono) + offset_s_; }

 private:
  double offset_s_ = 0.0;
};

void print_summary(const char* name, const control::DurationSummary& s) {
  std::printf(" %s p50=%.1f p99=%.1f max=%.1f mean=%.1f", name, s.p50_us, s.p99_us, s.max_us,
              s.mean_us);
}

void print_stats(const control::LoopTimingStats& s) {
  std::printf("stats cycles=%llu overruns=%llu", static_cast<unsigned long long>(s.cycles),
              static_cast<unsigned long long>(s.overruns));
  print_summary("period_us", s.period);
  print_summary("wake_us", s.wake_latency);
  print_summary("exec_us", s.execution);
}

struct Settings {
  config::WheelsConfig wheels;
  config::ControlConfig control;
  firmware_if::DriverConfig driver;
  double cmd_rate_hz = 10.0;
  double seconds = 0.0;
};

Settings settings_from(const tools::Args& args) {
  Settings s;
  config::CanConfig can;
  if (const auto file = args.get("config")) {
    const config::RobotConfig robot = config::load_robot_config(*file);
    can = robot.can;
    s.wheels = robot.wheels;
    s.control = robot.control;
  }
  const auto nodes =
      args.list_or("nodes", {std::to_string(can.left_node_id), std::to_string(can.right_node_id)});
  if (nodes.size() != 2) {
    throw tools::UsageError("--nodes: expected two node ids, left and right (e.g. 1,2)");
  }
  std::uint8_t ids[2] = {0, 0};
  for (std::size_t i = 0; i < 2; ++i) {
    const auto v = finite_number(nodes[i]);
    if (!v || *v < 1 || *v > 127 || *v != std::floor(*v)) {
      throw tools::UsageError("--nodes: expected node ids 1..127, got \"" + nodes[i] + "\"");
    }
    ids[i] = static_cast<std::uint8_t>(*v);
  }
  if (ids[0] == ids[1]) {
    throw tools::UsageError("--nodes: left and right must differ");
  }
  can.left_node_id = ids[0];
  can.right_node_id = ids[1];
  can.heartbeat_producer_ms =
      static_cast<std::uint16_t>(args.integer_or("heartbeat-ms", can.heartbeat_producer_ms));
  can.heartbeat_consumer_ms =
      static_cast<std::uint16_t>(args.integer_or("consumer-ms", can.heartbeat_consumer_ms));
  can.sdo_timeout_s = args.number_or("sdo-timeout-s", can.sdo_timeout_s);
  s.driver = firmware_if::DriverConfig::from_config(can);

  s.control.rate_hz = args.number_or("rate", s.control.rate_hz);
  if (!(s.control.rate_hz >= 1.0 && s.control.rate_hz <= 1000.0)) {
    throw tools::UsageError("--rate: expected 1..1000 Hz");
  }
  s.control.cmd_timeout_s = args.number_or("cmd-timeout-s", s.control.cmd_timeout_s);
  if (!(s.control.cmd_timeout_s > 0.0)) {
    throw tools::UsageError("--cmd-timeout-s: expected a number > 0");
  }
  s.control.rt_priority = static_cast<int>(args.integer_or("rt-priority", s.control.rt_priority));
  if (s.control.rt_priority < 0 || s.control.rt_priority > 99) {
    throw tools::UsageError("--rt-priority: expected 0..99 (0 = SCHED_OTHER)");
  }
  s.control.cpu_affinity = static_cast<int>(args.integer_or("cpu", s.control.cpu_affinity));
  s.control.tpdo_miss_limit =
      static_cast<int>(args.integer_or("tpdo-miss-limit", s.control.tpdo_miss_limit));
  if (s.control.tpdo_miss_limit < 1 || s.control.tpdo_miss_limit > 1000) {
    throw tools::UsageError("--tpdo-miss-limit: expected 1..1000 cycles");
  }
  if (args.flag("no-mlock")) {
    s.control.lock_memory = false;
  }
  const double deadline_ms = args.number_or("tpdo-deadline-ms", 400.0 / s.control.rate_hz);
  if (!(deadline_ms > 0.0 && deadline_ms < 1000.0 / s.control.rate_hz)) {
    throw tools::UsageError("--tpdo-deadline-ms: expected a number in (0, period)");
  }
  s.driver.tpdo_deadline = core::from_seconds(deadline_ms * 1e-3);
  s.cmd_rate_hz = args.number_or("cmd-rate", s.cmd_rate_hz);
  if (!(s.cmd_rate_hz >= 1.0 && s.cmd_rate_hz <= 1000.0)) {
    throw tools::UsageError("--cmd-rate: expected 1..1000 Hz");
  }
  s.seconds = args.number_or("seconds", 0.0);
  if (s.seconds < 0.0) {
    throw tools::UsageError("--seconds: expected a number >= 0 (0 = until the input ends)");
  }
  return s;
}

std::vector<Step> read_script(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw tools::UsageError("--script: cannot open \"" + path + "\"");
  }
  std::vector<Step> steps;
  std::string line, error;
  for (int n = 1; std::getline(in, line); ++n) {
    if (auto step = parse_step(line, error)) {
      steps.push_back(std::move(*step));
    } else if (!error.empty()) {
      throw tools::UsageError(path + ":" + std::to_string(n) + ": " + error);
    }
  }
  return steps;
}

int run_drive(std::span<const std::string> argv) {
  const tools::Args args(argv,
                         {"iface", "script", "config", "nodes", "rate", "cmd-rate", "cmd-timeout-s",
                          "seconds", "heartbeat-ms", "consumer-ms", "sdo-timeout-s",
                          "tpdo-deadline-ms", "tpdo-miss-limit", "rt-priority", "cpu"},
                         {"no-mlock"});
  if (!args.positional().empty()) {
    throw tools::UsageError("unexpected argument \"" + args.positional()[0] + "\"");
  }
  const std::string iface = args.required("iface");
  const Settings settings = settings_from(args);
  std::optional<std::vector<Step>> script;
  if (const auto path = args.get("script")) {
    script = read_script(*path);
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  auto bus = hal::SocketCanBus::open(iface);
  if (!bus.ok()) {
    std::cerr << "amr drive: " << bus.error().message << "\n";
    return 1;
  }
  core::SteadyClock clock;
  const WallClock wall(clock);
  const auto t0 = clock.now();
  auto stamp = [&](core::Nanoseconds t) {
    std::printf("t=%.6f wall=%.6f ", core::to_seconds(t - t0), wall.wall(t));
  };

  firmware_if::WheelModuleDriver driver(**bus, clock, settings.driver);
  if (auto st = driver.boot(); !st.ok()) {
    std::cerr << "amr drive: boot failed: " << st.error().message << "\n";
    return 1;
  }
  std::printf(
      "booted 2 modules (nodes %u, %u) on %s in %.3f s; loop %.1f Hz, TPDO deadline %.1f ms, "
      "miss limit %d, cmd_timeout %.2f s\n",
      settings.driver.nodes[0], settings.driver.nodes[1], iface.c_str(),
      core::to_seconds(clock.now() - t0), settings.control.rate_hz,
      core::to_seconds(settings.driver.tpdo_deadline) * 1e3, settings.control.tpdo_miss_limit,
      settings.control.cmd_timeout_s);
  std::fflush(stdout);

  control::DriveController controller(driver, settings.wheels, settings.control);
  control::ControlEventLog events;
  control::PeriodicLoop::Options options;
  options.name = "control";
  options.rate_hz = settings.control.rate_hz;
  options.realtime = {settings.control.rt_priority, settings.control.cpu_affinity,
                      settings.control.lock_memory};
  options.publish_every = std::max(1, static_cast<int>(settings.control.rate_hz / 10.0));
  // The control thread: one cycle, then the change log (both allocation- and lock-free).
  control::PeriodicLoop loop(options, [&](core::Nanoseconds now) {
    controller.cycle(now);
    events.observe(controller.outputs(), driver);
  });
  loop.start();
  if (!loop.realtime_refused().empty()) {
    std::fprintf(stderr, "amr drive: %s\n", loop.realtime_refused().c_str());
  }

  control::SafetyState state = control::SafetyState::booting;
  auto drain = [&](std::optional<control::SafetyState> watch) {
    bool entered = false;
    control::ControlEvent e;
    while (events.pop(e)) {
      stamp(e.stamp);
      if (e.kind == control::ControlEvent::Kind::supervisor) {
        const auto from = control::to_string(e.from);
        const auto to = control::to_string(e.to);
        const auto reason = control::to_string(e.reason);
        const auto mode = control::to_string(e.mode);
        std::printf("cycle=%llu state %.*s -> %.*s reason=\"%.*s\" mode=%.*s x=%.4f v=%.4f\n",
                    static_cast<unsigned long long>(e.cycle), static_cast<int>(from.size()),
                    from.data(), static_cast<int>(to.size()), to.data(),
                    static_cast<int>(reason.size()), reason.data(), static_cast<int>(mode.size()),
                    mode.data(), e.x_m, e.v_m_s);
        state = e.to;
        entered = entered || (watch && e.to == *watch);
      } else {
        const auto st = firmware_if::cia402::to_string(e.state);
        const std::string_view fault =
            e.fault == firmware_if::ModuleFault::none ? "none" : e.fault_name;
        std::printf("cycle=%llu module node=%u 402=\"%.*s\" lost=%d fault=\"%.*s\" v=%d\n",
                    static_cast<unsigned long long>(e.cycle), e.node, static_cast<int>(st.size()),
                    st.data(), e.lost ? 1 : 0, static_cast<int>(fault.size()), fault.data(),
                    e.velocity);
      }
    }
    std::fflush(stdout);
    return entered;
  };

  StdinLines stdin_lines;
  std::vector<std::string> pending_lines;
  std::size_t script_next = 0;
  int stdin_line_no = 0;
  bool input_open = true;
  core::Twist2 twist{};
  bool streaming = false;
  const auto cmd_period = core::from_seconds(1.0 / settings.cmd_rate_hz);
  core::Nanoseconds next_cmd{0};
  std::optional<Step> waiting;  // a wait / until in progress
  core::Nanoseconds wait_until{0};
  int rc = 0;

  auto execute = [&](const Step& s, core::Nanoseconds now) {
    stamp(now);
    std::printf("input %s\n", s.text.c_str());
    std::fflush(stdout);
    switch (s.kind) {
      case Step::Kind::twist:
        twist = {s.v, s.w};
        streaming = true;
        next_cmd = now;
        break;
      case Step::Kind::silence:
        streaming = false;
        break;
      case Step::Kind::estop:
        controller.set_estop(s.on);
        break;
      case Step::Kind::recover:
        controller.request_recovery();
        break;
      case Step::Kind::wait:
      case Step::Kind::until:
        waiting = s;
        wait_until = now + core::from_seconds(s.seconds);
        if (s.kind == Step::Kind::until && state == s.state) {
          waiting.reset();
        }
        break;
      case Step::Kind::status: {
        const auto out = controller.outputs();
        const auto st = control::to_string(out.state);
        const auto reason = control::to_string(out.reason);
        const auto bus_status = firmware_if::to_string(out.bus);
        stamp(now);
        std::printf(
            "status state=%.*s reason=\"%.*s\" bus=%.*s x=%.4f y=%.4f yaw=%.4f v=%.4f w=%.4f "
            "cmd_v=%.4f cmd_w=%.4f cycles=%llu\n",
            static_cast<int>(st.size()), st.data(), static_cast<int>(reason.size()), reason.data(),
            static_cast<int>(bus_status.size()), bus_status.data(), out.odometry.pose.x,
            out.odometry.pose.y, out.odometry.pose.yaw, out.odometry.velocity.v,
            out.odometry.velocity.w, out.commanded.v, out.commanded.w,
            static_cast<unsigned long long>(out.cycles));
        break;
      }
      case Step::Kind::stats:
        stamp(now);
        print_stats(loop.stats());
        std::printf("\n");
        break;
      case Step::Kind::quit:
        g_stop.store(true);
        break;
    }
    std::fflush(stdout);
  };

  while (!g_stop.load()) {
    const auto now = clock.now();
    const bool entered =
        drain(waiting && waiting->kind == Step::Kind::until ? std::optional(waiting->state)
                                                            : std::nullopt);
    if (settings.seconds > 0.0 && now - t0 >= core::from_seconds(settings.seconds)) {
      break;
    }
    if (streaming && now >= next_cmd) {
      controller.command({twist, now});  // this thread is the command's single writer
      next_cmd = std::max(next_cmd + cmd_period, now);
    }
    if (waiting) {
      if (waiting->kind == Step::Kind::until && (entered || state == waiting->state)) {
        waiting.reset();
      } else if (now >= wait_until) {
        if (waiting->kind == Step::Kind::until) {
          const auto st = control::to_string(state);
          stamp(now);
          std::printf("until %s: timed out after %.1f s (state is %.*s)\n",
                      std::string(control::to_string(waiting->state)).c_str(), waiting->seconds,
                      static_cast<int>(st.size()), st.data());
          rc = 1;
          break;
        }
        waiting.reset();
      }
    }
    if (!waiting) {
      if (script) {
        if (script_next < script->size()) {
          execute((*script)[script_next++], now);
          continue;
        }
        if (settings.seconds <= 0.0) {
          break;  // the script ran to its end
        }
      } else if (!pending_lines.empty()) {
        const std::string line = pending_lines.front();
        pending_lines.erase(pending_lines.begin());
        ++stdin_line_no;
        std::string error;
        if (auto step = parse_step(line, error)) {
          execute(*step, now);
        } else if (!error.empty()) {
          std::fprintf(stderr, "amr drive: stdin line %d: %s\n", stdin_line_no, error.c_str());
        }
        continue;
      } else if (!input_open && settings.seconds <= 0.0) {
        break;  // stdin ended
      }
    }
    if (!script && input_open) {
      input_open = stdin_lines.poll(2, pending_lines);
    } else {
      clock.sleep_until(now + std::chrono::milliseconds(2));
    }
  }

  // A controlled end: hold a fresh zero command until the wheels are at rest (or latched in
  // fault), so the modules are not left to their own heartbeat-consumer reaction.
  const auto end_by = clock.now() + std::chrono::seconds(2);
  while (clock.now() < end_by) {
    controller.command({{0.0, 0.0}, clock.now()});
    drain(std::nullopt);
    const auto out = controller.outputs();
    if (out.state == control::SafetyState::fault ||
        (std::abs(out.odometry.velocity.v) < 0.01 && std::abs(out.odometry.velocity.w) < 0.02)) {
      break;
    }
    clock.sleep_until(clock.now() + std::chrono::milliseconds(10));
  }
  loop.stop();
  drain(std::nullopt);
  const auto ds = driver.stats();
  print_stats(loop.stats());
  std::printf(
      " realtime=%s dropped_events=%llu tpdo_missed=%llu bus_tx=%llu bus_rx=%llu "
      "rx_dropped=%llu\n",
      loop.realtime().fifo ? "SCHED_FIFO" : "SCHED_OTHER",
      static_cast<unsigned long long>(events.dropped()),
      static_cast<unsigned long long>(ds.tpdo_missed),
      static_cast<unsigned long long>(ds.bus.tx_frames),
      static_cast<unsigned long long>(ds.bus.rx_frames),
      static_cast<unsigned long long>(ds.bus.rx_dropped));
  std::fflush(stdout);
  return rc;
}

}  // namespace

AMR_REGISTER_COMMAND(drive, "the real control loop on SocketCAN, driven from stdin or a script",
                     kUsage, run_drive);
