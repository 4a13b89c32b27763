// Sensor models (laws in world.hpp). Each draws from the run's one NoiseSource, only when due, in a
// fixed order, so a run's noise stream depends on nothing but the world and the seed.
#pragma once

#include <vector>

#include "hil/plant/noise.hpp"
#include "hil/plant/plant.hpp"

namespace hil::plant::detail {

// Due rule shared by every sensor: a reading falls due at each t that is a multiple of its period.
inline bool due_at(int64_t t_us, int64_t period_us) {
  return t_us % period_us == 0;
}

// Saturation then quantisation of one channel (resolution 0: none).
double saturate_quantise(double x, double range, double resolution);

class FtSensorModel {
 public:
  FtSensorModel(const FtSensorParams& p, int64_t dt_us);
  // Advances the low-pass filter over one step [t − h, t] with the true wrench held from t − h
  // (zero-order hold: exact for a piecewise-constant input).
  void advance(const Vec6& wrench_prev);
  // Filter state plus bias and noise, saturated and quantised.
  WrenchSample read(int64_t t_us, NoiseSource& noise) const;
  int64_t period_us() const { return period_us_; }

 private:
  FtSensorParams p_;
  int64_t period_us_;
  double alpha_;  // 1 − exp(−2π f_c h); 1 without a filter
  Vec6 y_ = Vec6::Zero();
};

class ImuModel {
 public:
  ImuModel(const ImuParams& p, int64_t dt_us);
  ImuSample read(int64_t t_us, const Vec3& w_B, const Vec3& specific_force_B, NoiseSource& noise) const;
  int64_t period_us() const { return period_us_; }

 private:
  ImuParams p_;
  int64_t period_us_;
  double gyro_sigma_;  // per sample
  double accel_sigma_;
};

// Measures at each period and delivers latency later through a fixed ring sized at construction.
class MocapModel {
 public:
  MocapModel(const MocapParams& p, int64_t dt_us);
  // Called once per step at t: measures if due (drawing noise), then delivers the oldest pending pose
  // whose delivery time has come, if any. Returns true and fills *out on delivery.
  bool step(int64_t t_us, const Vec3& p_W, const Eigen::Quaterniond& q_WB, NoiseSource& noise,
            MocapSample* out);

 private:
  MocapParams p_;
  int64_t period_us_;
  int64_t latency_us_;  // rounded up to the step
  std::vector<MocapSample> ring_;
  size_t head_ = 0;
  size_t count_ = 0;
};

}  // namespace hil::plant::detail
