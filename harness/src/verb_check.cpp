// hil check FILE...: validates scenario files without running anything. Exit 0 when every file is
// valid, 2 at the first invalid one (the error names file:line:col and the key path).
// hil check --explain KEY: the reference entry of one scenario key, world key or metric (the tables
// of docs/reference.md, from the same data); exit 2 with the closest name for an unknown one.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "hil/cli/conventions.hpp"
#include "hil/input/cli_numbers.hpp"
#include "hil/plant/world_keys.hpp"
#include "metrics.hpp"
#include "scenario.hpp"
#include "scenario_keys.hpp"
#include "verbs.hpp"

namespace hil::harness {
namespace {

void line(const char* what, std::string_view text) {
  if (!text.empty()) std::printf("  %-9s %.*s\n", what, static_cast<int>(text.size()), text.data());
}

int explain(const std::string& key) {
  if (const ScenarioKey* k = find_scenario_key(key)) {
    std::printf("%.*s: scenario key\n", static_cast<int>(k->key.size()), k->key.data());
    line("type:", k->type);
    line("unit:", k->unit.empty() ? "-" : k->unit);
    line("range:", scenario_key_range(*k));
    line("default:", scenario_key_default(*k));
    line("meaning:", k->description);
    return 0;
  }
  if (const plant::WorldKey* k = plant::find_world_key(key)) {
    std::printf("%.*s: world key\n", static_cast<int>(k->key.size()), k->key.data());
    line("type:", k->type);
    line("unit:", k->unit.empty() ? "-" : k->unit);
    line("range:", plant::world_key_range(*k));
    line("default:", plant::world_key_default(*k));
    line("meaning:", k->description);
    return 0;
  }
  if (const MetricDef* m = find_metric(key)) {
    std::printf("%.*s: metric\n", static_cast<int>(m->name.size()), m->name.data());
    line("unit:", m->unit);
    line("needs:", to_string(m->needs));
    line("window:", m->fault_relative ? "from the start of fault `fault`"
                    : m->windowed     ? "window_s"
                                      : "the whole run");
    line("reads:", m->signals);
    line("messages:", m->messages.empty() ? "-" : m->messages);
    line("meaning:", m->description);
    return 0;
  }
  std::vector<std::string_view> names;
  for (const ScenarioKey& k : scenario_keys()) names.push_back(k.key);
  for (const plant::WorldKey& k : plant::world_keys()) names.push_back(k.key);
  for (const MetricDef& m : metric_registry()) names.push_back(m.name);
  const std::string near = plant::closest_name(key, names);
  spdlog::error("--explain: '{}' is no scenario key, world key or metric{}", key,
                near.empty() ? "" : "; did you mean '" + near + "'?");
  return 2;
}

}  // namespace

int verb_check(int argc, char** argv) {
  CLI::App app{"Validate scenario files without running them", "hil check"};
  std::vector<std::string> files;
  std::string explain_key;
  bool quiet = false;
  app.add_option("FILE", files, "scenario files");
  app.add_option("--explain", explain_key,
                 "print the reference entry of one scenario key (harness.stall_timeout_s), world key "
                 "(walls[].stiffness_N_per_m) or metric (contact_force), and exit");
  app.add_flag("-q,--quiet", quiet, "print nothing when the files are valid");
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil check");
  try {
    app.parse(argc, argv);
    if (explain_key.empty() && files.empty()) throw CLI::RequiredError("FILE");
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }
  if (!explain_key.empty()) return explain(explain_key);
  for (const auto& f : files) {
    try {
      const Scenario sc = load_scenario(f);
      if (!quiet)
        std::printf(
            "%s: ok: %s, %.3f s, %s, seed %llu, %zu walls, %zu pushes, %zu commands, %zu expectations\n",
            f.c_str(), sc.name.c_str(), static_cast<double>(sc.duration_us()) / 1e6,
            sc.mode == RunMode::kLockstep ? "lockstep" : "realtime",
            static_cast<unsigned long long>(sc.world.seed), sc.world.walls.size(), sc.world.pushes.size(),
            sc.world.ground_station.size(), sc.expect.size());
    } catch (const InputError& e) {
      spdlog::error("{}", e.what());
      return 2;
    }
  }
  return 0;
}

}  // namespace hil::harness
