#include "scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "hil/plant/world_file.hpp"

namespace hil::harness {
namespace {

constexpr std::array<std::string_view, 8> kHarnessKeys{"name",   "description", "mode",   "buses",
                                                       "controller", "expect",  "faults", "harness"};

constexpr std::array<MetricInfo, 10> kMetrics{{
    {"contact_force_error", "-",
     "relative error of the mean wall F/T normal force against the closed form (K_p^r/K_p^v)|f_v|"},
    {"contact_force", "N", "mean wall F/T normal force (the force the vehicle applies to the wall)"},
    {"peak_contact_force", "N", "largest wall F/T normal force"},
    {"max_penetration", "m", "largest penetration into the wall with the F/T sensor (any wall without one; plant truth)"},
    {"contact_losses", "-", "times the contact opened after first being made (plant truth)"},
    {"settling_time", "s", "from first contact until the wall force stays within 5% of its final mean"},
    {"force_estimate_error", "N", "RMS of the controller's estimated contact force minus the wall F/T"},
    {"rest_displacement", "m", "displacement of the vehicle along the push, from before it to the end"},
    {"rest_displacement_error", "-", "relative error of rest_displacement against the closed form"},
    {"position_error", "m", "RMS distance of the vehicle from the commanded reference"},
}};

std::string dir_of(const std::string& path) {
  const std::filesystem::path p(path);
  const auto parent = p.parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

/// Blanks the lines of the top-level harness keys (from a key's line to the line before the next
/// top-level key), so the remaining text is a plant world file with the scenario's line numbers.
std::string blank_harness_keys(const std::string& text, const YAML::Node& root) {
  std::vector<std::string> lines;
  {
    std::istringstream in(text);
    std::string l;
    while (std::getline(in, l)) lines.push_back(l);
  }
  // Top-level keys in document order with their first line (0-based).
  std::vector<std::pair<int, bool>> starts;  // (line, is harness key)
  for (const auto& kv : root) {
    const std::string& k = kv.first.Scalar();
    const bool harness = std::find(kHarnessKeys.begin(), kHarnessKeys.end(), k) != kHarnessKeys.end();
    starts.emplace_back(kv.first.Mark().line, harness);
  }
  std::sort(starts.begin(), starts.end());
  for (std::size_t i = 0; i < starts.size(); ++i) {
    if (!starts[i].second) continue;
    const int from = starts[i].first;
    const int to = i + 1 < starts.size() ? starts[i + 1].first : static_cast<int>(lines.size());
    for (int l = from; l < to && l < static_cast<int>(lines.size()); ++l) lines[static_cast<std::size_t>(l)].clear();
  }
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.';
  });
}

int64_t to_us(double s) { return static_cast<int64_t>(std::llround(s * 1e6)); }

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
  b.finish();
}

void read_harness(MapReader& top, Scenario& sc) {
  if (!top.has("harness")) return;
  MapReader h = top.map("harness");
  sc.harness.stall_timeout_s = h.optional_number("stall_timeout_s", sc.harness.stall_timeout_s, 0.1, 600.0);
  sc.harness.wall_timeout_s = h.optional_number("wall_timeout_s", 0.0, 0.0, 86400.0);
  sc.harness.telemetry_period_us = h.optional_int("telemetry_period_us", 0, 0, 1000000);
  h.finish();
}

