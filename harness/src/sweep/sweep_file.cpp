#include "sweep/sweep_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "hil/plant/noise.hpp"
#include "yaml_reader.hpp"

namespace hil::harness::sweep {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxValues = 10000;  // values of one parameter

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}

bool valid_label(const std::string& s) {
  if (s.empty() || s.size() > 24) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

/// Column names of the report's table; a label may not take one.
bool reserved_label(const std::string& s) {
  for (const char* r : {"run_id", "sweep", "scenario", "seed", "pass", "end", "failed", "repeat"})
    if (s == r) return true;
  return false;
}

/// The default label: the last key of the path, with what a label may not hold replaced by '_'.
std::string default_label(const KeyPath& k) {
  std::string l;
  for (auto it = k.steps.rbegin(); it != k.steps.rend(); ++it)
    if (it->kind == PathStep::Kind::kKey) {
      l = it->key;
      break;
    }
  for (char& c : l)
    if (c == '-') c = '_';
  if (l.size() > 24) l.resize(24);
  return l;
}

YAML::Node number_node(double v) {
  return YAML::Node(shortest(v));
}

void read_range(MapReader& p, ParamSpec& ps) {
  MapReader r = p.map("range");
  r.only({"start", "stop", "step", "count", "scale"});
  const double start = r.required_number("start", -1e15, 1e15);
  const double stop = r.required_number("stop", -1e15, 1e15);
  const bool log = r.optional_enum("scale", "linear", {"linear", "log"}) == "log";
  if (r.has("step") == r.has("count")) r.fail("", "a range takes exactly one of step and count");
  std::vector<double> v;
  if (r.has("step")) {
    if (log) r.fail("step", "scale: log takes count, not step");
    const double step = r.required_number("step", -1e15, 1e15);
    if (step == 0.0) r.fail("step", "must not be 0");
    const double span = (stop - start) / step;
    if (span < -1e-9)
      r.fail("step", "goes away from stop (start " + shortest(start) + ", stop " + shortest(stop) + ")");
    const double n = std::floor(span + 1e-9) + 1.0;
    if (n > static_cast<double>(kMaxValues))
      r.fail("step", "gives " + shortest(n) + " values (at most " + std::to_string(kMaxValues) + ")");
    for (int k = 0; k < static_cast<int>(n); ++k) v.push_back(round_significant(start + k * step, 12));
  } else {
    const int64_t n = r.required_int("count", 2, static_cast<int64_t>(kMaxValues));
    if (log && (start <= 0.0 || stop <= 0.0)) r.fail("scale", "a log range needs start > 0 and stop > 0");
    for (int64_t k = 0; k < n; ++k) {
      const double f = static_cast<double>(k) / static_cast<double>(n - 1);
      double x = log ? start * std::pow(stop / start, f) : start + f * (stop - start);
      if (k == 0) x = start;
      if (k == n - 1) x = stop;
      v.push_back(round_significant(x, 12));
    }
  }
  r.finish();
  const std::string w = where(p.file(), p.yaml()["range"]);
  for (std::size_t k = 0; k < v.size(); ++k) {
    ps.values.push_back(number_node(v[k]));
    ps.value_where.push_back(w);
    ps.value_path.push_back(p.path_of("range") + " (value " + std::to_string(k) + ")");
  }
}

void read_random(MapReader& p, ParamSpec& ps) {
  MapReader r = p.map("random");
  r.only({"distribution", "min", "max", "mean", "std", "count", "seed", "digits"});
  const std::string dist = r.required_enum("distribution", {"uniform", "normal"});
  const int64_t count = r.required_int("count", 1, static_cast<int64_t>(kMaxValues));
  if (!r.has("seed"))
    r.fail("", "random draws need their own seed (seed: N), so every machine draws the same values");
  const uint64_t seed = r.optional_uint64("seed", 0);
  const int digits = static_cast<int>(r.optional_int("digits", 6, 1, 17));
  plant::NoiseSource rng(seed);
  std::vector<double> v;
  if (dist == "uniform") {
    if (r.has("mean") || r.has("std"))
      r.fail(r.has("mean") ? "mean" : "std", "belongs with distribution: normal");
    const double lo = r.required_number("min", -1e15, 1e15);
    const double hi = r.required_number("max", -1e15, 1e15);
    if (!(hi > lo)) r.fail("max", "must be above min");
    for (int64_t k = 0; k < count; ++k)
      v.push_back(round_significant(lo + (hi - lo) * rng.uniform(), digits));
  } else {
    const double mean = r.required_number("mean", -1e15, 1e15);
    const double sd = r.required_number("std", 0.0, 1e15);
    if (sd <= 0.0) r.fail("std", "must be > 0");
    const auto lo = r.maybe_number("min", -1e15, 1e15);
    const auto hi = r.maybe_number("max", -1e15, 1e15);
    if (lo && hi && !(*hi > *lo)) r.fail("max", "must be above min");
    for (int64_t k = 0; k < count; ++k) {
      // Outside [min, max]: drawn again (a truncated normal). Give up when the bounds leave no room.
      double x = 0.0;
      int tries = 0;
      do {
        x = round_significant(mean + sd * rng.normal(), digits);
        if (++tries > 100000) r.fail("min", "[min, max] holds almost none of the distribution");
      } while ((lo && x < *lo) || (hi && x > *hi));
      v.push_back(x);
    }
  }
  r.finish();
  const std::string w = where(p.file(), p.yaml()["random"]);
  for (std::size_t k = 0; k < v.size(); ++k) {
    ps.values.push_back(number_node(v[k]));
    ps.value_where.push_back(w);
    ps.value_path.push_back(p.path_of("random") + " (draw " + std::to_string(k) + ")");
  }
}

ParamSpec read_param(const YAML::Node& n, const std::string& file, const std::string& path) {
  MapReader p(n, file, path);
  p.only({"key", "label", "values", "range", "random"});
  ParamSpec ps;
  ps.path = path;
  ps.where = where(file, n);
  const std::string key = p.required_string("key");
  try {
    ps.key = parse_key_path(key);
  } catch (const std::invalid_argument& e) {
    p.fail("key", std::string("'") + key + "': " + e.what());
  }
  if (ps.key.steps.size() == 1 && ps.key.steps[0].key == "seed")
    p.fail("key", "the seed is swept with sweep.seeds, not as a parameter");
  ps.label = p.optional_string("label", default_label(ps.key));
  if (!valid_label(ps.label))
    p.fail(p.has("label") ? "label" : "key",
           "label '" + ps.label + "': use 1..24 characters of [A-Za-z0-9_]");
  if (reserved_label(ps.label))
    p.fail(p.has("label") ? "label" : "key",
           "label '" + ps.label + "' names a column of the report; choose another");
  const int sources = int(p.has("values")) + int(p.has("range")) + int(p.has("random"));
  if (sources != 1) p.fail("", "a parameter takes exactly one of values, range, random");
  if (p.has("values")) {
    const YAML::Node v = p.node("values");
    if (!v.IsSequence() || v.size() == 0) p.fail("values", "expected a non-empty list of values");
    if (v.size() > kMaxValues) p.fail("values", "more than " + std::to_string(kMaxValues) + " values");
    for (std::size_t k = 0; k < v.size(); ++k) {
      ps.values.push_back(YAML::Clone(v[k]));
      ps.value_where.push_back(where(file, v[k]));
      ps.value_path.push_back(p.path_of("values") + "[" + std::to_string(k) + "]");
    }
  } else if (p.has("range")) {
    read_range(p, ps);
  } else {
    read_random(p, ps);
  }
  p.finish();
  return ps;
}

ParamGroup read_group(const YAML::Node& n, const std::string& file, const std::string& path) {
  ParamGroup g;
  if (n.IsMap() && n["zip"]) {
    MapReader z(n, file, path);
    z.only({"zip"});
    for (const auto& [m, mp] : read_sequence(z.node("zip"), file, z.path_of("zip")))
      g.members.push_back(read_param(m, file, mp));
    if (g.members.empty()) z.fail("zip", "a zip group needs at least one parameter");
    for (const auto& m : g.members)
      if (m.values.size() != g.members.front().values.size())
        throw InputError(m.where + ": " + m.path + ": has " + std::to_string(m.values.size()) + " values, " +
                         g.members.front().path + " has " + std::to_string(g.members.front().values.size()) +
                         " (members of a zip group take their values together)");
    z.finish();
  } else {
    g.members.push_back(read_param(n, file, path));
  }
  return g;
}

uint64_t read_seed(const YAML::Node& n, const std::string& file, const std::string& path) {
  uint64_t v = 0;
  if (n.IsScalar() && n.Tag() != "!") {
    const std::string& s = n.Scalar();
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec == std::errc() && r.ptr == s.data() + s.size()) return v;
  }
  throw InputError(where(file, n) + ": " + path + ": a seed is an integer >= 0");
}

