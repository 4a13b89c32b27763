#include "sweep/expand.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "hil/json/json.hpp"
#include "scenario.hpp"
#include "yaml_reader.hpp"

namespace hil::harness::sweep {
namespace {

namespace fs = std::filesystem;

std::string sanitize(const std::string& s) {
  std::string o;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '-' || c == '_';
    o += ok ? c : '_';
  }
  return o;
}

std::string dir_of(const std::string& path) {
  const auto p = fs::path(path).parent_path();
  return p.empty() ? std::string(".") : p.string();
}

/// Splits a loader message "FILE:L:C: rest" (FILE = `file`) into rest; returns the whole message
/// when it does not start that way.
std::string strip_location(const std::string& msg, const std::string& file) {
  if (msg.rfind(file + ":", 0) != 0) return msg;
  std::size_t i = file.size() + 1;
  for (int field = 0; field < 2; ++field) {
    const std::size_t b = i;
    while (i < msg.size() && msg[i] >= '0' && msg[i] <= '9') ++i;
    if (i == b || i >= msg.size() || msg[i] != ':') return msg.substr(file.size() + 1);
    ++i;
  }
  if (i < msg.size() && msg[i] == ' ') ++i;
  return msg.substr(i);
}

/// The key path a loader message names ("controller.vm.x.stiffness: must be ..."), if any.
std::optional<KeyPath> message_key(const std::string& rest) {
  const auto c = rest.find(": ");
  if (c == std::string::npos) return std::nullopt;
  try {
    return parse_key_path(rest.substr(0, c));
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

/// How far two paths agree, in steps.
std::size_t common_steps(const KeyPath& a, const KeyPath& b) {
  std::size_t n = 0;
  while (n < a.steps.size() && n < b.steps.size()) {
    const PathStep& x = a.steps[n];
    const PathStep& y = b.steps[n];
    if (x.kind != y.kind || x.key != y.key || x.index != y.index || x.value != y.value) break;
    ++n;
  }
  return n;
}

struct Applied {
  const KeyPath* key;
  std::string where;  ///< sweep file location to blame
  std::string path;   ///< sweep key path to blame
  std::string value;  ///< value text
};

std::string values_of(const SweepRun& r) {
  std::string s;
  for (const auto& v : r.values)
    s += (s.empty() ? "" : ", ") + v.param->label + " = " + value_text(v.value());
  return s.empty() ? "seed " + std::to_string(r.seed) : s + ", seed " + std::to_string(r.seed);
}

// The base scenario's tree, as every run starts from it.
struct Base {
  std::string path;
  std::string dir;
  YAML::Node tree;
  std::size_t expect_count = 0;  ///< expectations of the base (the sweep's come after them)
};

// "base.yaml:41:1: walls": the deepest key of `key` that the base scenario has, with its location.
std::string base_key_location(const Base& base, const KeyPath& key) {
  const auto [node, steps] = deepest_existing(base.tree, key);
  if (steps == 0 || node.Mark().line < 0) return base.path + " has no " + key.prefix(1);
  return where(base.path, node) + ": " + key.prefix(steps);
}

// The sweep's set: entries and the run's parameter values, applied to `tree`; what was applied.
std::vector<Applied> apply_values(const SweepSpec& spec, const Base& base, const SweepRun& run,
                                  YAML::Node& tree) {
  std::vector<Applied> applied;
  for (const auto& e : spec.set) {
    try {
      set_node(tree, e.key, e.value);
    } catch (const std::invalid_argument& why) {
      throw InputError(e.where + ": " + e.path + ": " + why.what() + " (" + base_key_location(base, e.key) +
                       ")");
    }
    applied.push_back({&e.key, e.where, e.path, value_text(e.value)});
  }
  for (const auto& v : run.values) {
    const ParamSpec& p = *v.param;
    try {
      set_node(tree, p.key, v.value());
    } catch (const std::invalid_argument& why) {
      throw InputError(p.where + ": " + p.path + ".key: " + why.what() + " (" +
                       base_key_location(base, p.key) + ")");
    }
    applied.push_back(
        {&p.key, p.value_where[v.value_index], p.value_path[v.value_index], value_text(v.value())});
  }
  return applied;
}

// The sweep's expectations, after the base's.
void append_expectations(const SweepSpec& spec, YAML::Node& tree) {
  if (!spec.expect.IsSequence()) return;
  YAML::Node list = tree["expect"];
  if (!list.IsDefined() || list.IsNull()) {
    tree["expect"] = YAML::Node(YAML::NodeType::Sequence);
    list.reset(tree["expect"]);
  }
  if (!list.IsSequence())
    throw InputError(spec.expect_where + ": sweep.expect: the base scenario's expect is not a list");
  for (const auto& e : spec.expect) list.push_back(YAML::Clone(e));
}

// The bus a run would share with parallel runs ("" = none). simbus buses, named or not, live in the
// run's own scope (HIL_SIMBUS_SCOPE); any other URI (vcan0, socketcan:can0) is a kernel interface
// that parallel runs would share.
std::string shared_bus_of(const Scenario& sc) {
  auto shared = [](const std::string& b) {
    return b != "simbus" && b != "vehicle" && b.rfind("simbus:", 0) != 0;
  };
  // One controller process serves the runs one after the other.
  if (sc.harness.external_controller)
    return sc.buses.vehicle + " (an external controller, node " + std::to_string(sc.harness.controller_node) +
           ")";
  if (shared(sc.buses.vehicle)) return sc.buses.vehicle;
  if (shared(sc.buses.instrument)) return sc.buses.instrument;
  return "";
}

// A run's scenario refused: the error again, naming the sweep entry to blame (the one whose key
// path agrees longest with the key in the message) and the base scenario's key.
[[noreturn]] void blame_invalid_run(const SweepSpec& spec, const Base& base, const SweepRun& run,
                                    const std::vector<Applied>& applied, const InputError& e) {
  const std::string rest = strip_location(e.what(), spec.base_path);
  const auto key = message_key(rest);
  const Applied* blame = nullptr;
  std::size_t best = 0;
  if (key)
    for (const auto& a : applied) {
      const std::size_t c = common_steps(*a.key, *key);
      if (c == a.key->steps.size() || c == key->steps.size())  // one contains the other
        if (c >= best) {
          best = c;
          blame = &a;
        }
    }
  std::string sweep_loc;
  if (blame != nullptr) {
    sweep_loc = blame->where + ": " + blame->path + ": " + blame->key->text + " = " + blame->value +
                " makes run " + run.id + " invalid";
  } else if (key && common_steps(*key, parse_key_path("expect")) == 1 && key->steps.size() > 1 &&
             key->steps[1].kind == PathStep::Kind::kIndex && key->steps[1].index >= base.expect_count) {
    const std::size_t k = key->steps[1].index - base.expect_count;
    sweep_loc = spec.expect_item_where.at(k) + ": sweep.expect[" + std::to_string(k) + "]: run " + run.id +
                " is invalid";
    throw InputError(sweep_loc + ": in the expectations the sweep adds: " + rest);
  } else if (!applied.empty()) {
    sweep_loc = applied.back().where + ": " + applied.back().path + ": run " + run.id + " (" +
                values_of(run) + ") is invalid";
  } else {
    sweep_loc = spec.file + ": run " + run.id + " is invalid";
  }
  // The base scenario's key, where the base has it (else the nearest key above it that it has).
  std::string base_loc = spec.base_path;
  if (key) {
    const auto [node, steps] = deepest_existing(base.tree, *key);
    if (steps > 0 && node.Mark().line >= 0) {
      base_loc = where(spec.base_path, node);
      if (steps < key->steps.size())
        base_loc += " (" + key->prefix(steps) + "; the base has no " + key->text + ")";
    } else {
      base_loc += " (the base has no " + key->text + ")";
    }
  }
  throw InputError(sweep_loc + ": " + base_loc + ": " + rest);
}

// One run's scenario text (the base with the run's values, its seed and the sweep's expectations),
// validated as a scenario; its shared bus.
void build_run(const SweepSpec& spec, const Base& base, SweepRun& run) {
  YAML::Node tree = YAML::Clone(base.tree);
  const std::vector<Applied> applied = apply_values(spec, base, run, tree);
  tree["seed"] = std::to_string(run.seed);
  append_expectations(spec, tree);
  std::string header = "# Run " + run.id + " of sweep " + spec.name + " (base scenario " + spec.base +
                       "): " + values_of(run) +
                       ".\n# Written by hil sweep; relative paths resolve against the base " +
                       "scenario's folder (hil run --scenario-dir).\n";
  run.scenario_text = header + emit_yaml(tree);
  try {
    run.shared_bus = shared_bus_of(parse_scenario(run.scenario_text, spec.base_path, base.dir));
  } catch (const InputError& e) {
    blame_invalid_run(spec, base, run, applied, e);
  }
}

}  // namespace

std::string id_text(const YAML::Node& v) {
  double x = 0;
  if (scalar_number(v, x)) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", x);
    std::string s;
    for (const char* p = b; *p; ++p)
      if (*p != '+') s += *p;
    return s;
  }
  if (v.IsScalar()) {
    const std::string s = sanitize(v.Scalar());
    return s.size() <= 20 ? s : "";
  }
  if (v.IsSequence() && v.size() > 0 && v.size() <= 4) {
    std::string s;
    for (const auto& e : v) {
      if (!e.IsScalar()) return "";
      const std::string t = id_text(e);
      if (t.empty()) return "";
      s += (s.empty() ? "" : "_") + t;
    }
    return s.size() <= 24 ? s : "";
  }
  return "";
}

std::string fnv1a_hex(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

std::vector<SweepRun> expand_runs(const SweepSpec& spec, uint64_t base_seed) {
  // Combinations: per group, which value index.
  std::vector<std::vector<std::size_t>> combos;
  if (spec.groups.empty()) {
    combos.emplace_back();
  } else if (spec.combine == Combine::kZip) {
    for (std::size_t k = 0; k < spec.groups.front().size(); ++k) combos.emplace_back(spec.groups.size(), k);
  } else {
    double total = 1;
    for (const auto& g : spec.groups) total *= static_cast<double>(g.size());
    if (total > static_cast<double>(kMaxRuns))
      throw InputError(spec.file + ": sweep.parameters: the grid has " + shortest(total) +
                       " combinations (at most " + std::to_string(kMaxRuns) + " runs)");
    std::vector<std::size_t> digit(spec.groups.size(), 0);
    for (;;) {
      combos.push_back(digit);
      std::size_t g = spec.groups.size();
      while (g > 0) {
        --g;
        if (++digit[g] < spec.groups[g].size()) break;
        digit[g] = 0;
        if (g == 0) {
          g = spec.groups.size();  // overflowed the slowest digit: done
          break;
        }
      }
      if (g == spec.groups.size()) break;
    }
  }
  const std::vector<uint64_t> seeds = spec.seeds.empty() ? std::vector<uint64_t>{base_seed} : spec.seeds;
  const double total = static_cast<double>(combos.size()) * static_cast<double>(seeds.size()) * spec.repeat;
  if (total > static_cast<double>(kMaxRuns))
    throw InputError(spec.file + ": sweep: expands to " + shortest(total) + " runs (at most " +
                     std::to_string(kMaxRuns) + ")");
  const std::size_t n = static_cast<std::size_t>(total);
  int width = 4;
  for (std::size_t x = n > 0 ? n - 1 : 0; x >= 10000; x /= 10) ++width;
  std::vector<SweepRun> runs;
  runs.reserve(n);
  for (const auto& combo : combos)
    for (const uint64_t seed : seeds)
      for (int r = 0; r < spec.repeat; ++r) {
        SweepRun run;
        run.index = runs.size();
        run.seed = seed;
        run.repeat_index = r;
        char b[32];
        std::snprintf(b, sizeof b, "%0*zu", width, run.index);
        run.id = b;
        for (std::size_t g = 0; g < spec.groups.size(); ++g)
          for (const auto& m : spec.groups[g].members) {
            run.values.push_back({&m, combo[g]});
            std::string t = id_text(m.values[combo[g]]);
            if (t.empty()) t = std::string("v").append(std::to_string(combo[g]));
            run.id += "-" + m.label + t;
          }
        run.id += "-seed" + std::to_string(seed);
        if (spec.repeat > 1) run.id += "-r" + std::to_string(r);
        runs.push_back(std::move(run));
      }
  return runs;
}

Expansion expand_sweep(const SweepSpec& spec) {
  Expansion ex;
  // The base alone first: an error in it is the base's, not the sweep's.
  Scenario base_scenario;
  try {
    base_scenario = load_scenario(spec.base_path);
  } catch (const InputError& e) {
    throw InputError(spec.base_where + ": sweep.base: the base scenario is invalid: " + e.what());
  }
  ex.base_seed = base_scenario.world.seed;
  Base base;
  base.path = spec.base_path;
  base.tree = load_yaml_file(spec.base_path);
  const YAML::Node base_expect = base.tree["expect"];
  base.expect_count = base_expect.IsDefined() && base_expect.IsSequence() ? base_expect.size() : 0;
  ex.runs = expand_runs(spec, ex.base_seed);
  base.dir = dir_of(spec.base_path);
  std::string fp_input;
  for (SweepRun& run : ex.runs) {
    build_run(spec, base, run);
    fp_input += run.id + "\n" + run.scenario_text + '\0';
  }
  fp_input += json::text(checks_json(spec.checks)) + "plot " + spec.plot.axis + " " + spec.plot.force + "\n";
  ex.fingerprint = fnv1a_hex(fp_input);
  return ex;
}

}  // namespace hil::harness::sweep
