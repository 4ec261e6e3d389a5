#include "amr/control/control_event_log.hpp"

namespace amr::control {

std::string_view to_string(DriveMode mode) noexcept {
  switch (mode) {
    case DriveMode::disabled:
      return "disabled";
    case DriveMode::drive:
      return "drive";
    case DriveMode::ramp_to_zero:
      return "ramp_to_zero";
    case DriveMode::zero_now:
      return "zero_now";
    case DriveMode::quick_stop:
      return "quick_stop";
  }
  return "unknown";
}

void ControlEventLog::observe(const ControlOutputs& out,
                              const firmware_if::WheelModuleDriver& driver) noexcept {
  if (first_ || out.state != state_ || out.reason != reason_ || out.mode != mode_) {
    ControlEvent e;
    e.kind = ControlEvent::Kind::supervisor;
    e.stamp = out.stamp;
    e.cycle = out.cycles;
    e.from = first_ ? out.state : state_;
    e.to = out.state;
    e.reason = out.reason;
    e.mode = out.mode;
    e.x_m = out.odometry.pose.x;
    e.v_m_s = out.odometry.velocity.v;
    push(e);
    state_ = out.state;
    reason_ = out.reason;
    mode_ = out.mode;
  }
  const std::size_t n = std::min(driver.module_count(), modules_.size());
  for (std::size_t i = 0; i < n; ++i) {
    const firmware_if::ModuleStatus& m = driver.module(i);
    ModuleView& seen = modules_[i];
    if (!first_ && m.lost == seen.lost && m.fault == seen.fault && m.state == seen.state) {
      continue;
    }
    ControlEvent e;
    e.kind = ControlEvent::Kind::module;
    e.stamp = out.stamp;
    e.cycle = out.cycles;
    e.node = m.node;
    e.lost = m.lost;
    e.fault = m.fault;
    e.fault_name = m.last_fault_name;
    e.state = m.state;
    e.velocity = m.velocity;
    push(e);
    seen = {m.lost, m.fault, m.state};
  }
  first_ = false;
}

void ControlEventLog::push(const ControlEvent& event) noexcept {
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= kCapacity) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  ring_[head % kCapacity] = event;
  head_.store(head + 1, std::memory_order_release);
}

bool ControlEventLog::pop(ControlEvent& event) noexcept {
  const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  if (tail == head_.load(std::memory_order_acquire)) {
    return false;
  }
  event = ring_[tail % kCapacity];
  tail_.store(tail + 1, std::memory_order_release);
  return true;
}

}  // namespace amr::control
