// libFuzzer target: the plant's world loader (hil::plant::parse_world) on arbitrary text. Errors
// must be WorldFileError (file:line:col: key: reason) and nothing else; a world that loads must
// pass validate_world unchanged.
#include <cstddef>
#include <cstdint>

#include "fuzz_loaders.hpp"
#include "hil/plant/plant.hpp"
#include "hil/plant/world_file.hpp"
#include "yaml_mutator.hpp"

HIL_FUZZ_YAML_MUTATOR()

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text = hil::fuzz::as_text(data, size);
  if (hil::fuzz::names_a_special_file(text)) return 0;
  try {
    hil::plant::World w = hil::plant::parse_world(text, "fuzz.yaml", hil::fuzz::kFilesDir);
    try {
      hil::plant::validate_world(w);
    } catch (const hil::plant::WorldError&) {
      __builtin_trap();  // the loader returned a world its own rules refuse
    }
    // A world inside the documented ranges builds, and its physics steps never throw (a state
    // that diverges stops the plant with a reason). Not every input: Simbody's set-up is the
    // expensive part of an execution.
    if (size % 8 == 0) {
      hil::plant::Plant plant(w);
      for (int i = 0; i < 20; ++i)
        if (plant.step() != hil::plant::StepStatus::kOk) {
          if (plant.failure_reason()[0] == '\0') __builtin_trap();  // stopped without a reason
          break;
        }
    }
  } catch (const hil::plant::WorldFileError&) {
  }
  return 0;
}
