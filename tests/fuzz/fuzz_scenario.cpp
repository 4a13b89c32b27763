// libFuzzer target: the scenario loader (hil::harness::parse_scenario) on arbitrary text.
//
// A bad scenario must come back as InputError (file:line:col: key: reason) and nothing else: any
// other exception, a crash, a hang or a sanitizer report is a finding. A scenario that loads has
// passed hil-plant's and hil-controller's set-up checks too (parse_scenario runs them), and is
// judged by its own rules once more: its windows lie inside its duration, its faults' times too.
// The mutator (yaml_mutator.hpp) also changes the YAML structure: flow style, anchors, documents.
#include <cstddef>
#include <cstdint>

#include "fuzz_loaders.hpp"
#include "scenario.hpp"
#include "yaml_mutator.hpp"

HIL_FUZZ_YAML_MUTATOR()

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text = hil::fuzz::as_text(data, size);
  if (hil::fuzz::names_a_special_file(text)) return 0;
  try {
    const hil::harness::Scenario sc = hil::harness::parse_scenario(text, "fuzz.yaml", hil::fuzz::kFilesDir);
    for (const auto& e : sc.expect)
      if (e.t0_us < 0 || e.t1_us > sc.duration_us() || e.t1_us <= e.t0_us) __builtin_trap();
    for (const auto& f : sc.faults.entries)
      if (f.at_us < 0 || f.at_us > sc.duration_us() || (f.until_us >= 0 && f.until_us <= f.at_us))
        __builtin_trap();
    (void)hil::harness::params_yaml(sc.params);
  } catch (const hil::harness::InputError&) {
  }
  return 0;
}