void read_seeds(MapReader& s, SweepSpec& sp) {
  if (!s.has("seeds")) return;
  const YAML::Node n = s.node("seeds");
  sp.seeds_where = where(s.file(), n);
  if (n.IsMap()) {
    MapReader m(n, s.file(), s.path_of("seeds"));
    m.only({"count", "start"});
    const int64_t count = m.required_int("count", 1, static_cast<int64_t>(kMaxRuns));
    const uint64_t start = m.optional_uint64("start", 1);
    m.finish();
    for (int64_t k = 0; k < count; ++k) sp.seeds.push_back(start + static_cast<uint64_t>(k));
    return;
  }
  if (!n.IsSequence() || n.size() == 0)
    s.fail("seeds", "expected a list of seeds [1, 2, ...] or {count: N, start: S}");
  std::set<uint64_t> seen;
  for (std::size_t k = 0; k < n.size(); ++k) {
    const std::string path = s.path_of("seeds") + "[" + std::to_string(k) + "]";
    const uint64_t v = read_seed(n[k], s.file(), path);
    if (!seen.insert(v).second)
      throw InputError(where(s.file(), n[k]) + ": " + path + ": seed " + std::to_string(v) +
                       " is given twice (repeat: N runs each seed N times)");
    sp.seeds.push_back(v);
  }
}

