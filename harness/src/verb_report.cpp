// hil report DIR...: merges the results of many runs (run folders, sweep output folders, shards from
// many machines; every result.json below each DIR) into one summary (sweep/summary.hpp).
// Exit 0 every run and sweep check passed and every sweep is complete, 1 otherwise, 2 bad input.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "hil/cli/conventions.hpp"
#include "hil/input/cli_numbers.hpp"
#include "sweep/summary.hpp"
#include "verbs.hpp"
#include "yaml_reader.hpp"

namespace hil::harness {

int verb_report(int argc, char** argv) {
  CLI::App app{"Merge the results of many runs (folders searched for result.json) into one summary",
               "hil report"};
  std::vector<std::string> dirs;
  std::string out = "report";
  bool no_plots = false;
  app.add_option("DIR", dirs, "run folders, sweep output folders, shards' folders")->required();
  app.add_option("--out", out, "summary folder (default: report/)");
  app.add_flag("--no-plots", no_plots, "no overlay plots");
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil report");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }
  sweep::Collection c;
  try {
    c = sweep::collect(dirs);
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  try {
    sweep::SummaryOptions so;
    so.out_dir = out;
    so.plots = !no_plots;
    const sweep::Summary s = sweep::write_summary(c, so);
    std::printf("%s", sweep::summary_text(s, c).c_str());
    std::printf("  summary: %s/ (runs.csv, junit.xml, checks.csv, timing.csv, plots)\n", out.c_str());
    return s.pass() ? 0 : 1;
  } catch (const std::exception& e) {
    spdlog::error("cannot write the summary: {}", e.what());
    return 2;
  }
}

}  // namespace hil::harness
