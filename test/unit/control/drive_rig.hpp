#pragma once

#include "../firmware_if/lockstep_bench.hpp"
#include "amr/control/drive_controller.hpp"

namespace amr::control::testing {

/// The drive controller on the firmware_if lockstep bench: driver + two emulated modules on a
/// VirtualCanBus, stepped on a simulated clock (deterministic, no threads).
struct DriveRig {
  explicit DriveRig(config::ControlConfig c = control()) : controller(*bench.driver, wheels(), c) {}

  static config::WheelsConfig wheels() { return {}; }
  static config::ControlConfig control() { return {}; }

  bool boot() { return bench.boot() == firmware_if::WheelModuleDriver::BootProgress::done; }

  /// One 10 ms control period: begin, modules answer within 0.5 ms, end, rest of the period.
  void cycle() {
    controller.begin(bench.now());
    bench.clock.advance(std::chrono::microseconds(500));
    if (emulators_running) {
      bench.step_emulators();
    }
    controller.end(bench.now());
    for (int t = 0; t < 10; ++t) {
      bench.clock.advance(t == 0 ? std::chrono::microseconds(500) : std::chrono::milliseconds(1));
      if (emulators_running) {
        bench.step_emulators();
      }
    }
  }
  void cycles(int n) {
    for (int i = 0; i < n; ++i) {
      cycle();
    }
  }
  /// A fresh command stamped now, as the planner issues it every cycle.
  void command(double v, double w) { controller.command({{v, w}, bench.now()}); }

  firmware_if::testing::LockstepBench bench;
  DriveController controller;
  bool emulators_running = true;
};

}  // namespace amr::control::testing
