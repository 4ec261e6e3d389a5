#include "suite/suite_runner.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "amr/config/config_error.hpp"
#include "amr/sim/scenario_generator.hpp"

extern char** environ;

namespace amr::tools {

namespace {

namespace fs = std::filesystem;

/// One `amr sim` process: the fleet run of a scenario, or one robot of it alone.
struct Job {
  std::size_t scenario = 0;
  std::string alone_robot;  ///< empty: the fleet run
  fs::path scenario_file;
  fs::path out_dir;
  fs::path cache_file;  ///< alone runs: where the time goes once known
  pid_t pid = -1;
};

std::uint64_t fnv1a(std::uint64_t h, const char* data, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001B3ULL;
  }
  return h;
}

constexpr std::uint64_t kFnvBasis = 0xCBF29CE484222325ULL;

std::uint64_t hash_file(std::uint64_t h, const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h = fnv1a(h, buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  return h;
}

/// Everything a single-robot time depends on: the scenario's files and the binary that runs it.
std::uint64_t scenario_key(const fs::path& scenario_dir, std::uint64_t binary_hash) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(scenario_dir)) {
    if (e.is_regular_file()) {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  std::uint64_t h = binary_hash;
  for (const auto& f : files) {
    const std::string name = f.filename().string();
    h = fnv1a(h, name.data(), name.size());
    h = hash_file(h, f);
  }
  return h;
}

std::string hex(std::uint64_t v) {
  std::ostringstream o;
  o << std::hex << v;
  return o.str();
}

std::optional<std::string> read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    return std::nullopt;
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A cached single-robot time: "time_s reached" on one line.
std::optional<std::pair<double, bool>> read_cached(const fs::path& file) {
  std::ifstream in(file);
  double t = 0.0;
  int reached = 0;
  if (in >> t >> reached) {
    return std::make_pair(t, reached != 0);
  }
  return std::nullopt;
}

pid_t spawn_sim(const fs::path& exe, const Job& job) {
  std::error_code ec;
  fs::create_directories(job.out_dir, ec);
  std::vector<std::string> args{"amr",        "sim",
                                "--scenario", job.scenario_file.string(),
                                "--out",      job.out_dir.string(),
                                "--no-video", "--quiet"};
  if (!job.alone_robot.empty()) {
    args.emplace_back("--no-pictures");
  }
  std::vector<char*> argv;
  for (auto& a : args) {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const std::string log = (job.out_dir / "sim.log").string();
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

core::Result<sim::Metrics> load_metrics(const fs::path& dir) {
  const auto text = read_text(dir / "metrics.json");
  if (!text) {
    std::string tail;
    if (const auto log = read_text(dir / "sim.log")) {
      tail = log->substr(log->size() > 400 ? log->size() - 400 : 0);
      std::replace(tail.begin(), tail.end(), '\n', ' ');  // one line in the table
    }
    return core::make_error(core::ErrorCode::not_found,
                            (dir / "metrics.json").string() + ": not written; sim.log: " + tail);
  }
  return sim::metrics_from_json(*text);
}

}  // namespace

core::Result<std::vector<sim::SuiteResult>> run_suite(const SuiteOptions& o) {
  std::vector<sim::SuiteEntry> entries;
  try {
    entries = sim::load_suite_list(o.list);
  } catch (const config::ConfigError& e) {
    return core::make_error(core::ErrorCode::parse_error, e.what());
  }
  if (o.filter) {
    std::erase_if(entries, [&](const sim::SuiteEntry& e) { return !o.filter->matches(e.name); });
  }
  if (entries.empty()) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            o.list.string() + ": no scenario matches --filter");
  }
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  fs::create_directories(o.cache_dir, ec);
  if (ec) {
    return core::make_error(core::ErrorCode::io_error,
                            o.cache_dir.string() + ": cannot create: " + ec.message());
  }
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) {
    return core::make_error(core::ErrorCode::io_error, "/proc/self/exe: " + ec.message());
  }
  const std::uint64_t binary_hash = hash_file(kFnvBasis, exe);
  const auto say = [&](const std::string& line) {
    if (o.progress) {
      o.progress(line);
    }
  };

