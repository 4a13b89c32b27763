// A sweep's input files, gathered so that a batch job on another machine can run the sweep with
// nothing but its output folder (hil sweep --submit slurm copies them to OUT/input/):
//   - the sweep file, under the name it was given (its default sweep name is the file's stem);
//   - its base scenario;
//   - every file that a run's scenario names by a path relative to the base scenario's folder (a
//     push's `csv`, whatever a `set` entry or a parameter makes it), found by looking at every string
//     value of every run's scenario. Absolute paths are left as they are (they must exist wherever
//     the jobs run); so is an absolute `base:`, and with it the files named relative to it.
// The files keep their places relative to each other (below their deepest common folder), so the
// sweep file's `base:` and the scenarios' relative paths resolve in the copy as they do here. The
// caller checks the copy by expanding it again: same fingerprint, same sweep.
#pragma once

#include <string>
#include <vector>

#include "sweep/expand.hpp"
#include "sweep/sweep_file.hpp"

namespace hil::harness::sweep {

struct BundleFile {
  std::string source;  ///< where it is read
  std::string rel;     ///< where it goes, below the bundle folder ("fig8_wall_contact.yaml", "data/push.csv")
};

struct Bundle {
  std::vector<BundleFile> files;  ///< the sweep file first, then the base, then the data files (sorted)
  std::string sweep_rel;          ///< the sweep file's place in the bundle
};

/// The files of `spec` and its expansion. Throws InputError when a file cannot be resolved.
Bundle plan_bundle(const SweepSpec& spec, const Expansion& ex);

/// Copies the files into `dir` (created). Throws std::runtime_error naming the file that fails.
void write_bundle(const Bundle& b, const std::string& dir);

}  // namespace hil::harness::sweep
