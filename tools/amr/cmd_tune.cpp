// amr tune: runs one scenario once per DWA parameter set of a grid and ranks the sets.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <map>
#include <thread>

#include "amr/config/config_error.hpp"
#include "amr/config/robot_config.hpp"
#include "amr/sim/scenario.hpp"
#include "args.hpp"
#include "command_registry.hpp"
#include "tune/tune_grid.hpp"
#include "tune/tune_result.hpp"

extern char** environ;

namespace amr {
namespace {

constexpr const char* kUsage =
    "usage: amr tune --scenario FILE --grid \"key=v1,v2;key2=w1,w2\" [--params dwa.yaml]\n"
    "                [--out DIR] [--jobs N] [--json]\n"
    "  Runs the scenario in lockstep (amr sim --comm inproc, deterministic) once per point of\n"
    "  the grid, every robot with that DWA set, and prints a table best first: failures\n"
    "  (unfinished plans, collisions, robots on prohibited cells or against a lane), time until\n"
    "  the last robot finished, summed path length, smallest clearance to the world, smallest\n"
    "  separation between robots.\n"
    "  --grid    DWA keys as in config/dwa.yaml (critics by bare name or critics.NAME)\n"
    "  --params  the base set the grid changes (default: the first robot's dwa: section)\n"
    "  --out     one folder per set (dwa.yaml, metrics.json, final.png, sim.log), tune.json,\n"
    "            best_dwa.yaml (default out/tune/<scenario>)\n"
    "  --jobs    simulator runs at once (default: the number of cores)\n"
    "  --json    print the ranking as JSON instead of the table\n";

/// Starts `amr sim` on one set; its output goes to DIR/sim.log.
pid_t start_run(const std::filesystem::path& scenario, const tools::tune::SetResult& r) {
  const std::string log = (r.dir / "sim.log").string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<std::string> words{
      "amr",          "sim",    "--scenario", scenario.string(), "--out",
      r.dir.string(), "--comm", "inproc",     "--params",        (r.dir / "dwa.yaml").string(),
      "--no-video",   "--quiet"};
  std::vector<char*> argv;
  for (auto& w : words) {
    argv.push_back(w.data());
  }
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

config::DwaConfig base_set(const tools::Args& args, const sim::Scenario& scenario) {
  if (const auto p = args.get("params")) {
    return config::load_dwa_file(*p);
  }
  if (!scenario.robots.empty() && !scenario.robots.front().config.empty()) {
    return config::load_robot_config(scenario.robots.front().config).dwa;
  }
  return {};
}

int run_tune(std::span<const std::string> argv) {
  const tools::Args args(argv, {"scenario", "grid", "params", "out", "jobs"}, {"json"});
  const std::filesystem::path scenario_file = args.required("scenario");
  const std::string grid = args.required("grid");
  const long long jobs_arg = args.integer_or(
      "jobs", static_cast<long long>(std::max(1U, std::thread::hardware_concurrency())));
  if (jobs_arg < 1 || jobs_arg > 64) {
    throw tools::UsageError("--jobs: expected 1..64");
  }
  sim::Scenario scenario;
  config::DwaConfig base;
  try {
    scenario = sim::load_scenario(scenario_file);
    base = base_set(args, scenario);
  } catch (const config::ConfigError& e) {
    std::cerr << "amr tune: " << e.what() << "\n";
    return 1;
  }
  // Every set is checked before the first run starts.
  const std::vector<tools::tune::ParamSet> sets = tools::tune::expand_grid(grid, base);
  const std::filesystem::path out =
      args.get_or("out", (std::filesystem::path("out") / "tune" / scenario.name).string());

  std::vector<tools::tune::SetResult> results(sets.size());
  for (std::size_t i = 0; i < sets.size(); ++i) {
    auto& r = results[i];
    r.index = i;
    r.label = sets[i].label();
    r.dir = out / ("set_" + std::to_string(i));
    std::error_code ec;
    std::filesystem::create_directories(r.dir, ec);
    std::ofstream file(r.dir / "dwa.yaml");
    file << "# amr tune set " << i << ": " << r.label << "\n" << config::to_yaml_text(sets[i].dwa);
    if (ec || !file) {
      std::cerr << "amr tune: cannot write " << (r.dir / "dwa.yaml").string() << "\n";
      return 1;
    }
  }

  const auto jobs = static_cast<std::size_t>(jobs_arg);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  std::size_t done = 0;
  while (done < sets.size()) {
    while (running.size() < jobs && next < sets.size()) {
      const pid_t pid = start_run(scenario_file, results[next]);
      if (pid < 0) {
        results[next].error = "could not start amr sim";
        results[next].failures = static_cast<int>(scenario.robots.size()) + 1;
        ++done;
      } else {
        running[pid] = next;
      }
      ++next;
    }
    if (running.empty()) {
      continue;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    const auto it = running.find(pid);
    if (it == running.end()) {
      continue;
    }
    auto& r = results[it->second];
    running.erase(it);
    ++done;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      (void)tools::tune::read_metrics(r.dir / "metrics.json", r);
    } else {
      r.error = "amr sim failed, see " + (r.dir / "sim.log").string();
    }
    if (!r.ran) {
      r.failures = static_cast<int>(scenario.robots.size()) + 1;
    }
    std::cerr << "amr tune: " << done << "/" << sets.size() << " " << r.label
              << (r.ran ? "" : " (" + r.error + ")") << "\n";
  }

  tools::tune::rank(results);
  std::ofstream(out / "tune.json") << tools::tune::to_json(results);
  const auto& best = results.front();
  if (best.ran) {
    std::ofstream(out / "best_dwa.yaml")
        << "# amr tune best set for " << scenario.name << ": " << best.label << "\n"
        << config::to_yaml_text(sets[best.index].dwa);
  }
  std::cout << (args.flag("json") ? tools::tune::to_json(results) : tools::tune::table(results));
  return std::any_of(results.begin(), results.end(), [](const auto& r) { return r.ran; }) ? 0 : 1;
}

}  // namespace
}  // namespace amr

AMR_REGISTER_COMMAND(tune, "rank DWA parameter sets on a scenario (grid search in lockstep)",
                     amr::kUsage, amr::run_tune);
