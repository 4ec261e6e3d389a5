#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "amr/core/clock.hpp"

namespace amr::sim {

/// Runs periodic tasks on a simulated clock in a fixed, deterministic order.
///
/// Each task fires at multiples of its period (its first firing at `phase`). step() advances
/// the clock to the earliest pending firing and runs every task due at that instant, in the
/// order they were added (so "control before physics before lidar" is a property of the
/// set-up, never of thread timing). The same components run threaded in `amrd`; here they
/// are stepped by one thread, so a run is repeatable bit for bit.
class LockstepScheduler {
 public:
  using Task = std::function<void(core::Nanoseconds now)>;

  explicit LockstepScheduler(core::SimClock& clock) : clock_(clock) {}

  /// Adds a task; returns its index. Precondition: period > 0.
  std::size_t add(std::string name, core::Nanoseconds period, Task task,
                  core::Nanoseconds phase = core::Nanoseconds{0});

  /// Runs the next instant's due tasks; returns the time they ran at.
  core::Nanoseconds step();
  /// Steps until the clock reaches `end` (tasks due exactly at `end` run).
  void run_until(core::Nanoseconds end);

  std::uint64_t firings(std::size_t task) const { return tasks_[task].firings; }
  const std::string& name(std::size_t task) const { return tasks_[task].name; }
  std::size_t size() const noexcept { return tasks_.size(); }

 private:
  struct Entry {
    std::string name;
    core::Nanoseconds period;
    core::Nanoseconds next;
    Task task;
    std::uint64_t firings = 0;
  };
  core::SimClock& clock_;
  std::vector<Entry> tasks_;
};

}  // namespace amr::sim
