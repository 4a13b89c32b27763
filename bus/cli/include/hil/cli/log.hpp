// The one log format of hil, hil-plant and hil-controller: spdlog on stderr, one line per message,
//
//   PROGRAM: MESSAGE             (info and error)
//   PROGRAM: warning: MESSAGE
//   PROGRAM: debug: MESSAGE      (only with -v)
//
// where PROGRAM is the binary ("hil-plant", "hil-controller") or the verb ("hil run", "hil sweep").
// Errors carry no tag: their text says what failed, as in "hil run: setup failed: ...". -q keeps
// the errors only, -v adds the debug messages. Messages go through spdlog's default logger
// (spdlog::info(...), spdlog::warn(...)), which setup_logging replaces. A control or physics step
// never logs (docs/development.md).
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>

namespace hil::cli {

enum class Verbosity { kQuiet, kNormal, kVerbose };

/// Makes spdlog's default logger write the format above to stderr (or to `out`: tests), at the
/// level of the verbosity (normal: info). Called again (a verb after the dispatcher), it replaces
/// the logger and keeps the verbosity.
void setup_logging(std::string_view program, std::ostream* out = nullptr);

/// -q: errors only; -v: debug and up; normal: info and up.
void set_verbosity(Verbosity v);
[[nodiscard]] Verbosity verbosity();

/// "PROGRAM VERSION (commit 1a2b3c4d)", or "PROGRAM VERSION (commit unknown)" in a build made
/// without git: what --version prints (the same build facts GetNodeInfo reports).
[[nodiscard]] std::string version_text(std::string_view program);

}  // namespace hil::cli
