// A sweep file: a base scenario, what to vary, the seeds, and the checks across runs.
//
//   sweep:
//     name: fig3_stiffness_ratio           # [A-Za-z0-9_.-]{1,64}; default: the file's stem
//     description: ...
//     base: fig8_wall_contact.yaml         # the base scenario, relative to this file
//     combine: grid                        # grid (cartesian product, first entry slowest) | zip
//     parameters:                          # each entry: one parameter, or a zip group of them
//       - key: controller.vm.x.stiffness   # a key path into the scenario (yaml_tree.hpp)
//         label: kpv                       # names it in run ids and tables (default: last key)
//         values: [7.2, 14.4, 28.8]        # any YAML values
//       - key: walls[1].stiffness_N_per_m
//         range: {start: 5.0e3, stop: 2.0e4, step: 5.0e3}   # or count: N; scale: linear | log
//       - key: pushes[0].magnitude_N
//         random: {distribution: uniform, min: 2, max: 6, count: 5, seed: 42}
//                 # or {distribution: normal, mean: 4, std: 1, count: 5, seed: 42, min: .., max: ..}
//       - zip:                             # members take their i-th values together
//           - {key: controller.vm.x.stiffness, values: [7.2, 28.8]}
//           - {key: controller.vm.x.damping_abs, values: [6.8, 13.6]}
//     seeds: [1, 2, 3]                     # or {count: 3, start: 1}; default: the base's seed
//     repeat: 1                            # runs of each combination and seed (determinism checks)
//     set: {duration_s: 35}                # key path -> value for every run
//     expect: [...]                        # expectations added to every run (scenario syntax)
//     checks: [...]                        # judged across the runs (checks.hpp)
//     plot: {axis: x, force: ft0_fz_N}     # overlay plots of the report
//
// Every error is an InputError "file:line:col: sweep.key.path: message"; unknown keys are errors.
// Values that make a run's scenario invalid are found by expand.hpp, which loads every run.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <vector>

#include "sweep/checks.hpp"
#include "sweep/yaml_tree.hpp"

namespace hil::harness::sweep {

enum class Combine { kGrid, kZip };

struct ParamSpec {
  std::string label;
  KeyPath key;
  std::vector<YAML::Node> values;        ///< after expanding a range or random draws
  std::vector<std::string> value_where;  ///< file:line:col blamed for each value
  std::vector<std::string> value_path;   ///< sweep key path blamed for each value
  std::string where;                     ///< file:line:col of the entry
  std::string path;                      ///< "sweep.parameters[0]" or "sweep.parameters[1].zip[0]"
};

/// One entry of `parameters`: a single parameter, or a zip group (members of equal length).
struct ParamGroup {
  std::vector<ParamSpec> members;
  [[nodiscard]] std::size_t size() const { return members.empty() ? 0 : members.front().values.size(); }
};

struct SetEntry {
  KeyPath key;
  YAML::Node value;
  std::string where;
  std::string path;  ///< "sweep.set.duration_s"
};

struct PlotSpec {
  std::string axis = "x";          ///< position panel: p_<axis>_m and ctl_vm_<axis>_m
  std::string force = "ft0_fz_N";  ///< force panel: this telemetry column of every run
};

struct SweepSpec {
  std::string file;  ///< as given
  std::string dir;   ///< its folder
  std::string name;
  std::string description;
  std::string base;       ///< as written (relative to the sweep file)
  std::string base_path;  ///< dir / base
  std::string base_where;
  Combine combine = Combine::kGrid;
  std::string combine_where;
  std::vector<ParamGroup> groups;
  std::vector<uint64_t> seeds;  ///< empty: the base scenario's seed
  std::string seeds_where;
  int repeat = 1;
  std::vector<SetEntry> set;
  YAML::Node expect;  ///< a sequence of expectations (scenario syntax), or undefined
  std::string expect_where;
  std::vector<std::string> expect_item_where;  ///< file:line:col of each (the copies lose their marks)
  std::vector<CheckSpec> checks;
  PlotSpec plot;
  [[nodiscard]] std::vector<const ParamSpec*> parameters() const;  ///< every parameter, in file order
};

/// Reads and validates a sweep file (not the runs: expand.hpp does that). Throws InputError.
SweepSpec load_sweep_file(const std::string& path);
SweepSpec parse_sweep(const std::string& text, const std::string& file, const std::string& dir);

/// Most runs one sweep may expand to (a typo in a range must not start a million runs).
inline constexpr std::size_t kMaxRuns = 100000;

}  // namespace hil::harness::sweep
