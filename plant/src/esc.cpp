#include "esc.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace hil::plant::detail {

EscBank::EscBank(const World& w, PlantCounters* counters)
    : p_(w.esc),
      k_m_(w.vehicle.k_m()),
      omega_max_(w.vehicle.omega_max_rad_s),
      h_(static_cast<double>(w.dt_us) * 1e-6),
      decay_up_(std::exp(-h_ / w.vehicle.tau_up_s)),
      decay_down_(std::exp(-h_ / w.vehicle.tau_down_s)),
      decay_thermal_(std::exp(-h_ / w.esc.thermal_time_constant_s)),
      status_period_us_(period_us_for(w.esc.status_rate_hz, w.dt_us, "esc.status_rate_hz")),
      counters_(counters) {
  for (int i = 0; i < kNumRotors; ++i) {
    omega_[i] = w.initial.rotor_speed_rad_s[i];
    target_[i] = omega_[i];  // as if commanded this speed at t = 0
    latched_[i] = static_cast<int32_t>(std::lround(omega_[i] / omega_max_ * kEscCommandMax));
    last_valid_us_[i] = 0;
    last_queued_us_[i] = std::numeric_limits<int64_t>::min();
    temperature_K_[i] = p_.ambient_K;
  }
  soc_ = p_.battery.initial_soc;
  update_electrical();
}

double EscBank::target_for(int32_t c) const {
  return c > 0 ? omega_max_ * static_cast<double>(c) / static_cast<double>(kEscCommandMax) : 0.0;
}

CommandStatus EscBank::enqueue(int i, int32_t command, int64_t effective_us) {
  if (i < 0 || i >= kNumRotors) {
    ++counters_->esc_rejected_bad_index;
    return CommandStatus::kBadIndex;
  }
  if (command < kEscCommandMin || command > kEscCommandMax) {
    ++counters_->esc_rejected_out_of_range;
    ++error_count_[i];
    return CommandStatus::kOutOfRange;
  }
  if (effective_us < last_queued_us_[i]) {
    ++counters_->esc_rejected_out_of_order;
    return CommandStatus::kOutOfOrder;
  }
  if (q_count_[i] == kEscQueueDepth) {
    ++counters_->esc_rejected_queue_full;
    return CommandStatus::kQueueFull;
  }
  queue_[i][(q_head_[i] + q_count_[i]) % kEscQueueDepth] = Pending{effective_us, command};
  ++q_count_[i];
  last_queued_us_[i] = effective_us;
  ++counters_->esc_commands_accepted;
  return CommandStatus::kAccepted;
}

void EscBank::advance(int64_t t_us) {
  for (int i = 0; i < kNumRotors; ++i) {
    while (q_count_[i] > 0 && queue_[i][q_head_[i]].effective_us <= t_us) {
      const Pending& c = queue_[i][q_head_[i]];
      const double new_target = target_for(c.command);
      if (target_[i] == 0.0 && new_target > 0.0) error_count_[i] = 0;  // the motor restarts
      latched_[i] = c.command;
      target_[i] = new_target;
      last_valid_us_[i] = c.effective_us;
      timed_out_[i] = false;
      q_head_[i] = (q_head_[i] + 1) % kEscQueueDepth;
      --q_count_[i];
    }
    if (p_.timeout_us > 0 && !timed_out_[i] && t_us - last_valid_us_[i] > p_.timeout_us) {
      timed_out_[i] = true;
      target_[i] = 0.0;
      latched_[i] = 0;
      ++error_count_[i];
      ++counters_->esc_timeouts[i];
    }
    const double decay = target_[i] > omega_[i] ? decay_up_ : decay_down_;
    omega_[i] = target_[i] + (omega_[i] - target_[i]) * decay;
  }
  // Charge drawn over the step at the current of its start (rectangle rule), then the new load.
  soc_ = std::max(0.0, soc_ - total_current_A_ * h_ / (3600.0 * p_.battery.capacity_Ah));
  update_electrical();
  for (int i = 0; i < kNumRotors; ++i) {
    const double p_mech = k_m_ * omega_[i] * omega_[i] * omega_[i];
    const double p_loss = current_A_[i] * voltage_V_ - p_mech;
    const double t_eq = p_.ambient_K + p_.thermal_resistance_K_per_W * p_loss;
    temperature_K_[i] = t_eq + (temperature_K_[i] - t_eq) * decay_thermal_;
  }
}

void EscBank::update_electrical() {
  // Load power P = Σ (k_m ω³/η + P_idle); terminal voltage V solves V = V_oc − R P/V, the larger root.
  double p_elec[kNumRotors];
  double p_total = 0.0;
  for (int i = 0; i < kNumRotors; ++i) {
    const double p_mech = k_m_ * omega_[i] * omega_[i] * omega_[i];
    p_elec[i] = p_mech / p_.efficiency + p_.idle_power_W;
    p_total += p_elec[i];
  }
  const BatteryParams& b = p_.battery;
  const double v_oc = b.voltage_empty_V + (b.voltage_full_V - b.voltage_empty_V) * soc_;
  const double disc = v_oc * v_oc - 4.0 * b.internal_resistance_ohm * p_total;
  if (disc < 0.0) {
    ++counters_->battery_brownouts;
    voltage_V_ = 0.5 * v_oc;  // the maximum-power point
  } else {
    voltage_V_ = 0.5 * (v_oc + std::sqrt(disc));
  }
  total_current_A_ = 0.0;
  for (int i = 0; i < kNumRotors; ++i) {
    current_A_[i] = p_elec[i] / voltage_V_;
    total_current_A_ += current_A_[i];
  }
}

EscStatusSample EscBank::status(int i, int64_t t_us) const {
  EscStatusSample s;
  s.t_us = t_us;
  s.esc_index = static_cast<uint8_t>(i);
  s.error_count = error_count_[i];
  s.voltage_V = static_cast<float>(voltage_V_);
  s.current_A = static_cast<float>(current_A_[i]);
  s.temperature_K = static_cast<float>(temperature_K_[i]);
  s.rpm = static_cast<int32_t>(std::lround(omega_[i] * 60.0 / (2.0 * std::numbers::pi)));
  const int32_t c = std::max(latched_[i], 0);
  s.power_rating_pct = static_cast<uint8_t>(std::lround(100.0 * c / kEscCommandMax));
  return s;
}

}  // namespace hil::plant::detail
