#include "amr/dashboard/live_dashboard.hpp"

#include <cstdio>

namespace amr::dashboard {

namespace {

std::unique_ptr<OperatorActions> make_actions(const SiteView& view, comm::OperatorPort& port,
                                              const HttpOptions& http,
                                              const std::filesystem::path& control_socket) {
  if (!http.operator_actions || control_socket.empty()) {
    return nullptr;
  }
  return std::make_unique<SiteActions>(view, port, control_socket);
}

}  // namespace

LiveDashboard::LiveDashboard(std::unique_ptr<comm::SitePort> site,
                             std::unique_ptr<comm::OperatorPort> operators, HttpOptions http,
                             const std::filesystem::path& control_socket)
    : site_(std::move(site)),
      operators_(std::move(operators)),
      actions_(make_actions(view_, *operators_, http, control_socket)),
      http_(view_, actions_.get(), std::move(http)) {
  view_.set_operator_actions(actions_ != nullptr);
}

LiveDashboard::~LiveDashboard() {
  stop();
  // The ports' listeners write into view_: gone before it.
  site_.reset();
  operators_.reset();
}

core::Status LiveDashboard::start() {
  comm::RobotHandlers h;
  h.on_map = [this](const comm::Grid8Sample& s) { view_.set_map(s); };
  h.on_prohibition_mask = [this](const comm::Grid8Sample& s) { view_.set_keepout(s); };
  h.on_lane_mask = [this](const comm::Grid16Sample& s) { view_.set_lanes(s); };
  h.on_regions = [this](const comm::RegionsSample& s) { view_.set_regions(s); };
  h.on_multi_robot = [this](const std::vector<comm::FleetEntry>& f) {
    view_.on_fleet(f);
    wake_.notify_one();
  };
  h.on_region_state = [this](const std::vector<traffic::RegionStatus>& s) {
    view_.on_region_state(s);
  };
  h.on_server_presence = [this](bool present) { view_.on_server_presence(present); };
  h.on_rejected = [](const comm::Rejection& r) {
    std::fprintf(stderr, "amr dashboard: dropped a sample on %s: %s\n",
                 comm::dds_name(r.topic).c_str(), r.reason.c_str());
  };
  if (auto ok = site_->start(std::move(h)); !ok) {
    return ok;
  }
  if (auto ok = http_.start(); !ok) {
    return ok;
  }
  watcher_ = std::thread([this] { watch_new_robots(); });
  return {};
}

void LiveDashboard::stop() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (watcher_.joinable()) {
    watcher_.join();
  }
  http_.stop();
}

void LiveDashboard::watch_new_robots() {
  // Readers are made here, not in the fleet listener: Fast DDS entities are not created
  // from inside its own callbacks.
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, std::chrono::milliseconds(500));
    if (stopping_) {
      break;
    }
    for (const std::string& id : view_.robot_ids()) {
      if (watched_.contains(id)) {
        continue;
      }
      watched_.insert(id);
      auto status = operators_->watch_status(
          id, [this](const comm::RobotStatusSample& s) { view_.on_status(s); });
      auto plan =
          operators_->watch_plan(id, [this](const comm::PlanSample& p) { view_.on_plan(p); });
      for (const auto* failed :
           {status ? nullptr : &status.error(), plan ? nullptr : &plan.error()}) {
        if (failed != nullptr) {
          std::fprintf(stderr, "amr dashboard: %s: %s\n", id.c_str(), failed->message.c_str());
        }
      }
    }
  }
}

}  // namespace amr::dashboard
