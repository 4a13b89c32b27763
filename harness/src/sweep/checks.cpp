#include "sweep/checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hil/json/json.hpp"
#include "yaml_reader.hpp"

namespace hil::harness::sweep {
namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

bool known(const std::vector<std::string>& labels, const std::string& l) {
  return std::find(labels.begin(), labels.end(), l) != labels.end();
}

std::string label_list(const std::vector<std::string>& labels) {
  std::string s;
  for (const auto& l : labels) s += (s.empty() ? "" : ", ") + l;
  return s.empty() ? "none: the sweep has no parameters" : s;
}

}  // namespace

std::vector<std::string> CheckSpec::labels() const {
  std::vector<std::string> l;
  for (const auto& [k, p] : powers) l.push_back(k);
  if (!by.empty()) l.push_back(by);
  return l;
}

std::vector<CheckSpec> parse_checks(const YAML::Node& node, const std::string& file, const std::string& path,
                                    const std::vector<std::string>& labels) {
  std::vector<CheckSpec> out;
  for (const auto& [n, p] : read_sequence(node, file, path)) {
    MapReader c(n, file, p);
    c.only({"name", "metric", "scales_as", "increases_with", "decreases_with", "tol", "min_step"});
    CheckSpec k;
    k.where = where(file, n);
    k.metric = c.required_string("metric");
    if (k.metric.empty()) c.fail("metric", "must name an expectation or a built-in metric");
    const int kinds = int(c.has("scales_as")) + int(c.has("increases_with")) + int(c.has("decreases_with"));
    if (kinds != 1) c.fail("", "a check takes exactly one of scales_as, increases_with, decreases_with");
    if (c.has("scales_as")) {
      k.kind = CheckKind::kScalesAs;
      const YAML::Node s = c.node("scales_as");
      if (!s.IsMap() && !s.IsNull())
        c.fail("scales_as", "expected a mapping {label: power, ...} ({} = the same value in every run)");
      if (s.IsMap()) {
        for (const auto& kv : s) {
          const std::string l = kv.first.Scalar();
          if (!known(labels, l))
            c.fail_at(kv.first, c.path_of("scales_as") + "." + l,
                      "not a parameter label of this sweep (labels: " + label_list(labels) + ")");
          for (const auto& [e, _] : k.powers)
            if (e == l) c.fail_at(kv.first, c.path_of("scales_as") + "." + l, "given twice");
          k.powers.emplace_back(l,
                                read_number(kv.second, file, c.path_of("scales_as") + "." + l, -10.0, 10.0));
        }
      }
      k.tol = c.required_number("tol", 0.0, 10.0);
      if (c.has("min_step")) c.fail("min_step", "'min_step' belongs with increases_with / decreases_with");
    } else {
      const char* key = c.has("increases_with") ? "increases_with" : "decreases_with";
      k.kind = c.has("increases_with") ? CheckKind::kIncreasesWith : CheckKind::kDecreasesWith;
      k.by = c.required_string(key);
      if (!known(labels, k.by))
        c.fail(key, "not a parameter label of this sweep (labels: " + label_list(labels) + ")");
      if (c.has("tol")) c.fail("tol", "'tol' belongs with scales_as (use min_step here)");
      k.min_step_given = c.has("min_step");
      k.min_step = c.optional_number("min_step", 0.0, 0.0, 1e12);
    }
    std::string def = k.metric;
    if (k.kind == CheckKind::kScalesAs) {
      if (k.powers.empty()) {
        def += " is the same in every run";
      } else {
        def += " scales as";
        for (const auto& [l, pw] : k.powers) def += " " + l + "^" + fmt(pw);
      }
    } else {
      def += std::string(k.kind == CheckKind::kIncreasesWith ? " increases" : " decreases") + " with " + k.by;
    }
    k.name = c.optional_string("name", def);
    if (k.name.empty()) k.name = def;
    c.finish();
    out.push_back(std::move(k));
  }
  return out;
}

namespace {

// A number of the checks as the sweep file writes it: a whole number as an integer ({fv: 1}, not
// 1.0), so that the text the sweep's fingerprint hashes (expand.cpp) keeps the sweep file's form.
json::Json check_number(double v) {
  if (std::isfinite(v) && v == std::trunc(v) && std::fabs(v) < 1e15) return static_cast<int64_t>(v);
  return v;
}

}  // namespace

