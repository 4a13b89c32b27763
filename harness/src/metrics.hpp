// The metric registry: every built-in metric an expectation may name, defined once with its unit,
// its one-line description, what it needs and its computation. `hil check` validates expectations
// against it, the evaluator and `hil judge` compute and classify metrics through it, and the
// reference tables of the docs (docs/reference.md, "Metrics") are generated from it.
//
// A metric's computation is a function of the scenario, the run's series (evaluate.hpp names them),
// the expectation (its window, fault, reason, action) and, for the fault record, the run's facts.
// It returns a MetricValue named as the metric: a value, or nullopt with the reason it is missing.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "evaluate.hpp"
#include "scenario.hpp"

namespace hil::harness {

/// What a metric needs beyond the scenario itself.
enum class MetricNeeds {
  kBus,          ///< bus signals only (a candump log of the vehicle is enough: hil judge)
  kTruth,        ///< the plant's ground truth (telemetry.csv)
  kFaultRecord,  ///< the run's fault record (when each fault started, the processes' exits)
};
[[nodiscard]] std::string_view to_string(MetricNeeds n);

/// What a metric's computation reads.
struct MetricInputs {
  const Scenario& sc;
  const SeriesTable& series;
  const Expectation& e;
  const RunFacts* facts = nullptr;  ///< nullptr: no run facts (fault metrics have no value)
};

struct MetricDef {
  std::string_view name;
  std::string_view unit;  ///< "-" for a ratio or a count
  std::string_view description;
  MetricNeeds needs;
  std::string_view signals;   ///< the series it reads (evaluate.hpp), "" for none
  std::string_view messages;  ///< the DroneCAN messages those bus series come from, "" for none
  bool windowed;              ///< computed over the expectation's window_s (else the whole run)
  bool fault_relative;        ///< measured from the start of fault `fault` (takes the key fault)
  MetricValue (*compute)(const MetricInputs&);
};

/// Every built-in metric, in the order the docs list them.
[[nodiscard]] std::span<const MetricDef> metric_registry();
/// The metric named `name`; nullptr for a name that is not a built-in metric (a signal, or a typo).
[[nodiscard]] const MetricDef* find_metric(std::string_view name);
[[nodiscard]] bool is_builtin_metric(std::string_view name);

}  // namespace hil::harness
