#include "amr/sim/lockstep.hpp"

#include <algorithm>
#include <stdexcept>

namespace amr::sim {

std::size_t LockstepScheduler::add(std::string name, core::Nanoseconds period, Task task,
                                   core::Nanoseconds phase) {
  if (period.count() <= 0) {
    throw std::invalid_argument("lockstep task '" + name + "': period must be > 0");
  }
  tasks_.push_back({std::move(name), period, clock_.now() + phase, std::move(task)});
  return tasks_.size() - 1;
}

core::Nanoseconds LockstepScheduler::step() {
  if (tasks_.empty()) {
    return clock_.now();
  }
  const auto next =
      std::min_element(tasks_.begin(), tasks_.end(), [](const Entry& a, const Entry& b) {
        return a.next < b.next;
      })->next;
  clock_.set(next);
  for (auto& t : tasks_) {
    if (t.next == next) {
      t.task(next);
      ++t.firings;
      t.next += t.period;
    }
  }
  return next;
}

void LockstepScheduler::run_until(core::Nanoseconds end) {
  while (!tasks_.empty()) {
    const auto next =
        std::min_element(tasks_.begin(), tasks_.end(), [](const Entry& a, const Entry& b) {
          return a.next < b.next;
        })->next;
    if (next > end) {
      break;
    }
    step();
  }
  clock_.set(end);
}

}  // namespace amr::sim
