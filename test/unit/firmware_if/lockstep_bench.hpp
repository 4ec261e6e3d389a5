#pragma once

#include <memory>
#include <vector>

#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"
#include "amr/firmware_if/wheel_module_driver.hpp"
#include "amr/hal/virtual_can_bus.hpp"

namespace amr::firmware_if::testing {

/// The driver, two emulated wheel modules and a sniffer on one VirtualCanBus, stepped in
/// lockstep on a simulated clock: deterministic, no threads.
struct LockstepBench {
  explicit LockstepBench(DriverConfig cfg = {}) : hub(clock, 1 << 15) {
    driver_port = hub.connect("master", 11);
    sniffer = hub.connect("sniffer", 12);
    for (std::size_t i = 0; i < cfg.node_count; ++i) {
      ports.push_back(hub.connect("node" + std::to_string(cfg.nodes[i]), 20 + i));
      emulator::EmulatorConfig ec;
      ec.node_id = cfg.nodes[i];
      emulators.push_back(std::make_unique<emulator::WheelModuleEmulator>(*ports.back(), ec));
    }
    driver = std::make_unique<WheelModuleDriver>(*driver_port, clock, cfg);
    for (auto& e : emulators)
      e->power_on(clock.now());
  }

  core::Nanoseconds now() const { return clock.now(); }

  void step_emulators() {
    for (auto& e : emulators)
      e->step(clock.now());
  }

  /// Runs poll_boot in 1 ms steps; returns the final progress.
  WheelModuleDriver::BootProgress boot(int max_ms = 10000) {
    auto p = WheelModuleDriver::BootProgress::in_progress;
    for (int t = 0; t < max_ms && p == WheelModuleDriver::BootProgress::in_progress; ++t) {
      clock.advance(std::chrono::milliseconds(1));
      step_emulators();
      p = driver->poll_boot(clock.now());
    }
    return p;
  }

  /// One control period: begin_cycle, emulators answer, end_cycle (poll), then the rest of the
  /// period in 1 ms emulator steps.
  CycleStatus cycle(int period_ms = 10) {
    const CycleStatus begin = driver->begin_cycle(clock.now());
    if (begin == CycleStatus::bus_off || begin == CycleStatus::not_booted) {
      clock.advance(std::chrono::milliseconds(period_ms));
      step_emulators();
      return begin;
    }
    clock.advance(std::chrono::microseconds(500));
    step_emulators();
    CycleStatus end = driver->end_cycle(clock.now());
    for (int t = 0; t < period_ms; ++t) {
      clock.advance(t == 0 ? std::chrono::microseconds(500) : std::chrono::microseconds(1000));
      step_emulators();
    }
    return begin == CycleStatus::stopped ? begin : end;
  }

  void cycles(int n, int period_ms = 10) {
    for (int i = 0; i < n; ++i)
      (void)cycle(period_ms);
  }

  bool enable(int max_cycles = 50) {
    for (int i = 0; i < max_cycles && !driver->all_enabled(); ++i)
      (void)cycle();
    return driver->all_enabled();
  }

  std::vector<hal::CanFrame> sniffed() {
    std::vector<hal::CanFrame> out;
    hal::CanFrame f;
    while (sniffer->receive(f, core::Nanoseconds{0}) == hal::ReceiveStatus::frame)
      out.push_back(f);
    return out;
  }

  core::SimClock clock;
  hal::VirtualCanHub hub;
  std::unique_ptr<hal::VirtualCanBus> driver_port;
  std::unique_ptr<hal::VirtualCanBus> sniffer;
  std::vector<std::unique_ptr<hal::VirtualCanBus>> ports;
  std::vector<std::unique_ptr<emulator::WheelModuleEmulator>> emulators;
  std::unique_ptr<WheelModuleDriver> driver;
};

}  // namespace amr::firmware_if::testing
