// amr fleet-load: N emulated robots (a DDS participant each) against a real amr-traffic-server
// process: ticket round trip, pose relay latency, server CPU and memory, bytes each robot
// receives, time to match. docs/scale.md.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "amr/config/comm_config.hpp"
#include "args.hpp"
#include "command_registry.hpp"
#include "fleet_load/fleet_load_run.hpp"
#include "fleet_load/load_plot.hpp"

namespace {

namespace fs = std::filesystem;
using namespace amr::tools;

constexpr const char* kUsage =
    "usage: amr fleet-load --robots N[,N...] [--rate-hz 10] [--seconds 20]\n"
    "                      [--tickets-per-s 0.1] [--profile local|discovery[,...]] [--json]\n"
    "                      [--plot FILE.png] [--domain D] [--server PATH] [--discovery-tool PATH]\n"
    "                      [--relay-max-rate-hz HZ] [--relay-radius-m M]\n"
    "                      [--relay-rate-hz HZ] [--region-state-max-rate-hz HZ]\n"
    "                      [--pose-phase spread|burst] [--server-nice N] [--replies-per-robot]\n"
    "                      [--match-timeout S]\n"
    "                      [--min-available-mb MB] [--no-netns]\n"
    "\n"
    "Starts a real amr-traffic-server process and N emulated robot clients in this process,\n"
    "each its own DDS participant as a real robot's amrd is, publishing /<robot>/pose at\n"
    "--rate-hz and reserving a region every 1/--tickets-per-s seconds (per robot; held 1 s,\n"
    "then released) on generated regions. Waits until every robot sees the whole fleet on\n"
    "/multi_robot, then measures for --seconds:\n"
    "  ticket_rtt_ms    a ticket's write until its first reply (p50, p99, max)\n"
    "  relay_ms         a pose's write (its stamp) until another robot reads it from\n"
    "                   /multi_robot (p50, p99; every reader, every robot)\n"
    "  server_cpu_percent, server_rss_mb   the server's own /proc figures (100 = one core)\n"
    "  bytes_per_s_per_robot   CDR payload a robot receives (/multi_robot, /ticket_reply,\n"
    "                   /region_state), mean over robots\n"
    "  matched_s        from creating the first robot until every robot saw every other\n"
    "  lost             tickets never answered + robots a reader had no pose of in the last\n"
    "                   max(1 s, two heartbeat periods) + failed writes\n"
    "--relay-max-rate-hz, --relay-radius-m, --relay-rate-hz, --region-state-max-rate-hz set the\n"
    "server's relay_max_rate_hz, relay_radius_m, relay_rate_hz and region_state_max_rate_hz\n"
    "(docs/traffic.md) for the run. Robots stand on a 2 m grid,\n"
    "ten to a row. With --relay-radius-m R, relay_ms counts the robots within R - 0.5 m of the\n"
    "reader (those the server sends at once); the others come with the heartbeat.\n"
    "--server-nice N sets the server's nice (-20..19; traffic.yaml `nice`);\n"
    "--replies-per-robot its ticket_reply_per_robot (each reply to its robot only).\n"
    "--pose-phase spread (default): robot i writes its pose i/N of a period after robot 0, as\n"
    "independent robots' timers do; burst: all N poses at once every period (the worst case).\n"
    "Profiles: local = shared memory + 127.0.0.1, simple discovery; discovery = the same\n"
    "transports with a Fast DDS discovery server (fast-discovery-server, what `fastdds\n"
    "discovery` runs) on 127.0.0.1.\n"
    "A list of robot counts (and profiles) is a sweep: one row (JSON object) per run, and\n"
    "--plot writes each figure against N. As root the whole run re-executes itself in a\n"
    "fresh network namespace (loopback only, private /dev/shm); --no-netns runs on the host\n"
    "loopback. Prints a table, or the DESIGN.md \"Fleet load\" JSON with --json (an object for\n"
    "one run, a list for a sweep). In a sweep a run that cannot finish (the fleet does not\n"
    "match within --match-timeout, default 60 s, or MemAvailable falls below\n"
    "--min-available-mb, default 2048) is a row {\"robots\", \"profile\", \"error\"}; alone it\n"
    "is an error (exit 1).\n";

/// Runs this command again inside a fresh network namespace with only loopback up and a
/// tmpfs of its own on /dev/shm (Fast DDS's shared-memory segments stay private and go with
/// it). Returns the child's exit code, or -1 when no namespace can be made (not root).
int rerun_in_netns(std::span<const std::string> argv) {
  if (std::getenv("AMR_IN_NETNS") != nullptr || ::geteuid() != 0) {
    return -1;
  }
  const std::string ns = "amr_fl_" + std::to_string(::getpid());
  if (std::system(("ip netns add " + ns + " 2>/dev/null").c_str()) != 0) {
    return -1;
  }
  std::vector<std::string> words{
      "ip",
      "netns",
      "exec",
      ns,
      "sh",
      "-c",
      "ip link set lo up && { mount -t tmpfs -o mode=1777 amr_fleet_load_shm /dev/shm || "
      "echo 'amr fleet-load: note: shared /dev/shm' >&2; } && exec \"$0\" \"$@\"",
      fs::read_symlink("/proc/self/exe").string(),
      "fleet-load"};
  words.insert(words.end(), argv.begin(), argv.end());
  std::vector<char*> args;
  for (auto& w : words) {
    args.push_back(w.data());
  }
  args.push_back(nullptr);
  ::setenv("AMR_IN_NETNS", "1", 1);
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execvp("ip", args.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  (void)std::system(("ip netns del " + ns).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

std::string shell_quoted(const std::string& w) {
  std::string q(1, '\'');
  for (const char c : w) {
    if (c == '\'') {
      q.append("'\\''");
    } else {
      q.push_back(c);
    }
  }
  q.push_back('\'');
  return q;
}

/// One run of a sweep: this command again with one count and one profile (the other
/// options as given), its JSON object read back; a failure becomes an error row.
nlohmann::json run_in_child(std::span<const std::string> argv, int robots,
                            const std::string& profile) {
  std::string cmd = shell_quoted(fs::read_symlink("/proc/self/exe").string()) +
                    " fleet-load --json --robots " + std::to_string(robots) + " --profile " +
                    profile;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& w = argv[i];
    const std::string key = w.substr(0, w.find('='));
    if (key == "--robots" || key == "--profile" || key == "--plot") {
      i += w.find('=') == std::string::npos ? 1 : 0;  // and its value
      continue;
    }
    if (key != "--json") {
      cmd.push_back(' ');
      cmd.append(shell_quoted(w));
    }
  }
  std::FILE* pipe = ::popen((cmd + " 2>&1").c_str(), "r");
  if (pipe == nullptr) {
    return {{"robots", robots}, {"profile", profile}, {"error", "cannot start " + cmd}};
  }
  std::string out;
  char buffer[4096];
  for (std::size_t got; (got = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) {
    out.append(buffer, got);
  }
  const int status = ::pclose(pipe);
  const auto start = out.find("\n{");
  if (status == 0 && (out.rfind('{', 0) == 0 || start != std::string::npos)) {
    try {
      return nlohmann::json::parse(out.substr(out.rfind('{', 0) == 0 ? 0 : start + 1));
    } catch (const nlohmann::json::exception&) {
    }
  }
  // The child's last line says why (its own "amr fleet-load: ..." error).
  std::string why = out;
  while (!why.empty() && why.back() == '\n') {
    why.pop_back();
  }
  why = why.substr(why.rfind('\n') == std::string::npos ? 0 : why.rfind('\n') + 1);
  const std::string prefix = "amr fleet-load: ";
  if (why.rfind(prefix, 0) == 0) {
    why = why.substr(prefix.size());
  }
  std::cerr << "amr fleet-load: " << robots << " robots, " << profile << ": " << why << "\n";
  return {{"robots", robots}, {"profile", profile}, {"error", why}};
}

std::string cell(double v, int width, int precision) {
  char b[64];
  std::snprintf(b, sizeof b, "%*.*f", width, precision, v);
  return b;
}

void print_table(const nlohmann::json& runs) {
  std::cout << "robots profile    ticket_p50 ticket_p99 ticket_max relay_p50 relay_p99  cpu_%  "
               "rss_MiB  kB/s/robot matched_s lost\n";
  for (const auto& r : runs) {
    if (r.contains("error")) {
      std::printf("%6d %-10s failed: %s\n", r["robots"].get<int>(),
                  r["profile"].get<std::string>().c_str(), r["error"].get<std::string>().c_str());
      continue;
    }
    std::printf("%6d %-10s %s %s %s %s %s %s %s %s %s %4llu\n", r["robots"].get<int>(),
                r["profile"].get<std::string>().c_str(),
                cell(r["ticket_rtt_ms"]["p50"], 10, 2).c_str(),
                cell(r["ticket_rtt_ms"]["p99"], 10, 2).c_str(),
                cell(r["ticket_rtt_ms"]["max"], 10, 2).c_str(),
                cell(r["relay_ms"]["p50"], 9, 2).c_str(), cell(r["relay_ms"]["p99"], 9, 2).c_str(),
                cell(r["server_cpu_percent"], 6, 1).c_str(), cell(r["server_rss_mb"], 8, 1).c_str(),
                cell(r["bytes_per_s_per_robot"].get<double>() / 1e3, 11, 1).c_str(),
                cell(r["matched_s"], 9, 2).c_str(), r["lost"].get<unsigned long long>());
  }
  std::fflush(stdout);
}

int run_fleet_load(std::span<const std::string> argv) {
  const Args args(argv,
                  {"robots", "rate-hz", "seconds", "tickets-per-s", "profile", "plot", "domain",
                   "server", "discovery-tool", "relay-max-rate-hz", "relay-radius-m",
                   "relay-rate-hz", "region-state-max-rate-hz", "pose-phase", "server-nice",
                   "match-timeout", "min-available-mb"},
                  {"json", "no-netns", "replies-per-robot"});
  if (!args.flag("no-netns")) {
    if (const int rc = rerun_in_netns(argv); rc >= 0) {
      return rc;
    }
  }
  fleet_load::LoadOptions base;
  base.rate_hz = args.number_or("rate-hz", base.rate_hz);
  if (!(base.rate_hz > 0.0 && base.rate_hz <= 100.0)) {
    throw UsageError("--rate-hz: expected a number in (0, 100]");
  }
  base.seconds = args.number_or("seconds", base.seconds);
  if (!(base.seconds >= 1.0 && base.seconds <= 3600.0)) {
    throw UsageError("--seconds: expected 1..3600");
  }
  base.tickets_per_s = args.number_or("tickets-per-s", base.tickets_per_s);
  if (!(base.tickets_per_s >= 0.0 && base.tickets_per_s <= 0.5)) {
    throw UsageError("--tickets-per-s: expected 0..0.5 (per robot; each reserve is held 1 s)");
  }
  const long long domain = args.integer_or("domain", 0);
  if (!amr::config::valid_domain_id(domain)) {
    throw UsageError(std::string("--domain: expected ") + amr::config::kDomainIdRange);
  }
  base.domain = static_cast<int>(domain);
  base.match_timeout_s = args.number_or("match-timeout", base.match_timeout_s);
  if (!(base.match_timeout_s > 0.0 && base.match_timeout_s <= 3600.0)) {
    throw UsageError("--match-timeout: expected a number of seconds in (0, 3600]");
  }
  base.min_available_mb = args.number_or("min-available-mb", base.min_available_mb);
  if (!(base.min_available_mb >= 0.0)) {
    throw UsageError("--min-available-mb: expected a number >= 0");
  }
  const fs::path here = fs::read_symlink("/proc/self/exe").parent_path();
  base.server = args.get_or("server", (here / "amr-traffic-server").string());
  if (!fs::exists(base.server)) {
    throw UsageError("--server: " + base.server.string() + " does not exist");
  }
  base.discovery = args.get_or("discovery-tool", "/usr/bin/fast-discovery-server");
  if (args.has("relay-max-rate-hz")) {
    const double cap = args.number_or("relay-max-rate-hz", 0.0);
    if (!(cap >= 0.0 && cap <= 1000.0)) {
      throw UsageError("--relay-max-rate-hz: expected 0 (no cap) .. 1000");
    }
    base.relay_extra += "relay_max_rate_hz: " + std::to_string(cap) + "\n";
  }
  if (args.has("relay-radius-m")) {
    const double radius = args.number_or("relay-radius-m", 0.0);
    if (!(radius >= 0.0 && radius <= 10'000.0)) {
      throw UsageError("--relay-radius-m: expected 0 (off) .. 10000");
    }
    base.relay_extra += "relay_radius_m: " + std::to_string(radius) + "\n";
    base.relay_radius_m = radius;
  }
  if (args.has("relay-rate-hz")) {
    const double rate = args.number_or("relay-rate-hz", 10.0);
    if (!(rate > 0.0 && rate < 1000.0)) {
      throw UsageError("--relay-rate-hz: expected a number in (0, 1000)");
    }
    base.relay_extra += "relay_rate_hz: " + std::to_string(rate) + "\n";
    base.relay_rate_hz = rate;
  }
  if (args.has("region-state-max-rate-hz")) {
    const double cap = args.number_or("region-state-max-rate-hz", 0.0);
    if (!(cap >= 0.0 && cap <= 1000.0)) {
      throw UsageError("--region-state-max-rate-hz: expected 0 (no cap) .. 1000");
    }
    base.relay_extra += "region_state_max_rate_hz: " + std::to_string(cap) + "\n";
  }
  if (args.has("server-nice")) {
    const long long nice = args.integer_or("server-nice", 0);
    if (nice < -20 || nice > 19) {
      throw UsageError("--server-nice: expected -20..19");
    }
    base.relay_extra += "nice: " + std::to_string(nice) + "\n";
    base.server_nice = static_cast<int>(nice);
  }
  if (args.flag("replies-per-robot")) {
    base.relay_extra += "ticket_reply_per_robot: true\n";
    base.replies_per_robot = true;
  }
  base.pose_phase = args.get_or("pose-phase", base.pose_phase);
  if (base.pose_phase != "spread" && base.pose_phase != "burst") {
    throw UsageError("--pose-phase: expected spread or burst, got \"" + base.pose_phase + "\"");
  }
  std::vector<int> counts;
  for (const auto& w : args.list_or("robots", {})) {
    try {
      counts.push_back(std::stoi(w));
    } catch (const std::exception&) {
      counts.push_back(0);
    }
    if (counts.back() < 1 || counts.back() > 500) {
      throw UsageError("--robots: expected counts 1..500, got \"" + w + "\"");
    }
  }
  if (counts.empty()) {
    throw UsageError("--robots: expected N or a list N,N,...");
  }
  const auto profiles = args.list_or("profile", {"local"});
  for (const auto& p : profiles) {
    if (p != "local" && p != "discovery") {
      throw UsageError("--profile: expected local or discovery, got \"" + p + "\"");
    }
    if (p == "discovery" && !fs::exists(base.discovery)) {
      throw UsageError("--discovery-tool: " + base.discovery.string() +
                       " does not exist (Debian package fastdds-tools)");
    }
  }
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& profile : profiles) {
    for (const int n : counts) {
      fleet_load::LoadOptions o = base;
      o.robots = n;
      o.profile = profile;
      if (!args.flag("json")) {
        std::cerr << "amr fleet-load: " << n << " robots, " << profile << " ...\n";
      }
      if (counts.size() * profiles.size() == 1) {
        runs.push_back(fleet_load::run_fleet_load(o));
        continue;
      }
      // Each run of a sweep is a process of its own: Fast DDS does not hand the memory of
      // deleted participants back (RSS stayed at 15 GB after a 50-robot run), so runs in
      // one process would measure their predecessors. A run that cannot finish (no match in
      // time, memory) is a row of its own: where the design stops is a result too.
      runs.push_back(run_in_child(argv, n, profile));
    }
  }
  if (const auto plot = args.get("plot")) {
    if (auto s = fleet_load::write_sweep_plot(*plot, runs); !s) {
      std::cerr << "amr fleet-load: " << s.error().message << "\n";
      return 1;
    }
  }
  if (args.flag("json")) {
    std::cout << (runs.size() == 1 ? runs[0] : runs).dump(2) << "\n";
  } else {
    print_table(runs);
  }
  return 0;
}

}  // namespace

AMR_REGISTER_COMMAND_NAMED(fleet_load, "fleet-load",
                           "N emulated robots against a traffic server: latency, CPU, bytes",
                           kUsage, run_fleet_load);