json::Json checks_json(const std::vector<CheckSpec>& checks) {
  json::Json a = json::Json::array();
  for (const auto& k : checks) {
    json::Json j = json::Json::object();
    j["name"] = k.name;
    j["metric"] = k.metric;
    if (k.kind == CheckKind::kScalesAs) {
      json::Json& powers = j["scales_as"] = json::Json::object();
      for (const auto& [l, p] : k.powers) powers[l] = check_number(p);
      j["tol"] = check_number(k.tol);
    } else {
      j[k.kind == CheckKind::kIncreasesWith ? "increases_with" : "decreases_with"] = k.by;
      if (k.min_step_given) j["min_step"] = check_number(k.min_step);
    }
    a.push_back(std::move(j));
  }
  return a;
}

CheckResult evaluate_check(const CheckSpec& k, const std::vector<CheckRun>& runs) {
  CheckResult r;
  r.name = k.name;
  if (runs.size() < 2) {
    r.detail = "needs at least 2 runs, has " + std::to_string(runs.size());
    return r;
  }
  for (const auto& run : runs) {
    if (!run.value) {
      r.detail = "run " + run.id + " has no value of '" + k.metric + "' (" + run.note + ")";
      return r;
    }
    for (const auto& l : k.labels())
      if (!run.params.count(l)) {
        r.detail = "run " + run.id + " has no numeric value of parameter " + l;
        return r;
      }
  }
  if (k.kind == CheckKind::kScalesAs) {
    const CheckRun& ref = runs.front();
    if (*ref.value == 0.0) {
      r.detail = "run " + ref.id + " (the reference) has " + k.metric + " = 0: no ratio";
      return r;
    }
    double worst = 0.0;
    std::string worst_id, values;
    for (const auto& run : runs) {
      double pred = 1.0;
      for (const auto& [l, pw] : k.powers) pred *= std::pow(run.params.at(l) / ref.params.at(l), pw);
      const double meas = *run.value / *ref.value;
      const double dev = std::isfinite(pred) && pred != 0.0 ? std::abs(meas / pred - 1.0) : INFINITY;
      if (!(dev <= worst)) {
        worst = dev;
        worst_id = run.id;
      }
      values += (values.empty() ? "" : ", ") + run.id + ": " + fmt(*run.value) + " (ratio " + fmt(meas) +
                ", closed form " + fmt(pred) + ")";
    }
    r.value = worst;
    r.pass = worst <= k.tol;
    r.detail = "max |(v/v_" + ref.id + ") / closed form - 1| = " + fmt(worst) + " (run " + worst_id +
               "), tol " + fmt(k.tol) + "; " + values;
    return r;
  }
  // Monotonic: the mean per distinct value of `by`, in increasing order of it.
  std::map<double, std::pair<double, int>> groups;
  for (const auto& run : runs) {
    auto& g = groups[run.params.at(k.by)];
    g.first += *run.value;
    g.second += 1;
  }
  if (groups.size() < 2) {
    r.detail = "needs at least 2 distinct values of " + k.by;
    return r;
  }
  const double sign = k.kind == CheckKind::kIncreasesWith ? 1.0 : -1.0;
  double smallest = INFINITY;
  std::string values;
  std::optional<double> prev;
  for (const auto& [p, g] : groups) {
    const double mean = g.first / g.second;
    values += (values.empty() ? "" : ", ") + k.by + " " + fmt(p) + ": " + fmt(mean);
    if (prev) smallest = std::min(smallest, sign * (mean - *prev));
    prev = mean;
  }
  r.value = smallest;
  r.pass = k.min_step_given ? smallest >= k.min_step : smallest > 0.0;
  r.detail = std::string("smallest ") + (sign > 0 ? "rise" : "fall") + " between consecutive values of " +
             k.by + " = " + fmt(smallest) +
             (k.min_step_given ? ", min_step " + fmt(k.min_step) : ", must be > 0") + "; mean " + k.metric +
             " by " + values;
  return r;
}

}  // namespace hil::harness::sweep
