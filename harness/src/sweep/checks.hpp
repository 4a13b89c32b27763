// Checks across the runs of a sweep: a closed form that relates runs, not one run alone (the
// paper's Figure 3: the steady force scales as 1/K_p^v; Figure 4: it does not depend on m_v, but the
// transient does). They are judged by the report, once every run of the sweep is in.
//
//   checks:
//     - name: steady forces in the ratio of the closed form        # optional label
//       metric: steady contact force    # per run: the value of the expectation with this name, or
//                                       # else of the built-in metric with this name (result.json)
//       scales_as: {kpv: -1}            # value ∝ Π label^power; {} = the same value in every run
//       tol: 0.02                       # max over runs of |(v_i/v_0) / Π (p_i/p_0)^power − 1|
//     - metric: contact_time
//       increases_with: mv              # or decreases_with: the mean per distinct value of `mv`,
//       min_step: 0.1                   # in increasing order of mv, rises by at least min_step
//                                       # (> 0 when not given) from each value to the next
//
// Run 0 is the first run by id. Labels are those of the sweep's parameters, whose values must be
// numbers; scales_as needs them > 0 for a power that is not an integer.
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hil/json/json_fwd.hpp"

namespace hil::harness::sweep {

enum class CheckKind { kScalesAs, kIncreasesWith, kDecreasesWith };

struct CheckSpec {
  std::string name;
  std::string metric;
  CheckKind kind = CheckKind::kScalesAs;
  std::vector<std::pair<std::string, double>> powers;  ///< scales_as: label -> power
  std::string by;                                      ///< increases_with / decreases_with
  double tol = 0.0;
  double min_step = 0.0;
  bool min_step_given = false;
  std::string where;
  [[nodiscard]] std::vector<std::string> labels() const;  ///< every label the check uses
};

/// Reads a `checks` sequence. `labels` are the sweep's parameter labels. Throws InputError.
std::vector<CheckSpec> parse_checks(const YAML::Node& node, const std::string& file, const std::string& path,
                                    const std::vector<std::string>& labels);

/// The checks in the sweep file's own syntax, as JSON (parse_checks reads it back).
json::Json checks_json(const std::vector<CheckSpec>& checks);

/// What a check sees of one run.
struct CheckRun {
  std::string id;
  std::map<std::string, double> params;  ///< numeric parameter values by label
  std::optional<double> value;           ///< the metric's value; nullopt with `note` saying why
  std::string note;
};

struct CheckResult {
  std::string name;
  bool pass = false;
  bool judged = true;  ///< false: not judged (e.g. runs missing); `detail` says why
  std::optional<double> value;
  std::string detail;
};

/// Judges one check over `runs` (sorted by id).
CheckResult evaluate_check(const CheckSpec& check, const std::vector<CheckRun>& runs);

}  // namespace hil::harness::sweep
