#include "hil/cli/conventions.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>

#include "hil/cli/log.hpp"
#include "hil/input/nearest_name.hpp"

namespace hil::cli {
namespace {

// Every spelling of the App's options: "--seed", "-q".
std::vector<std::string> option_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::Option* o : app.get_options()) {
    for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
    for (const std::string& s : o->get_snames()) names.push_back("-" + s);
  }
  return names;
}

}  // namespace

std::string nearest(std::string_view word, const std::vector<std::string>& candidates) {
  const std::vector<std::string_view> views(candidates.begin(), candidates.end());
  return input::nearest_name(word, views, 2, /*prefix_is_one_edit=*/true);
}

void add_conventions(CLI::App& app, std::string_view program) {
  // Defaults in --help: every option that takes a value shows the value it starts with.
  // (An empty list or text has nothing to show.)
  for (CLI::Option* o : app.get_options()) {
    if (o->get_expected_min() == 0 || !o->get_default_str().empty()) continue;
    o->capture_default_str();
    if (o->get_default_str() == "[]" || o->get_default_str() == "\"\"") o->default_str("");
  }
  app.set_version_flag("--version", version_text(program), "print the version and the VCS commit, and exit");
  CLI::Option* quiet = app.get_option_no_throw("-q");
  if (quiet == nullptr) quiet = app.add_flag("-q,--quiet")->description("errors only on stderr");
  CLI::Option* verbose = app.add_flag("-v,--verbose")->description("debug messages on stderr too");
  quiet->excludes(verbose);
  app.parse_complete_callback([quiet, verbose, program = std::string(program)] {
    if (quiet->count() > 0) set_verbosity(Verbosity::kQuiet);
    if (verbose->count() > 0) set_verbosity(Verbosity::kVerbose);
    spdlog::debug("{}", version_text(program));
  });
}

std::string parse_error_text(CLI::App& app, const CLI::ParseError& e) {
  // An unknown option is named first, also when CLI11 stopped at a missing required argument (it
  // checks those before the leftovers): a mistyped option is the likelier mistake.
  for (const std::string& arg : app.remaining()) {
    if (arg.size() < 2 || arg[0] != '-' || std::isdigit(static_cast<unsigned char>(arg[1])) != 0) continue;
    const std::string word = arg.substr(0, arg.find('='));
    std::string msg = "unknown option '" + word + "'";
    if (const std::string n = nearest(word, option_names(app)); !n.empty())
      msg += "; did you mean '" + n + "'?";
    return msg + " (see --help)";
  }
  return std::string(e.what()) + " (see --help)";
}

int parse_error_exit(CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() == 0) {  // --help, --version
    (void)app.exit(e);
    return kExitOk;
  }
  spdlog::error("{}", parse_error_text(app, e));
  return kExitUsage;
}

}  // namespace hil::cli
