#include "scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "fault_metrics.hpp"
#include "hil/bus/transport.hpp"
#include "hil/control/params_yaml.hpp"
#include "hil/controller_node/node.hpp"
#include "hil/input/yaml_document.hpp"
#include "hil/plant/world_file.hpp"
#include "hil/plant/world_keys.hpp"
#include "hil/plant_app/nodes.hpp"
#include "hil/plant_app/options.hpp"
#include "hil/plant_app/telemetry.hpp"
#include "metrics.hpp"
#include "scenario_keys.hpp"

namespace hil::harness {
namespace {

/// The scenario's own top-level keys (scenario_keys.hpp); the others are the plant's world keys.
const std::vector<std::string_view>& harness_keys() {
  static const std::vector<std::string_view> k = scenario_keys_under("");
  return k;
}

/// The range and default of a numeric key from the key table (scenario_keys.hpp).
const ScenarioKey& numeric_key(std::string_view path) {
  const ScenarioKey* k = find_scenario_key(path);
  if (k == nullptr || std::isnan(k->min))
    throw std::logic_error("scenario key without a range: " + std::string(path));
  return *k;
}
double number_key(MapReader& m, std::string_view key) {
  const ScenarioKey& k = numeric_key(m.path_of(key));
  return m.optional_number(key, k.default_value, k.min, k.max);
}
int64_t int_key(MapReader& m, std::string_view key) {
  const ScenarioKey& k = numeric_key(m.path_of(key));
  return m.optional_int(key, static_cast<int64_t>(k.default_value), static_cast<int64_t>(k.min),
                        static_cast<int64_t>(k.max));
}
std::optional<double> maybe_number_key(MapReader& m, std::string_view key) {
  const ScenarioKey& k = numeric_key(m.path_of(key));
  return m.maybe_number(key, k.min, k.max);
}

/// Metrics measured from a fault's start (they take the `fault` key).
bool fault_relative(std::string_view m) {
  const MetricDef* d = find_metric(m);
  return d != nullptr && d->fault_relative;
}

std::string dir_of(const std::string& path) {
  const std::filesystem::path p(path);
  const auto parent = p.parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}

int64_t to_us(double s) {
  return static_cast<int64_t>(std::llround(s * 1e6));
}

void read_buses(MapReader& top, Scenario& sc) {
  if (!top.has("buses")) return;
  MapReader b = top.map("buses");
  sc.buses.vehicle = b.optional_string("vehicle", "simbus");
  sc.buses.instrument = b.optional_string("instrument", "simbus");
  for (const char* k : {"vehicle", "instrument"}) {
    const std::string v = std::string(k) == "vehicle" ? sc.buses.vehicle : sc.buses.instrument;
    if (v.empty()) b.fail(k, "must name a bus: simbus, vehicle (instrument only) or a URI such as vcan0");
  }
  if (sc.buses.vehicle == "vehicle") b.fail("vehicle", "'vehicle' may only be given for the instrument bus");
  // The URI's form is the bus library's (open_bus) rule: a name hil run could not open is refused
  // here, at its key, not when the run sets up its buses.
  for (const char* k : {"vehicle", "instrument"}) {
    const std::string v = std::string(k) == "vehicle" ? sc.buses.vehicle : sc.buses.instrument;
    if (v == "simbus" || v == "vehicle") continue;
    try {
      bus::check_bus_uri(v);
    } catch (const std::invalid_argument& e) {
      b.fail(k, e.what());
    }
  }
  sc.buses.bitrate = static_cast<uint32_t>(int_key(b, "bitrate"));
  sc.buses.data_bitrate = static_cast<uint32_t>(int_key(b, "data_bitrate"));
  if (sc.buses.bitrate != 0 && sc.buses.bitrate < 10000)
    b.fail("bitrate", "must be 0 (no medium model) or >= 10000 bit/s");
  if (sc.buses.data_bitrate != 0 && sc.buses.data_bitrate < sc.buses.bitrate)
    b.fail("data_bitrate", "must be 0 or at least the bitrate");
  if (sc.buses.data_bitrate != 0 && sc.buses.bitrate == 0) b.fail("data_bitrate", "needs bitrate");
  if (sc.buses.bitrate != 0 && sc.buses.vehicle != "simbus")
    b.fail("bitrate", "the medium model is simbus's (a private simbus bus); a real bus has its own bit rate");
  b.finish();
}

void read_harness(MapReader& top, Scenario& sc) {
  if (!top.has("harness")) return;
  MapReader h = top.map("harness");
  sc.harness.stall_timeout_s = number_key(h, "stall_timeout_s");
  sc.harness.wall_timeout_s = number_key(h, "wall_timeout_s");
  sc.harness.telemetry_period_us = int_key(h, "telemetry_period_us");
  if (sc.harness.telemetry_period_us > 0 && sc.world.dt_us > 0 &&
      sc.harness.telemetry_period_us % sc.world.dt_us != 0)
    h.fail("telemetry_period_us",
           "must be a multiple of the physics step (" + std::to_string(sc.world.dt_us) + " us)");
  std::string end =
      h.optional_enum("expect_end", "completed",
                      {"completed", "controller_stalled", "controller_died", "plant_failed", "hung"});
  std::replace(end.begin(), end.end(), '_', ' ');
  sc.harness.expect_end = end;
  if (h.has("controller") && !parse_controller_choice(h.optional_string("controller", "spawn"), sc.harness))
    h.fail("controller", "must be spawn, external or external=NODE_ID (NODE_ID 1..127)");
  h.finish();
}

// An external controller: the run cannot start, kill or signal it, and it lives on a bus the user
// names.
void check_external_controller(const YAML::Node& root, const std::string& file, const Scenario& sc) {
  if (!sc.harness.external_controller) return;
  const std::string at = root["harness"] && root["harness"]["controller"]
                             ? where(file, root["harness"]["controller"]) + ": harness.controller"
                             : file + ": --controller";
  if (sc.buses.vehicle == "simbus")
    throw InputError(at +
                     ": an external controller needs a named vehicle bus (the run's private simbus has "
                     "no controller on it): give the bus it runs on, e.g. --bus simbus:NAME, vcan0 or can0");
  for (const ProcessFault& pf : sc.process_faults)
    if (pf.process == "controller")
      throw InputError(pf.where +
                       ": faults: process: controller: the controller is external (hil run does not start "
                       "it), so it cannot signal it; stop it yourself, or run with a spawned controller");
  if (sc.harness.expect_end != "completed")
    throw InputError(at + ": harness.expect_end '" + sc.harness.expect_end +
                     "' needs a spawned controller (an external one is never stopped by the run)");
}

/// controller: nested keys of the parameter table. Each leaf is checked here, at its own line.
void read_controller_overrides(const YAML::Node& node, const YAML::Mark& at, const std::string& file,
                               const std::string& prefix, Scenario& sc,
                               std::map<std::string, YAML::Mark>& marks, int depth = 0) {
  if (!node.IsMap())
    throw InputError(where(file, at) + ": " + (prefix.empty() ? "controller" : "controller." + prefix) +
                     ": expected a mapping of controller parameters");
  if (depth > 8)
    throw InputError(where(file, at) + ": controller." + prefix + ": nested too deep for a parameter name");
  for (const auto& kv : node) {
    if (!kv.first.IsScalar())
      throw InputError(where(file, kv.first) + ": controller" + (prefix.empty() ? "" : "." + prefix) +
                       ": keys must be plain names");
    const std::string key = prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
    const std::string path = "controller." + key;
    const YAML::Mark vat = input::value_mark(kv.first, kv.second);
    if (kv.second.IsMap()) {
      read_controller_overrides(kv.second, vat, file, key, sc, marks, depth + 1);
      continue;
    }
    const auto id = control::find_param(key);
    if (!id)
      throw InputError(where(file, kv.first) + ": " + path +
                       ": unknown controller parameter (hil-controller --print-params lists them)");
    const control::ParamSpec& s = control::spec(*id);
    double v = 0.0;
    if (s.kind == control::ParamKind::kChoice && kv.second.IsScalar() && kv.second.Tag() != "!" &&
        control::choice_index(s, kv.second.Scalar())) {
      v = *control::choice_index(s, kv.second.Scalar());
    } else if (s.kind == control::ParamKind::kChoice) {
      throw InputError(where(file, vat) + ": " + path + ": must be one of " + std::string(s.unit));
    } else {
      const YAML::Mark key_at = kv.first.Mark();
      v = read_number(kv.second, file, path, s.min, s.max, &key_at);
    }
    const std::string why = control::check_value(s, v);
    if (!why.empty()) throw InputError(where(file, vat) + ": " + path + ": " + why);
    for (const auto& [k, _] : sc.param_overrides)
      if (k == key) throw InputError(where(file, kv.first) + ": " + path + ": given twice");
    sc.param_overrides.emplace_back(key, v);
    sc.params.set(*id, v);
    marks[key] = kv.first.Mark();
  }
}

/// A message of the controller's rules that names parameters in quotes ('att.zeta'): the mark of
/// the first one the scenario sets, else `fallback`.
YAML::Mark mark_of_named_param(const std::string& msg, const std::map<std::string, YAML::Mark>& marks,
                               const YAML::Mark& fallback, std::string* key) {
  for (size_t a = msg.find('\''); a != std::string::npos; a = msg.find('\'', a + 1)) {
    const size_t b = msg.find('\'', a + 1);
    if (b == std::string::npos) break;
    const auto it = marks.find(msg.substr(a + 1, b - a - 1));
    if (it != marks.end()) {
      *key = it->first;
      return it->second;
    }
    a = b;
  }
  return fallback;
}

/// What hil-controller checks at set-up, run on the parameters the run hands it: make_config and
/// the node (hil_controller_node: node ID against the configured nodes, every component's rule),
/// with the node IDs the run gives it. The controller must also listen to the nodes the plant
/// plays (else the run stalls): nodes.* must be the plant's IDs.
void check_controller_setup(Scenario& sc, const std::map<std::string, YAML::Mark>& marks,
                            const YAML::Mark& at) {
  const plant_app::NodeIds plant_ids;
  auto fail = [&](const std::string& msg) {
    std::string key;
    const YAML::Mark m = mark_of_named_param(msg, marks, at, &key);
    throw InputError(where(sc.file, m) + ": controller" + (key.empty() ? "" : "." + key) + ": " + msg);
  };
  const struct {
    control::ParamId id;
    const char* key;
    int plant_id;
    const char* what;
  } nodes[] = {
      {control::ParamId::nodes_gs, "nodes.ground_station", plant_ids.ground_station, "ground station"},
      {control::ParamId::nodes_imu, "nodes.imu", plant_ids.imu, "IMU"},
      {control::ParamId::nodes_mocap, "nodes.mocap", plant_ids.mocap, "mocap bridge"},
      {control::ParamId::nodes_esc_base, "nodes.esc_base", plant_ids.esc_first, "ESC 0"}};
  for (const auto& n : nodes)
    if (static_cast<int>(sc.params.get(n.id)) != n.plant_id)
      fail("parameter '" + std::string(n.key) + "' is " +
           std::to_string(static_cast<int>(sc.params.get(n.id))) + ", but the run's " + n.what + " is node " +
           std::to_string(n.plant_id) +
           " (the plant's node IDs are fixed; the controller would not hear it)");
  control::ControllerConfig config;
  try {
    config = control::make_config(sc.params);
  } catch (const std::exception& e) {
    fail(e.what());
  }
  try {
    controller_node::NodeOptions o;
    o.node_id = plant_ids.controller;
    const controller_node::ControllerNode probe(o, config);
  } catch (const std::exception& e) {
    fail(e.what());
  }
}

std::pair<int64_t, int64_t> read_window(MapReader& e, int64_t duration_us) {
  if (!e.has("window_s")) return {0, duration_us};
  YAML::Node w = e.node("window_s");
  const std::string path = e.path_of("window_s");
  if (!w.IsSequence() || w.size() != 2) e.fail("window_s", "expected [t0, t1] in seconds");
  const double d = static_cast<double>(duration_us) / 1e6;
  const double t0 = read_number(w[0], e.file(), path + "[0]", 0.0, d);
  const double t1 = read_number(w[1], e.file(), path + "[1]", 0.0, d);
  if (!(t1 > t0)) e.fail("window_s", "t1 must be after t0");
  return {to_us(t0), to_us(t1)};
}

/// An expectation's metric must be a built-in metric or a signal the run records: refused at its
/// line, with the closest name.
void check_metric_exists(MapReader& e, const std::string& metric, const std::vector<std::string>& signals) {
  if (is_builtin_metric(metric) || std::find(signals.begin(), signals.end(), metric) != signals.end()) return;
  std::vector<std::string_view> names;
  for (const MetricDef& m : metric_registry()) names.push_back(m.name);
  names.insert(names.end(), signals.begin(), signals.end());
  const std::string near = plant::closest_name(metric, names);
  e.fail("metric",
         "no built-in metric or signal '" + metric + "' in this run" +
             (near.empty() ? std::string() : "; did you mean '" + near + "'?") +
             " (metrics: docs/reference.md; signals: the telemetry.csv columns and bus signals of this "
             "scenario, docs/signals.md)");
}

Expectation read_expectation(const YAML::Node& n, const std::string& file, const std::string& path,
                             int64_t duration_us, const std::vector<std::string>& signals) {
  MapReader e(n, file, path);
  e.only(scenario_keys_under("expect[]"));
  Expectation x;
  x.where = where(file, n);
  if (e.has("metric") && e.has("counter"))
    e.fail("counter", "an expectation names either a metric or a counter");
  if (e.has("counter")) {
    x.counter = e.required_string("counter");
    const auto dot = x.counter.find('.');
    const std::string root = x.counter.substr(0, dot);
    if (dot == std::string::npos || dot + 1 == x.counter.size() ||
        (root != "plant" && root != "controller" && root != "bus"))
      e.fail(
          "counter",
          "a counter path starts with plant., controller. or bus. (the processes' reports, the bus summary)");
    for (const char* k : {"stat", "window_s", "reason", "action", "fault"})
      if (e.has(k)) e.fail(k, std::string("'") + k + "' does not apply to a counter");
  } else {
    x.metric = e.required_string("metric");
    if (x.metric.empty()) e.fail("metric", "must not be empty");
    check_metric_exists(e, x.metric, signals);
  }
  if (e.has("equals")) {
    const YAML::Node q = e.node("equals");
    if (q.IsScalar() && q.Tag() != "!" && !q.Scalar().empty() &&
        (std::isdigit(static_cast<unsigned char>(q.Scalar()[0])) || q.Scalar()[0] == '-')) {
      const ScenarioKey& eq = numeric_key("expect[].equals");
      x.equals = read_number(q, file, e.path_of("equals"), eq.min, eq.max);
    } else if (q.IsScalar()) {
      x.equals_counter = q.Scalar();
      const std::string root = x.equals_counter.substr(0, x.equals_counter.find('.'));
      if (root != "plant" && root != "controller" && root != "bus")
        e.fail("equals", "a number, or a counter path starting with plant., controller. or bus.");
    } else {
      e.fail("equals", "a number, or a counter path");
    }
    for (const char* k : {"min", "max", "near"})
      if (e.has(k)) e.fail("equals", std::string("give either equals or ") + k + ", not both");
  }
  const bool failsafe_metric = x.metric == "failsafe_delay";
  if (e.has("reason")) {
    if (!failsafe_metric) e.fail("reason", "'reason' belongs to metric failsafe_delay");
    // The controller's reasons, by its own names (hil/control/failsafe.hpp).
    x.reason = e.required_string("reason");
    if (!failsafe_reason_code(x.reason)) {
      std::string list;
      for (const control::FailsafeReason r : control::kFailsafeReasons)
        list += (list.empty() ? "" : ", ") + std::string(control::reason_name(r));
      e.fail("reason", "must be one of " + list + " (got '" + x.reason + "')");
    }
  }
  if (e.has("action")) {
    if (!failsafe_metric) e.fail("action", "'action' belongs to metric failsafe_delay");
    // The actions of the wire's table (hil/dronecan/failsafe_codes.hpp).
    x.action = e.required_string("action");
    if (!failsafe_action_code(x.action))
      e.fail("action", "must be one of " + failsafe_action_names() + " (got '" + x.action + "')");
  }
  if (failsafe_metric && x.reason.empty() && x.action.empty())
    e.fail("metric",
           "failsafe_delay needs a reason (imu_silence, ...) or an action (" + failsafe_action_names() + ")");
  if (e.has("fault")) {
    if (!fault_relative(x.metric))
      e.fail("fault", "'fault' belongs to the metrics measured from a fault (failsafe_delay, ...)");
    const ScenarioKey& f = numeric_key("expect[].fault");
    x.fault = static_cast<std::size_t>(
        e.required_int("fault", static_cast<int64_t>(f.min), static_cast<int64_t>(f.max)));
  }
  if (e.has("stat")) {
    const std::string s = e.required_enum("stat", {"mean", "max", "min", "final", "std", "rms", "max_abs"});
    x.stat = *parse_stat(s);
    x.stat_given = true;
    if (is_builtin_metric(x.metric))
      e.fail("stat", "'" + x.metric + "' is a built-in metric: it takes no stat (stat is for signals)");
  }
  std::tie(x.t0_us, x.t1_us) = read_window(e, duration_us);
  x.min = maybe_number_key(e, "min");
  x.max = maybe_number_key(e, "max");
  x.near = maybe_number_key(e, "near");
  if (x.near) {
    if (!e.has("tol")) e.fail("near", "'near' needs 'tol' (absolute, or a fraction with relative: true)");
    const ScenarioKey& tol = numeric_key("expect[].tol");
    x.tol = e.required_number("tol", tol.min, tol.max);
    x.relative = e.optional_bool("relative", false);
    if (x.relative && *x.near == 0.0) e.fail("relative", "a relative tolerance needs near != 0");
    if (x.min || x.max) e.fail("near", "give either near/tol or min/max, not both");
  } else {
    if (e.has("tol")) e.fail("tol", "'tol' belongs with 'near'");
    if (e.has("relative")) e.fail("relative", "'relative' belongs with 'near'");
  }
  if (!x.min && !x.max && !x.near && !x.equals && x.equals_counter.empty())
    e.fail("", "an expectation needs a bound: max, min, near with tol, or equals");
  if (x.min && x.max && *x.min > *x.max) e.fail("min", "min is above max");
  x.name = e.optional_string("name", "");
  if (x.name.empty())
    x.name = !x.counter.empty() ? x.counter
                                : x.metric + (x.stat_given ? std::string(" ") + to_string(x.stat) : "");
  e.finish();
  return x;
}

/// The scenario's faults: every kind is parsed and checked by the plant's own fault parser
/// (plant_app/fault_spec.hpp), so the harness and hil-plant agree on the schema to the letter.
void read_faults(const YAML::Node& root, const std::string& text, const std::string& file, Scenario& sc) {
  try {
    sc.faults = plant_app::parse_fault_list(root["faults"], file, sc.world.duration_us);
    plant_app::WorldShape shape;
    shape.walls = static_cast<int>(sc.world.walls.size());
    for (const auto& w : sc.world.walls) shape.wall_has_sensor.push_back(w.ft_sensor.has_value());
    shape.hand_sensor = sc.world.hand_ft.has_value();
    shape.dt_us = sc.world.dt_us;
    plant_app::check_against_world(sc.faults, shape);
  } catch (const plant_app::FaultSpecError& e) {
    throw InputError(e.what());
  }
  for (std::size_t i = 0; i < sc.faults.entries.size(); ++i) {
    const plant_app::FaultEntry& e = sc.faults.entries[i];
    if (e.kind != plant_app::FaultKind::kProcess) continue;
    ProcessFault pf;
    pf.at_us = e.at_us;
    pf.process = e.process.process == plant_app::ProcessName::kController ? "controller" : "plant";
    pf.signal = e.process.signal;
    pf.signal_name = e.process.signal_name;
    pf.where = e.where;
    pf.index = i;
    sc.process_faults.push_back(pf);
  }
  if (sc.faults.has_plant_faults()) sc.faults_text = text;  // hil-plant reads its `faults` key
}

/// Scripted times (ground-station commands, push starts) must fall inside the run.
void check_times_in_duration(const YAML::Node& root, const std::string& file, const plant::World& w) {
  const double d = static_cast<double>(w.duration_us) / 1e6;
  auto check = [&](const char* list, std::size_t i, int64_t t_us, std::initializer_list<const char*> keys) {
    if (t_us >= 0 && t_us <= w.duration_us) return;
    YAML::Node at = root[list][i];
    std::string key = "t";
    for (const char* k : keys)
      if (at[k]) {
        at = at[k];
        key = k;
        break;
      }
    throw InputError(where(file, at) + ": " + list + "[" + std::to_string(i) + "]." + key + ": at " +
                     std::to_string(static_cast<double>(t_us) / 1e6) + " s, outside the run (duration_s " +
                     std::to_string(d) + ")");
  };
  for (std::size_t i = 0; i < w.ground_station.size(); ++i)
    check("ground_station", i, w.ground_station[i].t_us, {"t_s", "t_us"});
  for (std::size_t i = 0; i < w.pushes.size(); ++i)
    check("pushes", i, w.pushes[i].start_us, {"start_s", "start_us"});
}

}  // namespace

std::span<const std::string_view> scenario_harness_keys() {
  return harness_keys();
}

std::vector<std::string> run_signal_names(const Scenario& sc) {
  // The plant's truth columns (its telemetry header for this world), then the bus signals.
  std::vector<std::string> out;
  const std::string header = plant_app::TelemetryWriter::make_header(sc.world);
  for (std::size_t a = 0; a <= header.size();) {
    std::size_t b = header.find(',', a);
    if (b == std::string::npos) b = header.size();
    if (const std::string c = header.substr(a, b - a); c != "t_s") out.push_back(c);
    a = b + 1;
  }
  const std::vector<std::string> bus = bus_signal_names(sc);
  out.insert(out.end(), bus.begin(), bus.end());
  return out;
}

std::vector<std::string> plant_setup_args(const Scenario& sc, bool external_gcs) {
  std::vector<std::string> a;
  for (std::string_view k : harness_keys()) a.insert(a.end(), {"--world-skip-key", std::string(k)});
  a.insert(a.end(), {"--world-dir", sc.dir_abs});
  a.insert(a.end(), {"--seed", std::to_string(sc.world.seed)});
  char stall[32];
  std::snprintf(stall, sizeof stall, "%.3f", sc.harness.stall_timeout_s);
  a.insert(a.end(), {"--stall-timeout", stall});
  if (sc.mode == RunMode::kRealtime) a.emplace_back("--realtime");
  if (sc.harness.telemetry_period_us > 0)
    a.insert(a.end(), {"--telemetry-every-us", std::to_string(sc.harness.telemetry_period_us)});
  if (external_gcs)
    a.insert(a.end(), {"--disable-node", std::to_string(plant_app::NodeIds{}.ground_station)});
  if (sc.buses.bitrate != 0 && sc.buses.vehicle == "simbus")
    a.insert(a.end(), {"--latency-from-stamps", "--bitrate",
                       std::to_string(std::min<uint32_t>(sc.buses.bitrate, 1000000))});
  return a;
}

void check_plant_setup(const Scenario& sc, const std::vector<std::string>& extra_args) {
  // The run always names an instrument bus (the vehicle bus itself when they are shared): the F/T
  // nodes exist either way.
  std::vector<std::string> args{"hil-plant",
                                "--world",
                                sc.file,
                                "--bus",
                                "simbus:vehicle",
                                "--instrument-bus",
                                sc.buses.instrument == "vehicle" ? "simbus:vehicle" : "simbus:instrument"};
  const std::vector<std::string> setup = plant_setup_args(sc, false);
  args.insert(args.end(), setup.begin(), setup.end());
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  std::vector<const char*> argv;
  for (const std::string& x : args) argv.push_back(x.c_str());
  try {
    const std::optional<plant_app::Options> o =
        plant_app::parse_options(static_cast<int>(argv.size()), argv.data());
    if (!o) return;
    std::optional<plant_app::FaultPlan> faults;
    if (sc.faults.has_plant_faults()) faults = sc.faults;
    const plant_app::RunConfig c = plant_app::make_run_config(*o, sc.world, std::move(faults));
    plant_app::check_setup(c, o->instrument_bus.has_value());
  } catch (const plant_app::ConfigError& e) {
    // The plant's set-up messages name a flag or "file:line:col: key" already; a message about a
    // flag that names a world key (physics.dt_us) is reported at that key.
    const std::string msg = e.what();
    if (msg.rfind(sc.file + ":", 0) == 0) throw InputError(msg);
    std::string at = sc.file;
    std::string key;
    const YAML::Node root = load_yaml_text(sc.world_text, sc.file);
    for (std::size_t i = 0; i < msg.size() && key.empty(); ++i) {
      if (!std::islower(static_cast<unsigned char>(msg[i])) ||
          (i > 0 &&
           (std::isalnum(static_cast<unsigned char>(msg[i - 1])) || msg[i - 1] == '-' || msg[i - 1] == '_')))
        continue;
      std::size_t j = i;
      while (j < msg.size() &&
             (std::isalnum(static_cast<unsigned char>(msg[j])) || msg[j] == '_' || msg[j] == '.'))
        ++j;
      while (j > i && msg[j - 1] == '.') --j;
      const std::string cand = msg.substr(i, j - i);
      if (cand.find('.') == std::string::npos) continue;
      YAML::Node n = root;
      YAML::Node k;
      bool found = true;
      for (std::size_t a = 0; a <= cand.size() && found;) {
        std::size_t b = cand.find('.', a);
        if (b == std::string::npos) b = cand.size();
        const std::string part = cand.substr(a, b - a);
        found = false;
        if (n.IsMap())
          for (const auto& kv : n)
            if (kv.first.IsScalar() && kv.first.Scalar() == part) {
              k = kv.first;
              n = kv.second;
              found = true;
              break;
            }
        a = b + 1;
      }
      if (found && k.IsDefined()) {
        at = where(sc.file, k);
        key = cand + ": ";
      }
    }
    throw InputError(at + ": " + key + "hil-plant would refuse the run: " + msg);
  }
}

Scenario parse_scenario(const std::string& text, const std::string& file, const std::string& dir,
                        const ScenarioOverrides& overrides) {
  const YAML::Node root = load_yaml_text(text, file);
  if (!root.IsMap())
    throw InputError(where(file, root) + ": a scenario is a mapping of keys (name, duration_s, ...)");
  for (const auto& kv : root)
    if (!kv.first.IsScalar())
      throw InputError(where(file, kv.first) + ": top-level keys must be plain names");
  Scenario sc;
  sc.file = file;
  sc.dir = dir;
  {
    std::error_code ec;
    const std::filesystem::path abs = std::filesystem::absolute(dir, ec);
    sc.dir_abs = ec ? dir : abs.lexically_normal().string();
  }

  // The world part first: the plant's own loader reads the same text, skipping the harness's keys,
  // so an error in any world key names this file, line and column, and the run's hil-plant reads
  // the very same text (world.yaml in the run folder is a copy of this file).
  sc.world_text = text;
  try {
    sc.world = plant::parse_world(text, file, dir, harness_keys());
  } catch (const plant::WorldFileError& e) {
    throw InputError(e.what());
  }
  if (sc.world.duration_us <= 0) {
    // At the key that gave it (0, or a number that rounds to 0 us), else at the top of the file.
    for (const auto& kv : root) {
      const std::string& k = kv.first.Scalar();
      if ((k == "duration_s" || k == "duration_us") && kv.second.IsScalar())
        throw InputError(where(file, input::value_mark(kv.first, kv.second)) + ": " + k +
                         ": a scenario needs a duration > 0, got " + kv.second.Scalar());
    }
    throw InputError(where(file, root) + ": duration_s: missing: a scenario needs a duration > 0");
  }
  if (overrides.seed) sc.world.seed = *overrides.seed;
  check_times_in_duration(root, file, sc.world);

  MapReader top(root, file, "");
  for (const auto& kv : root) {
    const std::string& k = kv.first.Scalar();
    if (std::find(harness_keys().begin(), harness_keys().end(), k) == harness_keys().end()) (void)top.node(k);
  }
  sc.name = top.required_string("name");
  if (!valid_name(sc.name))
    top.fail("name", "use 1..64 characters of [A-Za-z0-9_.-] (it names the run folder)");
  sc.description = top.optional_string("description", "");
  sc.mode = top.optional_enum("mode", "lockstep", {"lockstep", "realtime"}) == "realtime"
                ? RunMode::kRealtime
                : RunMode::kLockstep;
  if (overrides.mode) sc.mode = *overrides.mode;
  read_buses(top, sc);
  if (overrides.vehicle_bus) sc.buses.vehicle = *overrides.vehicle_bus;
  if (overrides.instrument_bus) sc.buses.instrument = *overrides.instrument_bus;
  for (const auto& o : {overrides.vehicle_bus, overrides.instrument_bus}) {
    if (!o || *o == "simbus" || *o == "vehicle") continue;
    try {
      bus::check_bus_uri(*o);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--bus: ") + e.what());
    }
  }
  read_harness(top, sc);
  if (overrides.controller && !parse_controller_choice(*overrides.controller, sc.harness))
    throw InputError("--controller: '" + *overrides.controller +
                     "' is not spawn, external or external=NODE_ID (NODE_ID 1..127)");
  std::map<std::string, YAML::Mark> param_marks;
  const YAML::Mark controller_at = top.has("controller") ? top.value_mark("controller") : root.Mark();
  if (top.has("controller"))
    read_controller_overrides(top.node("controller"), controller_at, file, "", sc, param_marks);
  check_controller_setup(sc, param_marks, controller_at);
  if (top.has("faults")) {
    (void)top.node("faults");
    read_faults(root, text, file, sc);
  }
  if (top.has("expect")) {
    const YAML::Mark expect_at = top.key_mark("expect");
    const std::vector<std::string> signals = run_signal_names(sc);
    for (const auto& [n, path] : read_sequence(top.node("expect"), file, "expect", &expect_at)) {
      sc.expect.push_back(read_expectation(n, file, path, sc.world.duration_us, signals));
      const Expectation& x = sc.expect.back();
      if (fault_relative(x.metric) && x.fault >= sc.faults.entries.size())
        throw InputError(x.where + ": " + path + ": metric " + x.metric + " is measured from fault " +
                         std::to_string(x.fault) + ", but the scenario has " +
                         std::to_string(sc.faults.entries.size()) + " fault(s)");
    }
  }
  top.finish();
  check_external_controller(root, file, sc);
  // Everything hil-plant checks at set-up, on the arguments the run gives it.
  check_plant_setup(sc, {});
  return sc;
}

Scenario load_scenario(const std::string& path, const ScenarioOverrides& overrides) {
  const std::string text = read_input_text(path, "scenario file");
  return parse_scenario(text, path, overrides.base_dir ? *overrides.base_dir : dir_of(path), overrides);
}

bool parse_controller_choice(std::string_view text, HarnessOptions& h) {
  if (text == "spawn") {
    h.external_controller = false;
    return true;
  }
  if (text == "external") {
    h.external_controller = true;
    h.controller_node = 10;
    return true;
  }
  constexpr std::string_view kPrefix = "external=";
  if (!text.starts_with(kPrefix)) return false;
  const std::string_view n = text.substr(kPrefix.size());
  int id = 0;
  const auto r = std::from_chars(n.data(), n.data() + n.size(), id);
  if (n.empty() || r.ec != std::errc() || r.ptr != n.data() + n.size() || id < 1 || id > 127) return false;
  h.external_controller = true;
  h.controller_node = static_cast<uint8_t>(id);
  return true;
}

std::string params_yaml(const control::ParamValues& values) {
  return control::params_yaml_text(values, "Controller parameters of this run, written by hil run.");
}

}  // namespace hil::harness