void read_set(MapReader& s, SweepSpec& sp) {
  if (!s.has("set")) return;
  const YAML::Node n = s.node("set");
  if (!n.IsMap()) s.fail("set", "expected a mapping of key path: value (write it in block style)");
  for (const auto& kv : n) {
    SetEntry e;
    const std::string k = kv.first.Scalar();
    e.where = where(s.file(), kv.first);
    e.path = s.path_of("set") + "." + k;
    try {
      e.key = parse_key_path(k);
    } catch (const std::invalid_argument& ex) {
      throw InputError(e.where + ": " + e.path + ": '" + k + "': " + ex.what());
    }
    if (e.key.steps.size() == 1 && e.key.steps[0].key == "seed")
      throw InputError(e.where + ": " + e.path + ": the seed is swept with sweep.seeds, not set");
    e.value = YAML::Clone(kv.second);
    sp.set.push_back(std::move(e));
  }
}

void check_overlaps(const SweepSpec& sp) {
  struct K {
    const KeyPath* key;
    std::string where, path;
  };
  std::vector<K> all;
  for (const auto& e : sp.set) all.push_back({&e.key, e.where, e.path});
  for (const ParamSpec* p : sp.parameters()) all.push_back({&p->key, p->where, p->path + ".key"});
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (overlaps(*all[i].key, *all[j].key))
        throw InputError(all[i].where + ": " + all[i].path + ": " + all[i].key->text + " overlaps " +
                         all[j].key->text + " of " + all[j].path + " (each key is set by one entry)");
  std::set<std::string> labels;
  for (const ParamSpec* p : sp.parameters())
    if (!labels.insert(p->label).second)
      throw InputError(p->where + ": " + p->path + ": label '" + p->label +
                       "' is used twice (give the parameter its own label:)");
}

/// Every label a check uses has numeric values (> 0 for a fractional power of scales_as).
void check_check_labels(const SweepSpec& sp) {
  for (const auto& c : sp.checks) {
    for (const ParamSpec* p : sp.parameters()) {
      double pw = 1.0;
      bool used = c.by == p->label;
      for (const auto& [l, w] : c.powers)
        if (l == p->label) {
          used = true;
          pw = w;
        }
      if (!used) continue;
      for (std::size_t k = 0; k < p->values.size(); ++k) {
        double v = 0;
        if (!scalar_number(p->values[k], v))
          throw InputError(c.where + ": check '" + c.name + "' uses " + p->label + ", whose value " +
                           value_text(p->values[k]) + " (" + p->value_path[k] + ") is not a number");
        if (pw != std::floor(pw) && v <= 0)
          throw InputError(c.where + ": check '" + c.name + "': a fractional power needs " + p->label +
                           " > 0 (" + p->value_path[k] + " is " + value_text(p->values[k]) + ")");
        if (v == 0 && pw < 0)
          throw InputError(c.where + ": check '" + c.name + "': a negative power needs " + p->label +
                           " != 0 (" + p->value_path[k] + ")");
      }
    }
  }
}

}  // namespace

