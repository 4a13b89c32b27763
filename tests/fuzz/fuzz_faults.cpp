// libFuzzer target: the fault schedule's parser (hil::plant_app::parse_faults_text) on arbitrary text.
// Errors must be FaultSpecError (file:line:col: faults[i].key: reason) and nothing else; a schedule
// that parses has every time inside the run and every window non-empty.
#include <cstddef>
#include <cstdint>

#include "fuzz_loaders.hpp"
#include "hil/plant_app/fault_spec.hpp"
#include "yaml_mutator.hpp"

HIL_FUZZ_YAML_MUTATOR()

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text = hil::fuzz::as_text(data, size);
  constexpr int64_t kDuration = 20'000'000;
  try {
    const hil::plant_app::FaultPlan p = hil::plant_app::parse_faults_text(text, "fuzz.yaml", kDuration);
    for (const auto& e : p.entries) {
      if (e.at_us < 0 || e.at_us > kDuration || (e.until_us >= 0 && e.until_us <= e.at_us)) __builtin_trap();
      if (e.kind == hil::plant_app::FaultKind::kFrames && e.frames.trigger.every == 0) __builtin_trap();
    }
    hil::plant_app::WorldShape w;
    try {
      hil::plant_app::check_against_world(p, w);
    } catch (const hil::plant_app::FaultSpecError&) {
    }
  } catch (const hil::plant_app::FaultSpecError&) {
  }
  return 0;
}
