// libFuzzer target: the plant's world loader (hil::plant::parse_world) on arbitrary text. Errors
// must be WorldFileError (file:line:col: key: reason) and nothing else; a world that loads must
// pass validate_world unchanged.
#include <cstddef>
#include <cstdint>

#include "fuzz_loaders.hpp"
#include "hil/plant/world_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text = hil::fuzz::as_text(data, size);
  if (hil::fuzz::names_a_file(text)) return 0;
  try {
    hil::plant::World w = hil::plant::parse_world(text, "fuzz.yaml", "/nonexistent-dir");
    try {
      hil::plant::validate_world(w);
    } catch (const hil::plant::WorldError&) {
      __builtin_trap();  // the loader returned a world its own rules refuse
    }
  } catch (const hil::plant::WorldFileError&) {
  }
  return 0;
}
