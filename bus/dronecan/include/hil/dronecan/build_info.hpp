// This build's identity: the project version and the VCS commit it was built from (library
// hil_build_info, generated at configure time by cmake/HilBuildInfo.cmake). hil-controller reports
// it in GetNodeInfo (software_version major.minor, vcs_commit = the first 8 hex digits of the git
// commit, with OPTIONAL_FIELD_FLAG_VCS_COMMIT set when the commit is known); hil compares an external
// controller's with its own.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "hil/dronecan/standard_types.hpp"

namespace hil::dronecan {

struct BuildInfo {
  uint8_t major;
  uint8_t minor;
  uint8_t patch;
  std::string_view version;      ///< "MAJOR.MINOR.PATCH"
  bool has_commit;               ///< false: built without git
  uint32_t commit;               ///< the first 8 hex digits of the commit, as a number
  std::string_view commit_text;  ///< the same 8 hex digits, "" when unknown
};

[[nodiscard]] const BuildInfo& this_build() noexcept;

/// GetNodeInfo's software version of a build: major, minor and (when known) the VCS commit.
[[nodiscard]] inline SoftwareVersion software_version_of(const BuildInfo& b) noexcept {
  SoftwareVersion v;
  v.major = b.major;
  v.minor = b.minor;
  if (b.has_commit) {
    v.optional_field_flags = SoftwareVersion::kFlagVcsCommit;
    v.vcs_commit = b.commit;
  }
  return v;
}

/// "0.1" or "0.1 (commit 1a2b3c4d)", the way reports and messages print a software version.
[[nodiscard]] std::string version_text(const SoftwareVersion& v);

}  // namespace hil::dronecan