/// controller: nested keys of the parameter table. Each leaf is checked here, at its own line.
void read_controller_overrides(const YAML::Node& node, const std::string& file, const std::string& prefix,
                               Scenario& sc) {
  if (!node.IsMap())
    throw InputError(where(file, node) + ": " + (prefix.empty() ? "controller" : "controller." + prefix) +
                     ": expected a mapping of controller parameters");
  for (const auto& kv : node) {
    const std::string key = prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
    const std::string path = "controller." + key;
    if (kv.second.IsMap()) {
      read_controller_overrides(kv.second, file, key, sc);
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
      throw InputError(where(file, kv.second) + ": " + path + ": must be one of " + std::string(s.unit));
    } else {
      v = read_number(kv.second, file, path, s.min, s.max);
    }
    const std::string why = control::check_value(s, v);
    if (!why.empty()) throw InputError(where(file, kv.second) + ": " + path + ": " + why);
    for (const auto& [k, _] : sc.param_overrides)
      if (k == key) throw InputError(where(file, kv.first) + ": " + path + ": given twice");
    sc.param_overrides.emplace_back(key, v);
    sc.params.set(*id, v);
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

Expectation read_expectation(const YAML::Node& n, const std::string& file, const std::string& path,
                             int64_t duration_us) {
  MapReader e(n, file, path);
  e.only({"name", "metric", "stat", "window_s", "min", "max", "near", "tol", "relative"});
  Expectation x;
  x.where = where(file, n);
  x.metric = e.required_string("metric");
  if (x.metric.empty()) e.fail("metric", "must not be empty");
  if (e.has("stat")) {
    const std::string s = e.required_enum("stat", {"mean", "max", "min", "final", "std", "rms", "max_abs"});
    x.stat = *parse_stat(s);
    x.stat_given = true;
    if (is_builtin_metric(x.metric))
      e.fail("stat", "'" + x.metric + "' is a built-in metric: it takes no stat (stat is for signals)");
  }
  std::tie(x.t0_us, x.t1_us) = read_window(e, duration_us);
  x.min = e.maybe_number("min", -1e12, 1e12);
  x.max = e.maybe_number("max", -1e12, 1e12);
  x.near = e.maybe_number("near", -1e12, 1e12);
  if (x.near) {
    if (!e.has("tol")) e.fail("near", "'near' needs 'tol' (absolute, or a fraction with relative: true)");
    x.tol = e.required_number("tol", 0.0, 1e12);
    x.relative = e.optional_bool("relative", false);
    if (x.relative && *x.near == 0.0) e.fail("relative", "a relative tolerance needs near != 0");
    if (x.min || x.max) e.fail("near", "give either near/tol or min/max, not both");
  } else {
    if (e.has("tol")) e.fail("tol", "'tol' belongs with 'near'");
    if (e.has("relative")) e.fail("relative", "'relative' belongs with 'near'");
  }
  if (!x.min && !x.max && !x.near) e.fail("", "an expectation needs a bound: max, min, or near with tol");
  if (x.min && x.max && *x.min > *x.max) e.fail("min", "min is above max");
  x.name = e.optional_string("name", "");
  if (x.name.empty()) x.name = x.metric + (x.stat_given ? std::string(" ") + to_string(x.stat) : "");
  e.finish();
  return x;
}

ProcessFault read_process_fault(const YAML::Node& n, const std::string& file, const std::string& path,
                                int64_t duration_us) {
  MapReader f(n, file, path);
  f.only({"at_s", "process", "signal"});
  ProcessFault pf;
  pf.where = where(file, n);
  pf.at_us = to_us(f.required_number("at_s", 0.0, static_cast<double>(duration_us) / 1e6));
  pf.process = f.required_enum("process", {"controller", "plant"});
  pf.signal_name = f.optional_enum("signal", "KILL", {"KILL", "SEGV", "ABRT", "TERM", "INT", "STOP"});
  const std::pair<const char*, int> sigs[] = {{"KILL", 9}, {"SEGV", 11}, {"ABRT", 6}, {"TERM", 15}, {"INT", 2}, {"STOP", 19}};
  for (const auto& [name, num] : sigs)
    if (pf.signal_name == name) pf.signal = num;
  f.finish();
  return pf;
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
  for (std::size_t i = 0; i < w.pushes.size(); ++i) check("pushes", i, w.pushes[i].start_us, {"start_s", "start_us"});
}

}  // namespace

std::span<const MetricInfo> builtin_metrics() { return kMetrics; }

bool is_builtin_metric(std::string_view name) {
  return std::any_of(kMetrics.begin(), kMetrics.end(), [&](const MetricInfo& m) { return m.name == name; });
}

Scenario parse_scenario(const std::string& text, const std::string& file, const std::string& dir,
                        const ScenarioOverrides& overrides) {
  const YAML::Node root = load_yaml_text(text, file);
  if (!root.IsMap()) throw InputError(where(file, root) + ": a scenario is a mapping of keys (name, duration_s, ...)");
  Scenario sc;
  sc.file = file;
  sc.dir = dir;

  // The world part first: the plant's loader validates its keys (and rejects unknown ones) with this
  // file's line numbers.
  sc.world_text = blank_harness_keys(text, root);
  try {
    sc.world = plant::parse_world(sc.world_text, file, dir);
  } catch (const plant::WorldFileError& e) {
    throw InputError(e.what());
  }
  if (sc.world.duration_us <= 0)
    throw InputError(where(file, root) + ": duration_s: a scenario needs a duration > 0 (duration_s)");
  if (overrides.seed) sc.world.seed = *overrides.seed;
  check_times_in_duration(root, file, sc.world);

  MapReader top(root, file, "");
  for (const auto& kv : root) {
    const std::string& k = kv.first.Scalar();
    if (std::find(kHarnessKeys.begin(), kHarnessKeys.end(), k) == kHarnessKeys.end()) (void)top.node(k);
  }
  sc.name = top.required_string("name");
  if (!valid_name(sc.name)) top.fail("name", "use 1..64 characters of [A-Za-z0-9_.-] (it names the run folder)");
  sc.description = top.optional_string("description", "");
  sc.mode = top.optional_enum("mode", "lockstep", {"lockstep", "realtime"}) == "realtime" ? RunMode::kRealtime
                                                                                          : RunMode::kLockstep;
  if (overrides.mode) sc.mode = *overrides.mode;
  read_buses(top, sc);
  if (overrides.vehicle_bus) sc.buses.vehicle = *overrides.vehicle_bus;
  if (overrides.instrument_bus) sc.buses.instrument = *overrides.instrument_bus;
  read_harness(top, sc);
  if (top.has("controller")) read_controller_overrides(top.node("controller"), file, "", sc);
  try {
    (void)control::make_config(sc.params);
  } catch (const std::exception& e) {
    throw InputError(where(file, top.node("controller")) + ": controller: " + e.what());
  }
  if (top.has("faults")) {
    for (const auto& [n, path] : read_sequence(top.node("faults"), file, "faults"))
      sc.process_faults.push_back(read_process_fault(n, file, path, sc.world.duration_us));
  }
  if (top.has("expect")) {
    for (const auto& [n, path] : read_sequence(top.node("expect"), file, "expect"))
      sc.expect.push_back(read_expectation(n, file, path, sc.world.duration_us));
  }
  top.finish();
  return sc;
}

Scenario load_scenario(const std::string& path, const ScenarioOverrides& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the scenario file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path, dir_of(path), overrides);
}

std::string params_yaml(const control::ParamValues& values) {
  // Nest "a.b.c" keys into maps, in table order.
  YAML::Node root(YAML::NodeType::Map);
  for (const control::ParamSpec& s : control::param_table()) {
    std::string_view key = s.key;
    std::vector<std::string> parts;
    for (std::size_t p; (p = key.find('.')) != std::string_view::npos; key.remove_prefix(p + 1))
      parts.emplace_back(key.substr(0, p));
    parts.emplace_back(key);
    std::vector<YAML::Node> chain{root};
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      YAML::Node next = chain.back()[parts[i]];
      if (!next.IsMap()) next = YAML::Node(YAML::NodeType::Map);
      chain.back()[parts[i]] = next;
      chain.push_back(chain.back()[parts[i]]);
    }
    const double v = values.get(s.id);
    if (s.kind == control::ParamKind::kReal) {
      std::ostringstream o;
      o.precision(17);
      o << v;
      chain.back()[parts.back()] = o.str();
    } else {
      chain.back()[parts.back()] = control::format_value(s, v);
    }
  }
  YAML::Emitter out;
  out << root;
  return std::string("# Controller parameters of this run, written by hil run.\n") + out.c_str() + "\n";
}

}  // namespace hil::harness
