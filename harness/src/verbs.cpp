#include "verbs.hpp"

#include <spdlog/spdlog.h>

#include <array>

namespace hil::harness {

std::span<const Verb> verbs() {
  static constexpr std::array kVerbs{
      Verb{"run", "run one scenario: both processes on a bus, record, judge, report", verb_run},
      Verb{"check", "validate a scenario file without running it", verb_check},
      Verb{"sweep", "expand a sweep file into runs and run them in parallel (shardable)", verb_sweep},
      Verb{"report", "merge the results of many runs into one summary", verb_report},
      Verb{"bench1d", "the paper's Section III 1-D benchmark (Figures 3 and 4)", verb_bench1d},
      Verb{"decode", "decode a candump log into named DroneCAN messages", verb_decode},
      Verb{"bus-load", "bus utilisation of the message schedule of a configuration", verb_bus_load},
      Verb{"bench", "performance measurements of the whole stack", verb_bench},
      Verb{"gcs", "the operator's ground station on a real or virtual bus", verb_gcs},
      Verb{"preflight", "list the nodes on a bus and check what the controller needs", verb_preflight},
      Verb{"params", "a running controller's parameters over the bus (list, get, set, save, erase, restart)",
           verb_params},
      Verb{"judge", "judge a recorded candump log with a scenario's bus-signal expectations", verb_judge},
  };
  return kVerbs;
}

int not_built_yet(std::string_view verb, std::string_view what) {
  spdlog::error("not built yet ({})", what);  // the logger is named "hil VERB"
  (void)verb;
  return 2;
}

}  // namespace hil::harness
