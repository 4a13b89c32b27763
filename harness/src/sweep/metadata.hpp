// The files a sweep leaves besides the runs' own, so that `hil report` can merge folders from many
// machines without the sweep file:
//
//   OUT/sweep.json          the sweep: name, fingerprint, every run id (of every shard), the
//                           parameter labels and keys, the checks and the plot settings. The same
//                           bytes on every shard (it names no shard, time or absolute path).
//   OUT/<id>/sweep_run.json one run: sweep, fingerprint, index, id, seed, parameter values, and the
//                           exit status of its `hil run` (null until it ended).
//   OUT/<id>/scenario.yaml  the run's scenario (hil run --scenario-dir <base folder> runs it again)
//   OUT/<id>/hil-run.log    what `hil run` printed
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sweep/checks.hpp"
#include "sweep/expand.hpp"
#include "sweep/sweep_file.hpp"
#include "text_file.hpp"  // write_file_atomically, used by the sweep writers

namespace hil::harness::sweep {

struct SweepInfo {
  std::string name;
  std::string fingerprint;
  std::vector<std::string> run_ids;
  std::vector<std::pair<std::string, std::string>> parameters;  ///< label, key
  std::vector<CheckSpec> checks;
  PlotSpec plot;
  std::string path;  ///< where it was read (messages only)
};

struct RunInfo {
  std::string sweep;
  std::string fingerprint;
  std::size_t index = 0;
  std::string id;
  uint64_t seed = 0;
  std::vector<std::pair<std::string, std::string>> values;  ///< label, value text
  std::optional<int> exit;  ///< hil run: exit status >= 0, or -signal; nullopt: did not end
};

/// The text of sweep.json.
std::string sweep_json(const SweepSpec& spec, const Expansion& ex);
/// The text of sweep_run.json for one run.
std::string run_json(const SweepSpec& spec, const Expansion& ex, const SweepRun& run,
                     std::optional<int> exit);

/// Readers; throw InputError naming the file for what is not such a file.
SweepInfo read_sweep_json(const std::string& path);
RunInfo read_run_json(const std::string& path);

}  // namespace hil::harness::sweep
