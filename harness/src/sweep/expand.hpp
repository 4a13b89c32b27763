// Expanding a sweep into runs, and building and validating each run's scenario.
//
// Order (stable: it decides run indices, ids and shards): the parameter combinations (grid: the
// first entry of `parameters` varies slowest, like nested loops in file order; zip: the i-th value of
// each), then for each combination the seeds in file order, then the repeats:
//   index = (combination * seeds + seed) * repeat + r
//
// Run id: the zero-padded index (at least 4 digits), each parameter as label + value, the seed, and
// the repeat when repeat > 1: "0007-kpv7.2-seed3", "0012-mv16-seed8-r2". A value too long or complex
// for an id appears as v<k> (its index among the parameter's values).
//
// Each run's scenario is the base scenario's YAML tree with, in order: the `set` entries, the
// parameter values, the seed, and the sweep's extra expectations appended to `expect`. It is written
// back as YAML and loaded by the normal scenario loader, so it is validated exactly like a file. A
// value that makes a run invalid is an InputError naming the sweep file's key (file:line:col) and the
// base scenario's key (file:line:col where the base has it).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sweep/sweep_file.hpp"

namespace hil::harness::sweep {

struct RunValue {
  const ParamSpec* param = nullptr;
  std::size_t value_index = 0;
  [[nodiscard]] const YAML::Node& value() const { return param->values[value_index]; }
};

struct SweepRun {
  std::size_t index = 0;
  std::string id;
  uint64_t seed = 0;
  int repeat_index = 0;
  std::vector<RunValue> values;  ///< one per parameter, in file order
  std::string scenario_text;     ///< the run's scenario file (expand_sweep)
  std::string shared_bus;        ///< a bus the run names that parallel runs would share (vcan0, can0), or ""
};

struct Expansion {
  std::vector<SweepRun> runs;
  uint64_t base_seed = 0;
  std::string fingerprint;  ///< 16 hex digits over every run's id and scenario and the checks
};

/// The runs of a sweep (ids, values, seeds), without their scenarios. Throws InputError when the
/// sweep expands to more than kMaxRuns runs. `base_seed` is used when the sweep names no seeds.
std::vector<SweepRun> expand_runs(const SweepSpec& spec, uint64_t base_seed);

/// Loads the base scenario, builds every run's scenario and validates each through the scenario
/// loader. Throws InputError (see above) for the first run that is invalid.
Expansion expand_sweep(const SweepSpec& spec);

/// The id form of a value (run ids): "7.2", "1_0_0", "plate"; empty when it has none (then v<k>).
std::string id_text(const YAML::Node& value);

/// FNV-1a 64 of s, as 16 hex digits.
std::string fnv1a_hex(const std::string& s);

}  // namespace hil::harness::sweep
