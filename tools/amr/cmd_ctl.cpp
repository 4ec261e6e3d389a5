// amr ctl status | release REGION | reload: talks to a running amr-traffic-server over its
// control socket. amr ctl goto ROBOT X Y YAW | robots ROBOT...: talks to amrd over DDS.
#include <cmath>
#include <iostream>

#include "amr/config/comm_config.hpp"
#include "amr/config/config_error.hpp"
#include "amr/traffic/control_channel.hpp"
#include "amr/traffic/traffic_config.hpp"
#include "args.hpp"
#include "command_registry.hpp"
#include "ctl/robot_ctl.hpp"

namespace {

constexpr const char* kUsage =
    "usage: amr ctl [--config traffic.yaml | --socket PATH] status | release REGION | reload\n"
    "       amr ctl [--config traffic.yaml] [--domain N] [--profile local|network]\n"
    "               [--timeout-s S] goto ROBOT X Y YAW | robots ROBOT...\n"
    "  status          robots (pose, alive / LOST), regions (holder, queue), mask versions\n"
    "  release REGION  operator release: frees the region whoever holds it (lost robots too)\n"
    "  reload          re-read map, masks and regions; republish what changed\n"
    "  goto ROBOT X Y YAW  a goal [m, m, rad] (map frame) for amrd on /ROBOT/goal; waits for\n"
    "                  the robot's answer in /ROBOT/status (accepted, or rejected: why)\n"
    "  robots ROBOT... each robot's newest /ROBOT/status: state, pose, plan step,\n"
    "                  waiting-for-region, safety, faults, last goal\n"
    "  --config FILE   the server's traffic.yaml: its control_socket and its comm section\n"
    "                  (domain, transport) for goto / robots\n"
    "  --socket PATH   the control socket itself (default: $XDG_RUNTIME_DIR or /tmp\n"
    "                  amr-traffic-server.sock)\n"
    "  --domain N, --profile local|network  DDS domain and transport for goto / robots\n"
    "                  (override --config; default 0, local)\n"
    "  --timeout-s S   how long goto / robots wait for the robot (default 5)\n";

double finite_word(const std::string& word, const char* name) {
  char* end = nullptr;
  const double v = std::strtod(word.c_str(), &end);
  if (word.empty() || end != word.c_str() + word.size() || !std::isfinite(v)) {
    throw amr::tools::UsageError(std::string("goto: ") + name +
                                 ": expected a finite number, got \"" + word + "\"");
  }
  return v;
}

int run_ctl(std::span<const std::string> argv) {
  const amr::tools::Args args(argv, {"socket", "config", "domain", "profile", "timeout-s"}, {});
  const auto& words = args.positional();
  if (words.empty()) {
    throw amr::tools::UsageError("expected status, release REGION, reload, goto or robots");
  }
  std::optional<amr::traffic::TrafficConfig> traffic;
  if (const auto file = args.get("config")) {
    try {
      traffic = amr::traffic::load_traffic_config(*file);
    } catch (const amr::config::ConfigError& e) {
      std::cerr << "amr ctl: " << e.what() << "\n";
      return 1;
    }
  }
  std::string request = words[0];
  if (request == "goto" || request == "robots") {
    amr::config::CommConfig comm = traffic ? traffic->comm : amr::config::CommConfig{};
    const long long domain = args.integer_or("domain", comm.domain_id);
    if (!amr::config::valid_domain_id(domain)) {
      throw amr::tools::UsageError(std::string("--domain: expected ") +
                                   amr::config::kDomainIdRange);
    }
    comm.domain_id = static_cast<int>(domain);
    comm.transport = args.get_or("profile", comm.transport);
    if (comm.transport != "local" && comm.transport != "network") {
      throw amr::tools::UsageError("--profile: expected local or network");
    }
    const double timeout_s = args.number_or("timeout-s", 5.0);
    if (!(timeout_s > 0.0 && timeout_s < 3600.0)) {
      throw amr::tools::UsageError("--timeout-s: expected a number in (0, 3600)");
    }
    const auto timeout = std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000.0));
    if (request == "goto") {
      if (words.size() != 5) {
        throw amr::tools::UsageError("goto: expected ROBOT X Y YAW");
      }
      const amr::core::Pose2 goal{finite_word(words[2], "X"), finite_word(words[3], "Y"),
                                  finite_word(words[4], "YAW")};
      return amr::tools::ctl_goto(comm, words[1], goal, timeout);
    }
    if (words.size() < 2) {
      throw amr::tools::UsageError("robots: expected one or more ROBOT ids");
    }
    return amr::tools::ctl_robots(comm, {words.begin() + 1, words.end()}, timeout);
  }
  if (request == "release") {
    if (words.size() != 2) {
      throw amr::tools::UsageError("release: expected one REGION");
    }
    request += " " + words[1];
  } else if ((request != "status" && request != "reload") || words.size() != 1) {
    throw amr::tools::UsageError("unknown request \"" + request + "\"");
  }
  std::string socket = amr::traffic::default_control_socket().string();
  if (traffic && !traffic->control_socket.empty()) {
    socket = traffic->control_socket.string();
  }
  socket = args.get_or("socket", socket);
  auto reply = amr::traffic::control_request(socket, request, std::chrono::milliseconds(3000));
  if (!reply) {
    std::cerr << "amr ctl: " << reply.error().message << "\n";
    return 1;
  }
  std::cout << *reply;
  return reply->rfind("ok", 0) == 0 ? 0 : 1;
}

}  // namespace

AMR_REGISTER_COMMAND(ctl, "operate a running traffic server and robots (status, goto, robots)",
                     kUsage, run_ctl);
