#include "amr/costmap/fleet_layer.hpp"

#include <algorithm>
#include <cmath>

namespace amr::costmap {

core::Status FleetLayer::set_robot_pose(const RobotPose& pose) {
  if (pose.id.empty()) {
    return core::make_error(core::ErrorCode::invalid_argument, "fleet pose: empty robot id");
  }
  if (auto s = check_pose(pose.pose, "fleet pose"); !s) {
    return core::make_error(s.error().code, std::string(pose.id.view()) + ": " + s.error().message);
  }
  if (!(pose.radius_m > 0.0 && pose.radius_m <= 10.0)) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "fleet pose " + std::string(pose.id.view()) +
                                ": radius expected in (0, 10] m, got " +
                                std::to_string(pose.radius_m));
  }
  std::size_t slot = 0;
  while (slot < writer_ids_.size() && !(writer_ids_[slot] == pose.id)) {
    ++slot;
  }
  if (slot == writer_ids_.size()) {
    if (slot >= kMaxRobots) {
      return core::make_error(core::ErrorCode::out_of_range,
                              "fleet pose: more than " + std::to_string(kMaxRobots) + " robots");
    }
    writer_ids_.push_back(pose.id);
    slots_[slot].write(pose);
    slot_count_.store(slot + 1, std::memory_order_release);
  } else {
    slots_[slot].write(pose);
  }
  notify();
  return {};
}

std::uint8_t FleetLayer::cost_at(double d_m, double radius_m) const noexcept {
  if (d_m <= radius_m) {
    return core::kLethalCost;
  }
  const double e = d_m - radius_m;
  if (e > inflation_radius_m_) {
    return core::kFreeCost;
  }
  return static_cast<std::uint8_t>(static_cast<double>(core::kInscribedCost - 1) *
                                   std::exp(-cost_scaling_factor_ * e * e));
}

int FleetLayer::fade_level(core::Nanoseconds age) const noexcept {
  if (age <= stale_timeout_) {
    return kFadeSteps;
  }
  const core::Nanoseconds over = age - stale_timeout_;
  if (over >= fade_) {
    return 0;
  }
  // Remaining fraction 1 - over / fade, rounded up to whole steps (1 .. kFadeSteps).
  const auto remaining = (fade_ - over).count();
  const auto steps = (remaining * kFadeSteps + fade_.count() - 1) / fade_.count();
  return static_cast<int>(std::clamp<long long>(steps, 1, kFadeSteps));
}

std::uint8_t FleetLayer::faded_cost_at(double d_m, double radius_m, int level) const noexcept {
  const int cost = cost_at(d_m, radius_m);
  if (level >= kFadeSteps) {
    return static_cast<std::uint8_t>(cost);
  }
  return static_cast<std::uint8_t>((cost * std::max(level, 0) + kFadeSteps / 2) / kFadeSteps);
}

CellWindow FleetLayer::box_of(const core::GridGeometry& g, const RobotPose& p) const noexcept {
  const double reach = p.radius_m + inflation_radius_m_;
  const core::Vec2 c = g.world_to_grid(p.pose.position());
  const double rc = reach / g.resolution_m + 1.0;
  if (!(std::abs(c.x) < 1e8 && std::abs(c.y) < 1e8)) {
    return {};
  }
  return CellWindow{static_cast<int>(std::floor(c.x - rc)), static_cast<int>(std::floor(c.y - rc)),
                    static_cast<int>(std::ceil(c.x + rc)), static_cast<int>(std::ceil(c.y + rc))}
      .clipped(g.width, g.height);
}

void FleetLayer::update_bounds(const UpdateContext& ctx, CellWindow& bounds) {
  const std::size_t n = slot_count_.load(std::memory_order_acquire);
  const bool moved = !ctx.window.same_as(last_window_);
  last_window_ = ctx.window;
  for (std::size_t i = 0; i < n; ++i) {
    const RobotPose p = slots_[i].read();
    const bool self = ctx.has_robot && p.id == ctx.robot.id;
    const int level = self ? 0 : fade_level(ctx.now - p.stamp);
    const bool active = level > 0;
    Drawn& d = drawn_[i];
    if (active == d.active && (!active || (p.pose == d.pose.pose && p.radius_m == d.pose.radius_m &&
                                           level == d.level && !moved))) {
      if (active && p.stamp != d.pose.stamp) {
        d.pose.stamp = p.stamp;
        note_input(p.stamp);
      }
      continue;
    }
    mark_dirty(d.box);
    d.active = active;
    d.level = level;
    d.pose = p;
    d.box = active ? box_of(ctx.window, p) : CellWindow{};
    mark_dirty(d.box);
    note_input(p.stamp);
  }
  report_dirty(bounds);
}

void FleetLayer::update_costs(const UpdateContext& ctx, const CellWindow& /*window*/) {
  const CellWindow dirty = take_dirty();
  if (dirty.empty()) {
    return;
  }
  grid_.fill(dirty, 0);
  const core::GridGeometry& g = ctx.window;
  for (const Drawn& d : drawn_) {
    if (!d.active) {
      continue;
    }
    const CellWindow box = d.box.intersected(dirty);
    for (int y = box.y0; y < box.y1; ++y) {
      for (int x = box.x0; x < box.x1; ++x) {
        const core::Vec2 c = g.cell_center({x, y});
        const double dist = std::hypot(c.x - d.pose.pose.x, c.y - d.pose.pose.y);
        std::uint8_t& cell = grid_.at(x, y);
        cell = std::max(cell, faded_cost_at(dist, d.pose.radius_m, d.level));
      }
    }
  }
}

}  // namespace amr::costmap