  // Generate (quick, in this process), then queue the runs.
  std::vector<sim::SuiteResult> results(entries.size());
  std::vector<std::map<std::string, double>> alone(entries.size());
  std::vector<std::vector<std::string>> robots(entries.size());
  std::deque<Job> queue;
  for (std::size_t i = 0; i < entries.size() && o.score_only; ++i) {
    results[i].entry = entries[i];
    const fs::path alone_dir = o.out_dir / entries[i].name / "alone";
    if (!fs::is_directory(alone_dir, ec)) {
      continue;
    }
    for (const auto& d : fs::directory_iterator(alone_dir)) {
      if (auto m = load_metrics(d.path()); m && !m->robots.empty()) {
        const auto& rm = m->robots.begin()->second;
        if (rm.reached) {
          alone[i][d.path().filename().string()] = rm.time_s;
        }
      }
    }
  }
  for (std::size_t i = 0; i < entries.size() && !o.score_only; ++i) {
    const auto& e = entries[i];
    results[i].entry = e;
    const fs::path dir = o.out_dir / e.name;
    fs::remove_all(dir, ec);
    sim::GeneratorOptions g;
    g.layout = e.layout;
    g.features = e.features;
    g.robots = e.robots;
    g.seed = e.seed;
    g.name = e.name;
    g.out_dir = dir / "scenario";
    g.robot_config = o.robot_config;
    auto generated = sim::generate_scenario(g);
    if (!generated) {
      results[i].error = "generate: " + generated.error().message;
      say(e.name + ": " + results[i].error);
      continue;
    }
    queue.push_back({i, "", generated->file, dir, {}, -1});
    const std::uint64_t key = scenario_key(g.out_dir, binary_hash);
    for (const auto& r : generated->scenario.robots) {
      robots[i].push_back(r.id);
      const fs::path cache = o.cache_dir / (hex(key) + "_" + r.id + ".txt");
      if (const auto cached = read_cached(cache)) {
        if (cached->second) {
          alone[i][r.id] = cached->first;
        }
        continue;
      }
      const fs::path alone_file = g.out_dir / ("alone_" + r.id + ".yaml");
      if (auto s = sim::write_single_robot_scenario(generated->file, r.id, alone_file); !s) {
        results[i].error = s.error().message;
        continue;
      }
      queue.push_back({i, r.id, alone_file, dir / "alone" / r.id, cache, -1});
    }
  }

  // Run: at most `jobs` processes; each lockstep run is deterministic on its own.
  const std::size_t total = queue.size();
  std::size_t finished = 0;
  std::map<pid_t, Job> running;
  const auto start_next = [&] {
    Job job = std::move(queue.front());
    queue.pop_front();
    // A start can fail for a moment (the binary being relinked, ETXTBSY): try a few times.
    for (int attempt = 0; attempt < 5; ++attempt) {
      job.pid = spawn_sim(exe, job);
      if (job.pid >= 0) {
        break;
      }
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    if (job.pid < 0) {
      results[job.scenario].error = "cannot start amr sim for " + job.scenario_file.string();
      ++finished;
      return;
    }
    running.emplace(job.pid, std::move(job));
  };
  while (!queue.empty() || !running.empty()) {
    while (!queue.empty() && running.size() < static_cast<std::size_t>(std::max(o.jobs, 1))) {
      start_next();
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
    Job job = std::move(it->second);
    running.erase(it);
    ++finished;
    const auto& name = entries[job.scenario].name;
    auto metrics = load_metrics(job.out_dir);
    const bool exited_ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!metrics || !exited_ok) {
      const std::string why = (job.alone_robot.empty() ? "fleet run" : job.alone_robot + " alone") +
                              ": " +
                              (metrics ? "amr sim exited with status " + std::to_string(status) +
                                             " (see " + (job.out_dir / "sim.log").string() + ")"
                                       : metrics.error().message);
      results[job.scenario].error += (results[job.scenario].error.empty() ? "" : "; ") + why;
      say("[" + std::to_string(finished) + "/" + std::to_string(total) + "] " + name + ": " + why);
      continue;
    }
    if (job.alone_robot.empty()) {
      const auto entry = results[job.scenario].entry;
      const auto error = results[job.scenario].error;
      results[job.scenario] = sim::score_run(entry, *metrics, {});
      results[job.scenario].error = error;
      say("[" + std::to_string(finished) + "/" + std::to_string(total) + "] " + name + ": " +
          (metrics->completed ? "completed" : "NOT completed") + " in " +
          std::to_string(static_cast<int>(metrics->sim_time_s)) + " s sim, " +
          std::to_string(static_cast<int>(metrics->wall_time_s)) + " s wall");
    } else {
      const auto& rm = metrics->robots.begin()->second;
      std::ofstream(job.cache_file) << rm.time_s << " " << (rm.reached ? 1 : 0) << "\n";
      if (rm.reached) {
        alone[job.scenario][job.alone_robot] = rm.time_s;
      }
    }
  }

  // Score against the single-robot times (the fleet metrics are re-read: the alone runs may
  // have finished after their fleet run).
  std::vector<sim::MosaicTile> tiles;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const fs::path dir = o.out_dir / entries[i].name;
    auto metrics = load_metrics(dir);
    const std::string error = results[i].error;
    if (metrics && fs::exists(dir / "scenario" / "scenario.yaml")) {
      results[i] = sim::score_run(entries[i], *metrics, alone[i]);
      results[i].error = error;
    } else {
      results[i].ran = false;
      if (results[i].error.empty()) {
        results[i].error = metrics ? "no scenario" : metrics.error().message;
      }
    }
    tiles.push_back({entries[i].name, dir / "final.png", results[i].ran && results[i].completed});
  }
  std::ofstream(o.out_dir / "suite.json") << sim::suite_json(results);
  std::ofstream(o.out_dir / "suite.txt") << sim::suite_table(results);
  if (auto s = sim::write_mosaic(tiles, o.out_dir / "mosaic.png"); !s) {
    say(s.error().message);
  }
  return results;
}

}  // namespace amr::tools
