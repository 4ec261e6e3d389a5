// amr ctl status | release REGION | reload: talks to a running amr-traffic-server.
#include <iostream>

#include "amr/traffic/control_channel.hpp"
#include "amr/traffic/traffic_config.hpp"
#include "args.hpp"
#include "command_registry.hpp"

namespace {

constexpr const char* kUsage =
    "usage: amr ctl [--config traffic.yaml | --socket PATH] status | release REGION | reload\n"
    "  status          robots (pose, alive / LOST), regions (holder, queue), mask versions\n"
    "  release REGION  operator release: frees the region whoever holds it (lost robots too)\n"
    "  reload          re-read map, masks and regions; republish what changed\n"
    "  --config FILE   the server's traffic.yaml: talk to its control_socket\n"
    "  --socket PATH   the control socket itself (default: $XDG_RUNTIME_DIR or /tmp\n"
    "                  amr-traffic-server.sock)\n";

int run_ctl(std::span<const std::string> argv) {
  const amr::tools::Args args(argv, {"socket", "config"}, {});
  const auto& words = args.positional();
  if (words.empty()) {
    throw amr::tools::UsageError("expected status, release REGION or reload");
  }
  std::string request = words[0];
  if (request == "release") {
    if (words.size() != 2) {
      throw amr::tools::UsageError("release: expected one REGION");
    }
    request += " " + words[1];
  } else if ((request != "status" && request != "reload") || words.size() != 1) {
    throw amr::tools::UsageError("unknown request \"" + request + "\"");
  }
  const std::string socket = args.get_or("socket", amr::traffic::default_control_socket().string());
  auto reply = amr::traffic::control_request(socket, request, std::chrono::milliseconds(3000));
  if (!reply) {
    std::cerr << "amr ctl: " << reply.error().message << "\n";
    return 1;
  }
  std::cout << *reply;
  return reply->rfind("ok", 0) == 0 ? 0 : 1;
}

}  // namespace

AMR_REGISTER_COMMAND(ctl, "operate a running traffic server (status, release, reload)", kUsage,
                     run_ctl);
