// The controller's parameters: ONE declarative table (HIL_CONTROL_PARAMS, param_table.hpp). Every parameter
// has a key (as written in the YAML file, dots = nesting), a unit, a default, a min, a max, a kind and a
// one-line meaning. The YAML loader (hil/control/params_yaml.hpp, library hil_control_params) reads
// files against this table; `hil-controller --print-params` prints it (params_table_text()).
//
// The vehicle's defaults are the shared vehicle preset (hil/preset/vehicle.hpp, the same numbers the
// plant uses; controller/params/pelican.yaml writes them out). Times are given in seconds here and become
// int64 µs in ControllerConfig.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "hil/control/attitude_control.hpp"
#include "hil/control/authority.hpp"
#include "hil/control/estimator.hpp"
#include "hil/control/force_observer.hpp"
#include "hil/control/impedance.hpp"
#include "hil/control/mixer.hpp"
#include "hil/control/param_table.hpp"
#include "hil/control/thrust_attitude.hpp"
#include "hil/control/virtual_mass.hpp"
#include "hil/preset/vehicle.hpp"

namespace hil::control {

/// True for the parameters of HIL_CONTROL_PARAMS_SAFE_IN_FLIGHT.
[[nodiscard]] constexpr bool safe_in_flight(ParamId id) {
#define HIL_X(x) id == ParamId::x ||
  return HIL_CONTROL_PARAMS_SAFE_IN_FLIGHT(HIL_X) false;
#undef HIL_X
}

struct ParamSpec {
  ParamId id;
  std::string_view key;
  std::string_view unit;
  double default_value;
  double min;
  double max;
  ParamKind kind;
  std::string_view meaning;
  bool safe_in_flight;  ///< may change while armed (HIL_CONTROL_PARAMS_SAFE_IN_FLIGHT)
};

std::span<const ParamSpec> param_table();
inline constexpr size_t kParamCount = 0
#define HIL_X(id, key, unit, def, lo, hi, kind, meaning) +1
    HIL_CONTROL_PARAMS(HIL_X)
#undef HIL_X
    ;

const ParamSpec& spec(ParamId id);
std::optional<ParamId> find_param(std::string_view key);
/// For kChoice: the index of name in the unit list, if present.
std::optional<int> choice_index(const ParamSpec& s, std::string_view name);
/// "name" for a kChoice value, the number otherwise.
std::string format_value(const ParamSpec& s, double v);

/// Fingerprint of the table: FNV-1a 64 over every parameter's key, kind, unit, default, min, max and
/// safe-in-flight flag, in table order (not the meanings). Two builds with equal fingerprints agree
/// on what every parameter is; hil-controller reports it (hil.control.Session) and hil checks it.
[[nodiscard]] uint64_t params_fingerprint();

/// Values of every parameter, indexed by ParamId.
class ParamValues {
 public:
  ParamValues();  ///< the defaults
  double get(ParamId id) const { return v_[static_cast<size_t>(id)]; }
  /// Throws std::invalid_argument naming the key if v is outside [min, max], not finite, or not an
  /// integer for kInt/kChoice.
  void set(ParamId id, double v);
  friend bool operator==(const ParamValues&, const ParamValues&) = default;

 private:
  std::array<double, kParamCount> v_;
};

/// Checks v against the spec; returns an empty string if fine, else the reason (no key in it).
std::string check_value(const ParamSpec& s, double v);

/// The table as text: key, unit, default, min, max, meaning (and the current value when given).
std::string params_table_text(const ParamValues* current = nullptr);

struct FailsafeConfig {
  int64_t imu_timeout_us;
  int64_t mocap_timeout_us;
  int64_t esc_timeout_us;
  int64_t node_status_timeout_us;
  int64_t clear_us;
  int64_t imu_stuck_us;    ///< 0 = off
  int64_t mocap_stuck_us;  ///< 0 = off
  int64_t rotor_lost_us;   ///< 0 = off
  double rotor_lost_ratio;
};
struct HoldConfig {
  double max_speed_m_s;
  double max_yaw_rate_rad_s;
};
struct LandConfig {
  double speed_m_s;
  double detect_speed_m_s;
  double detect_error_m;
  int64_t detect_time_us;
  int64_t timeout_us;
};
struct NodesConfig {
  uint8_t ground_station;
  uint8_t imu;
  uint8_t mocap;
  uint8_t esc_base;
  bool require_node_status;
};

/// Everything the VehicleController needs, typed, with derived quantities.
struct ControllerConfig {
  double mass_kg;
  double gravity_m_s2;
  Vec3 contact_B_m;     ///< the contact point F_e, body FRD
  Authority authority;  ///< derived (authority.hpp): the attitude integral's bound, the capacity
  EstimatorParams est;
  Coupling coupling;
  std::array<VirtualMassAxisParams, 3> vm;
  double f_v_max_N;
  std::array<ImpedanceAxisParams, 3> imp;
  ThrustAttitudeParams thrust;
  AttitudeControlParams att;
  RotorParams rotor;
  ForceObserverParams fo;
  ForceLimitParams fl;
  FailsafeConfig fs;
  HoldConfig hold;
  LandConfig land;
  NodesConfig nodes;
};

/// Builds the config; re-checks every value and the cross-parameter rules, throwing
/// std::invalid_argument naming the key(s). The authority (authority.hpp) is derived here: a
/// fl.max_force above the vehicle's contact-force capacity is refused with the limit that binds.
ControllerConfig make_config(const ParamValues& values);

/// The derived authority as text (what `hil-controller --print-params` prints after the table).
std::string authority_text(const ControllerConfig& config);

}  // namespace hil::control
