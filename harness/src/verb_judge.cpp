// hil judge SCENARIO BUS.LOG: judges a candump log (recorded on the vehicle with candump -l, or a run's
// bus.log) with the scenario's expectations that need only bus signals (judge.hpp). Exit 0 when every
// judgeable expectation passed, 1 when one failed or none could be judged, 2 for bad input.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "hil/cli/conventions.hpp"
#include "hil/input/cli_numbers.hpp"
#include "hil/json/json.hpp"
#include "judge.hpp"
#include "scenario.hpp"
#include "text_file.hpp"
#include "verbs.hpp"

namespace hil::harness {

int verb_judge(int argc, char** argv) {
  CLI::App app{"Judge a recorded candump log with the scenario's expectations that need only bus signals",
               "hil judge"};
  std::string file, log, json;
  std::optional<double> t0_s;
  app.add_option("SCENARIO", file, "scenario file (YAML)")->required();
  app.add_option("BUS_LOG", log, "candump log (candump -l, or a run's bus.log)")->required();
  app.add_option("--t0", t0_s,
                 "the message time [s] (IMU time base) that is the scenario's t = 0 (default: the first "
                 "ImuSample's timestamp in the log)");
  app.add_option("--json", json, "also write the verdicts as JSON to this file");
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil judge");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }
  Scenario sc;
  try {
    sc = load_scenario(file);
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  if (t0_s && !(std::isfinite(*t0_s) && *t0_s >= 0)) {
    spdlog::error("--t0: must be a time >= 0 s");
    return 2;
  }
  LogJudgement j;
  try {
    j = judge_bus_log(sc, log, t0_s ? std::optional<int64_t>(std::llround(*t0_s * 1e6)) : std::nullopt);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  using S = LogVerdict::Status;
  std::printf("judge %s on %s: %llu frames, %llu transfers; t = 0 at message time %s\n", sc.name.c_str(),
              log.c_str(), static_cast<unsigned long long>(j.bus.frames),
              static_cast<unsigned long long>(j.bus.transfers),
              j.t0_us ? (std::to_string(static_cast<double>(*j.t0_us) / 1e6) + " s").c_str()
                      : "0 s (no ImuSample in the log)");
  for (const LogVerdict& v : j.verdicts)
    std::printf("  %s  %s: %s\n",
                v.status == S::kPass   ? "ok  "
                : v.status == S::kFail ? "FAIL"
                                       : "n/a ",
                v.name.c_str(), v.detail.c_str());
  const std::size_t passed = j.count(S::kPass), failed = j.count(S::kFail), na = j.count(S::kNotJudgeable);
  std::printf("%s  %zu judged, %zu passed, %zu failed; %zu not judgeable from a bus log%s\n",
              j.pass() ? "PASS" : "FAIL", passed + failed, passed, failed, na,
              passed + failed == 0 ? " (nothing to judge)" : "");
  if (!json.empty()) {
    hil::json::Json w = hil::json::Json::object();
    w["scenario"] = sc.name;
    w["log"] = log;
    w["pass"] = j.pass();
    w["t0_s"] = j.t0_us ? hil::json::Json(static_cast<double>(*j.t0_us) / 1e6) : hil::json::Json();
    hil::json::Json& ex = w["expectations"] = hil::json::Json::array();
    for (const LogVerdict& v : j.verdicts)
      ex.push_back(hil::json::Json::object({{"name", v.name},
                                            {"status", v.status == S::kPass   ? "pass"
                                                       : v.status == S::kFail ? "fail"
                                                                              : "not judgeable"},
                                            {"detail", v.detail}}));
    try {
      hil::json::integral_numbers(w);  // whole doubles as integers ("%g")
      write_file_atomically(json, hil::json::text(w));
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return 2;
    }
  }
  return j.pass() ? 0 : 1;
}

}  // namespace hil::harness
