#include "amr/firmware_if/emulator/wheel_module_pair.hpp"

#include <pthread.h>
#include <sched.h>

#include <cstdio>

#include "amr/firmware_if/cia402.hpp"

namespace amr::firmware_if::emulator {

double counts_per_s_per_velocity_unit(const config::WheelsConfig& wheels) noexcept {
  const double cpr = static_cast<double>(wheels.encoder_counts_per_rev);
  if (wheels.velocity_unit == "0.1rpm") {
    return cpr / 600.0;
  }
  if (wheels.velocity_unit == "counts_per_s") {
    return 1.0;
  }
  return cpr / 60.0;  // rpm
}

WheelModulePair::WheelModulePair(hal::CanBus& left, hal::CanBus& right,
                                 const config::CanConfig& can, const config::WheelsConfig& wheels,
                                 const core::Clock& clock)
    : clock_(clock) {
  const std::array<hal::CanBus*, 2> ports{&left, &right};
  const std::array<std::uint8_t, 2> nodes{can.left_node_id, can.right_node_id};
  for (std::size_t i = 0; i < 2; ++i) {
    EmulatorConfig ec;
    ec.node_id = nodes[i];
    ec.encoder_counts_per_rev = wheels.encoder_counts_per_rev;
    ec.counts_per_s_per_velocity_unit = counts_per_s_per_velocity_unit(wheels);
    modules_[i] = std::make_unique<WheelModuleEmulator>(*ports[i], ec);
  }
}

WheelModulePair::~WheelModulePair() {
  stop();
}

void WheelModulePair::start(core::Nanoseconds period, int rt_priority) {
  stop_.store(false, std::memory_order_release);
  refused_.store(0, std::memory_order_release);
  started_.store(0, std::memory_order_release);
  for (std::size_t i = 0; i < 2; ++i) {
    threads_[i] = std::thread([this, i, period, rt_priority] {
      if (rt_priority > 0) {
        sched_param sp{};
        sp.sched_priority = rt_priority;
        if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0) {
          refused_.fetch_add(1, std::memory_order_acq_rel);
        }
      }
      started_.fetch_add(1, std::memory_order_acq_rel);
      modules_[i]->run(clock_, stop_, period);
    });
  }
  while (started_.load(std::memory_order_acquire) < 2) {
    std::this_thread::yield();  // so refused() is final when start() returns
  }
}

std::string WheelModulePair::refused() const {
  return refused_.load(std::memory_order_acquire) > 0
             ? "SCHED_FIFO refused for the emulated modules (needs CAP_SYS_NICE or RLIMIT_RTPRIO)"
             : "";
}

void WheelModulePair::stop() {
  stop_.store(true, std::memory_order_release);
  for (auto& t : threads_) {
    if (t.joinable()) {
      t.join();
    }
  }
}

void WheelModulePair::step(core::Nanoseconds now) noexcept {
  for (auto& m : modules_) {
    m->step(now);
  }
}

std::string describe(const WheelModulePair& pair) {
  std::string out;
  const char* side[] = {"left", "right"};
  for (std::size_t i = 0; i < 2; ++i) {
    const EmulatorSnapshot s = pair.snapshot(i);
    const auto state = cia402::to_string(s.state);
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s%s 402=%.*s target=%d v=%.1f", i == 0 ? "" : ", ", side[i],
                  static_cast<int>(state.size()), state.data(), s.target_velocity, s.velocity);
    out += buf;
  }
  return out;
}

}  // namespace amr::firmware_if::emulator
