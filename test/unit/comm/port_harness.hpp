#pragma once

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "amr/comm/dds_ports.hpp"
#include "amr/comm/inprocess_bus.hpp"

namespace amr::comm::testing {

/// Creates ports of one implementation and waits for delivery the way it needs.
class PortHarness {
 public:
  virtual ~PortHarness() = default;
  virtual std::unique_ptr<ServerPort> server() = 0;
  virtual std::unique_ptr<RobotPort> robot(const std::string& id) = 0;
  /// Delivers what is pending (in-process) or lets time pass (DDS).
  virtual void settle() = 0;
  virtual std::chrono::milliseconds patience() const = 0;
  /// True once pred() holds, settling in between; false after patience().
  bool eventually(const std::function<bool()>& pred) {
    const auto deadline = std::chrono::steady_clock::now() + patience();
    while (std::chrono::steady_clock::now() < deadline) {
      settle();
      if (pred()) {
        return true;
      }
    }
    return pred();
  }
};

class InProcessHarness final : public PortHarness {
 public:
  std::unique_ptr<ServerPort> server() override {
    return std::move(bus_.make_server_port().value());
  }
  std::unique_ptr<RobotPort> robot(const std::string& id) override {
    return std::move(bus_.make_robot_port(id).value());
  }
  void settle() override { bus_.pump(); }
  std::chrono::milliseconds patience() const override { return std::chrono::milliseconds(50); }

 private:
  InProcessBus bus_;
};

/// A domain id of its own for every harness: 40..231, offset by the process id so parallel
/// test processes do not meet.
inline int unique_domain_id() {
  static std::atomic<int> counter{0};
  return 40 + (static_cast<int>(::getpid()) * 7 + counter.fetch_add(1)) % 190;
}

class DdsHarness final : public PortHarness {
 public:
  DdsHarness() { config_.domain_id = unique_domain_id(); }
  std::unique_ptr<ServerPort> server() override {
    return std::move(make_dds_server_port(config_).value());
  }
  std::unique_ptr<RobotPort> robot(const std::string& id) override {
    return std::move(make_dds_robot_port(config_, id).value());
  }
  void settle() override { std::this_thread::sleep_for(std::chrono::milliseconds(10)); }
  std::chrono::milliseconds patience() const override { return std::chrono::milliseconds(8000); }

 private:
  config::CommConfig config_;
};

}  // namespace amr::comm::testing
