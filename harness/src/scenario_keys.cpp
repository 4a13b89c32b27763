#include "scenario_keys.hpp"

#include <array>
#include <cmath>
#include <cstdio>

namespace hil::harness {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// clang-format off
constexpr std::array<ScenarioKey, 31> kKeys{{
    {"name", "string", "", kNaN, kNaN, kNaN, "1..64 of [A-Za-z0-9_.-]", "required", "names the run and its folder"},
    {"description", "string", "", kNaN, kNaN, kNaN, "", "\"\"", "one line"},
    {"mode", "choice", "", kNaN, kNaN, kNaN, "lockstep, realtime", "lockstep",
     "lockstep: the plant waits for each command (deterministic); realtime: paced to the wall clock"},
    {"buses", "mapping", "", kNaN, kNaN, kNaN, "", "-", "the run's buses"},
    {"buses.vehicle", "string", "", kNaN, kNaN, kNaN, "simbus, or a bus URI (vcan0, socketcan:can0, simbus:NAME)",
     "simbus", "the vehicle bus (simbus: a private simbus of the run)"},
    {"buses.instrument", "string", "", kNaN, kNaN, kNaN, "simbus, vehicle (share the vehicle bus), or a bus URI",
     "simbus", "the bus of the F/T sensors and the ground station"},
    {"buses.bitrate", "integer", "bit/s", 0, 16000000, 0, "0 or >= 10000; a private simbus only", "",
     "model the wire at this bit rate (0: no medium model)"},
    {"buses.data_bitrate", "integer", "bit/s", 0, 16000000, 0, "0 or >= bitrate; needs bitrate", "",
     "CAN FD data phase bit rate of the medium model"},
    {"controller", "mapping", "", kNaN, kNaN, kNaN, "keys of the parameter table, nested (controller.vm.x.stiffness)",
     "the preset", "overrides of controller parameters (reference.md, Controller parameters)"},
    {"harness", "mapping", "", kNaN, kNaN, kNaN, "", "-", "how hil run supervises the run"},
    {"harness.stall_timeout_s", "number", "s", 0.1, 600, 5, "", "", "lockstep: wall-clock bound on one reply"},
    {"harness.wall_timeout_s", "number", "s", 0, 86400, 0, "", "", "wall-clock bound on the whole run (0: 60 s + 10 x duration)"},
    {"harness.telemetry_period_us", "integer", "us", 0, 1000000, 0, "a multiple of physics.dt_us", "",
     "telemetry.csv row period (0: the plant's default)"},
    {"harness.expect_end", "choice", "", kNaN, kNaN, kNaN, "completed, controller_stalled, controller_died, plant_failed, hung",
     "completed", "how the run must end (fault scenarios)"},
    {"harness.controller", "string", "", kNaN, kNaN, kNaN, "spawn, external, external=NODE_ID (1..127)", "spawn",
     "start hil-controller, or use one already on the vehicle bus"},
    {"faults", "list", "", kNaN, kNaN, kNaN, "", "[]", "faults over time (faults.md)"},
    {"expect", "list", "", kNaN, kNaN, kNaN, "", "[]", "the judged expectations"},
    {"expect[].name", "string", "", kNaN, kNaN, kNaN, "", "the metric or counter", "label in reports"},
    {"expect[].metric", "string", "", kNaN, kNaN, kNaN, "a built-in metric (Metrics) or a signal of the run; or counter",
     "-", "what is judged"},
    {"expect[].counter", "string", "", kNaN, kNaN, kNaN, "plant.<path>, controller.<path> or bus.<path>; or metric",
     "-", "a number of a process's report or of the bus summary"},
    {"expect[].stat", "choice", "", kNaN, kNaN, kNaN, "mean, max, min, final, std, rms, max_abs (signals only)", "mean",
     "the statistic of a signal over the window"},
    {"expect[].window_s", "list", "s", kNaN, kNaN, kNaN, "[t0, t1] inside the run, t1 > t0", "the whole run",
     "the window the metric is computed over"},
    {"expect[].min", "number", "", -1e12, 1e12, kNaN, "not with near or equals", "none", "lower bound"},
    {"expect[].max", "number", "", -1e12, 1e12, kNaN, "not with near or equals", "none", "upper bound"},
    {"expect[].near", "number", "", -1e12, 1e12, kNaN, "needs tol", "none", "the value expected within tol"},
    {"expect[].tol", "number", "", 0, 1e12, kNaN, "only with near", "none", "tolerance of near (absolute, or a fraction with relative)"},
    {"expect[].relative", "bool", "", kNaN, kNaN, kNaN, "only with near; near != 0", "false", "tol is a fraction of near"},
    {"expect[].equals", "number", "", -1e15, 1e15, kNaN, "a number or a counter path", "none", "exact bound"},
    {"expect[].reason", "choice", "", kNaN, kNaN, kNaN, "a failsafe reason of the controller (imu_silence, ...)", "any",
     "failsafe_delay: the failsafe reason awaited"},
    {"expect[].action", "choice", "", kNaN, kNaN, kNaN, "hold, land, disarm", "any",
     "failsafe_delay: the failsafe action awaited"},
    {"expect[].fault", "integer", "", 0, 1000, 0, "an index into faults", "", "fault metrics: the fault measured from"},
}};
// clang-format on

std::string generic(std::string_view k) {
  std::string out;
  for (std::size_t i = 0; i < k.size(); ++i) {
    out += k[i];
    if (k[i] == '[')
      while (i + 1 < k.size() && k[i + 1] != ']') ++i;
  }
  return out;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

std::span<const ScenarioKey> scenario_keys() {
  return kKeys;
}

const ScenarioKey* find_scenario_key(std::string_view key) {
  const std::string g = generic(key);
  for (const ScenarioKey& k : scenario_keys())
    if (k.key == g) return &k;
  return nullptr;
}

std::vector<std::string_view> scenario_keys_under(std::string_view parent_path) {
  const std::string parent = generic(parent_path);
  std::vector<std::string_view> out;
  for (const ScenarioKey& k : scenario_keys()) {
    std::string_view rest = k.key;
    if (!parent.empty()) {
      if (!rest.starts_with(parent) || rest.size() <= parent.size() + 1 || rest[parent.size()] != '.')
        continue;
      rest.remove_prefix(parent.size() + 1);
    }
    if (rest.find('.') == std::string_view::npos && rest.find('[') == std::string_view::npos)
      out.push_back(rest);
  }
  return out;
}

std::string scenario_key_default(const ScenarioKey& k) {
  return std::isnan(k.default_value) ? std::string(k.default_text) : num(k.default_value);
}

std::string scenario_key_range(const ScenarioKey& k) {
  std::string s;
  if (!std::isnan(k.min)) {
    s.push_back('[');  // piecewise: GCC 12 warns (-Wrestrict) on "[" + std::string&&
    s += num(k.min) + ", " + num(k.max) + "]";
  }
  if (!k.rule.empty()) s += (s.empty() ? "" : "; ") + std::string(k.rule);
  return s.empty() ? "-" : s;
}

}  // namespace hil::harness