std::vector<const ParamSpec*> SweepSpec::parameters() const {
  std::vector<const ParamSpec*> v;
  for (const auto& g : groups)
    for (const auto& m : g.members) v.push_back(&m);
  return v;
}

SweepSpec parse_sweep(const std::string& text, const std::string& file, const std::string& dir) {
  const YAML::Node root = load_yaml_text(text, file);
  if (!root.IsMap()) throw InputError(where(file, root) + ": a sweep file is a mapping with one key, sweep:");
  MapReader top(root, file, "");
  if (!top.has("sweep"))
    top.fail("", "a sweep file has a top-level key sweep: (a scenario file? use hil run)");
  MapReader s = top.map("sweep");
  top.finish();
  s.only({"name", "description", "base", "combine", "parameters", "seeds", "repeat", "set", "expect",
          "checks", "plot"});
  SweepSpec sp;
  sp.file = file;
  sp.dir = dir;
  std::string stem = fs::path(file).stem().string();
  sp.name = s.optional_string("name", stem);
  if (!valid_name(sp.name))
    s.fail(s.has("name") ? "name" : "",
           "name '" + sp.name + "': use 1..64 characters of [A-Za-z0-9_.-] (it names folders)");
  sp.description = s.optional_string("description", "");
  sp.base = s.required_string("base");
  sp.base_where = where(file, s.yaml()["base"]);
  if (sp.base.empty()) s.fail("base", "must name the base scenario file");
  sp.base_path =
      fs::path(sp.base).is_absolute() ? sp.base : (fs::path(dir) / sp.base).lexically_normal().string();
  if (!fs::is_regular_file(sp.base_path)) s.fail("base", "no scenario file " + sp.base_path);
  sp.combine_where = where(file, s.yaml()["combine"]);
  sp.combine = s.optional_enum("combine", "grid", {"grid", "zip"}) == "zip" ? Combine::kZip : Combine::kGrid;
  if (s.has("parameters")) {
    for (const auto& [n, p] : read_sequence(s.node("parameters"), file, s.path_of("parameters")))
      sp.groups.push_back(read_group(n, file, p));
  }
  if (sp.combine == Combine::kZip)
    for (const auto& g : sp.groups)
      if (g.size() != sp.groups.front().size())
        throw InputError(g.members.front().where + ": " + g.members.front().path + ": has " +
                         std::to_string(g.size()) + " values, " + sp.groups.front().members.front().path +
                         " has " + std::to_string(sp.groups.front().size()) +
                         " (combine: zip takes the i-th value of each)");
  read_seeds(s, sp);
  sp.repeat = static_cast<int>(s.optional_int("repeat", 1, 1, 1000));
  read_set(s, sp);
  if (s.has("expect")) {
    sp.expect = YAML::Clone(s.node("expect"));
    sp.expect_where = where(file, s.yaml()["expect"]);
    if (!sp.expect.IsSequence()) s.fail("expect", "expected a list of expectations (scenario syntax)");
    for (const auto& e : s.yaml()["expect"]) sp.expect_item_where.push_back(where(file, e));
  }
  check_overlaps(sp);
  std::vector<std::string> labels;
  for (const ParamSpec* p : sp.parameters()) labels.push_back(p->label);
  if (s.has("checks")) {
    (void)s.node("checks");
    sp.checks =
        parse_checks(s.yaml()["checks"], file, s.path_of("checks"), labels);  // the original: its marks
  }
  check_check_labels(sp);
  if (s.has("plot")) {
    MapReader pl = s.map("plot");
    sp.plot.axis = pl.optional_enum("axis", "x", {"x", "y", "z"});
    sp.plot.force = pl.optional_string("force", sp.plot.force);
    if (!valid_label(sp.plot.force)) pl.fail("force", "a telemetry column name ([A-Za-z0-9_])");
    pl.finish();
  }
  s.finish();
  return sp;
}

SweepSpec load_sweep_file(const std::string& path) {
  // A regular file within the YAML size limit (docs/bad-input.md), like every input file.
  const std::string text = read_input_text(path, "sweep file");
  const fs::path parent = fs::path(path).parent_path();
  return parse_sweep(text, path, parent.empty() ? "." : parent.string());
}

}  // namespace hil::harness::sweep
