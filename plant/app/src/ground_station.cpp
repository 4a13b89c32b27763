#include "hil/plant_app/ground_station.hpp"

#include <cmath>

namespace hil::plant_app {
namespace {

using dronecan::InteractionCommand;
using dronecan::InteractionMode;

InteractionMode to_wire(plant::GsMode m) {
  switch (m) {
    case plant::GsMode::kHold: return InteractionMode::kHold;
    case plant::GsMode::kInteraction: return InteractionMode::kInteraction;
    case plant::GsMode::kLand: return InteractionMode::kLand;
  }
  return InteractionMode::kIdle;
}

std::array<float, 3> to_f3(const plant::Vec3& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

// Yaw of a z-y-x (yaw, pitch, roll) decomposition of q_WB.
double yaw_of(const Eigen::Quaterniond& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

}  // namespace

GroundStationScript::GroundStationScript(const plant::World& world, int64_t repeat_period_us)
    : repeat_period_us_(repeat_period_us) {
  const int64_t dt = world.dt_us;
  InteractionCommand c{};
  c.sequence = 0;
  c.action = InteractionCommand::Action::kNone;
  c.mode = InteractionMode::kIdle;
  c.p_ref_W = to_f3(world.initial.p_WB_W_m);
  c.yaw_ref = static_cast<float>(yaw_of(world.initial.q_WB.normalized()));
  for (const plant::GroundStationCommand& g : world.ground_station) {
    // The action is one-shot (hil.interaction.Command): only the entry that names `arm` carries it
    // (and its repeats); a later command does not re-arm a vehicle that a failsafe disarmed.
    c.action = !g.arm ? InteractionCommand::Action::kNone
                      : (*g.arm ? InteractionCommand::Action::kArm : InteractionCommand::Action::kDisarm);
    if (g.mode) c.mode = to_wire(*g.mode);
    if (g.f_v_W_N) c.f_v_W = to_f3(*g.f_v_W_N);
    if (g.p_ref_W_m) c.p_ref_W = to_f3(*g.p_ref_W_m);
    if (g.yaw_ref_rad) c.yaw_ref = static_cast<float>(*g.yaw_ref_rad);
    if (g.force_limit_N) c.contact_force_limit = static_cast<float>(*g.force_limit_N);
    c.sequence = static_cast<uint8_t>(c.sequence + 1);
    const int64_t t = g.t_us < 0 ? 0 : g.t_us;
    entries_.push_back({(t + dt - 1) / dt * dt, c});
    flat_.push_back(c);
  }
}

std::span<const InteractionCommand> GroundStationScript::due(int64_t t_us) noexcept {
  // Entries whose send time has passed without a visit (t jumped) are sent now, in order.
  const std::size_t first = next_;
  while (next_ < entries_.size() && entries_[next_].send_us <= t_us) ++next_;
  if (next_ > first) {
    current_ = flat_[next_ - 1];
    have_current_ = true;
    new_sent_ += next_ - first;
    return {flat_.data() + first, next_ - first};
  }
  if (have_current_ && repeat_period_us_ > 0 && t_us % repeat_period_us_ == 0) {
    ++repeats_sent_;
    return {&current_, 1};
  }
  return {};
}

}  // namespace hil::plant_app
