// The command-line conventions every verb of hil and both other binaries follow:
//
//   exit 0 success, 1 a failed expectation, 2 bad usage or input;
//   --version prints the project version and the VCS commit, exit 0;
//   -q/--quiet errors only on stderr, -v/--verbose debug messages too (hil/cli/log.hpp);
//   an unknown option is named, with the nearest known one ("did you mean '--seed'?"), exit 2;
//   --help shows the default of every option that has one.
//
// A parser calls add_conventions after its own options and before parsing, and hands a
// CLI::ParseError to parse_error_exit. An App that already has its own -q/--quiet flag (a verb
// whose -q also shortens its result output) keeps it, and -q then also sets the log level.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace hil::cli {

/// Exit codes of every binary and verb.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;  ///< an expectation (or a budget, a check) failed
inline constexpr int kExitUsage = 2;   ///< bad usage or input: nothing was run

/// Adds --version (printing version_text(program)), -q and -v (unless -q exists already), the
/// defaults of the options already added to their --help lines, and the callback that sets the
/// log verbosity once the command line is parsed.
void add_conventions(CLI::App& app, std::string_view program);

/// The one line a usage error prints: CLI11's message, for an unknown option the nearest known one
/// ("did you mean '--seed'?"), and "(see --help)".
[[nodiscard]] std::string parse_error_text(CLI::App& app, const CLI::ParseError& e);

/// For a CLI::ParseError: --help/--version print and give 0; anything else prints one line on
/// stderr (the error, the nearest known option of an unknown one, "see --help") and gives 2.
[[nodiscard]] int parse_error_exit(CLI::App& app, const CLI::ParseError& e);

/// The candidate nearest to `word` within two edits (Levenshtein; a candidate that `word` of at
/// least 3 characters is the start of counts as one edit away; the first of equals wins); "" when
/// none is that near. Used for verbs and options.
[[nodiscard]] std::string nearest(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace hil::cli
