// The four ESCs and the battery (laws in world.hpp, EscParams and BatteryParams): command queues with
// effective times, the command → target-speed map, the command timeout, first-order motor speed,
// and the Status model (current, voltage, temperature). Fixed-size state; nothing allocates.
#pragma once

#include <array>

#include "hil/plant/plant.hpp"

namespace hil::plant::detail {

class EscBank {
 public:
  EscBank(const World& w, PlantCounters* counters);

  CommandStatus enqueue(int index, int32_t command, int64_t effective_us);

  // At the start of the step [t, t + h]: latches due commands, applies the timeout rule, then
  // advances the motor speeds, temperatures and battery charge to t + h.
  void advance(int64_t t_us);

  const std::array<double, kNumRotors>& omega() const { return omega_; }
  const std::array<double, kNumRotors>& target() const { return target_; }
  const std::array<int32_t, kNumRotors>& latched() const { return latched_; }
  double voltage_V() const { return voltage_V_; }
  double soc() const { return soc_; }
  double total_current_A() const { return total_current_A_; }
  EscStatusSample status(int index, int64_t t_us) const;
  int64_t status_period_us() const { return status_period_us_; }

  // Target speed of a command: ω_max·c/8191 for c > 0, else 0.
  double target_for(int32_t command) const;

 private:
  struct Pending {
    int64_t effective_us;
    int32_t command;
  };
  void update_electrical();

  EscParams p_;
  double k_m_;
  double omega_max_;
  double h_;
  double decay_up_;    // exp(−h/τ_up)
  double decay_down_;  // exp(−h/τ_down)
  double decay_thermal_;
  int64_t status_period_us_;
  PlantCounters* counters_;

  std::array<std::array<Pending, kEscQueueDepth>, kNumRotors> queue_{};
  std::array<int, kNumRotors> q_head_{};
  std::array<int, kNumRotors> q_count_{};
  std::array<int64_t, kNumRotors> last_queued_us_{};
  std::array<int64_t, kNumRotors> last_valid_us_{};
  std::array<bool, kNumRotors> timed_out_{};
  std::array<int32_t, kNumRotors> latched_{};
  std::array<uint32_t, kNumRotors> error_count_{};
  std::array<double, kNumRotors> omega_{};
  std::array<double, kNumRotors> target_{};
  std::array<double, kNumRotors> temperature_K_{};
  std::array<double, kNumRotors> current_A_{};
  double voltage_V_ = 0.0;
  double soc_ = 1.0;
  double total_current_A_ = 0.0;
};

}  // namespace hil::plant::detail
