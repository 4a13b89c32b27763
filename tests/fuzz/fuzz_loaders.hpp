// Shared by the loader fuzz targets (scenario, world, parameters, faults): the input as text, and the
// rule that keeps a fuzz input away from the machine's special files. Every loader reads only
// regular files within a size limit (hil/input/input_file.hpp: a FIFO, /dev/zero, a folder are
// refused, unit-tested in tests/bus/input), so a push CSV path is fuzzed for real, relative to
// kFilesDir (a folder with a small CSV); only inputs that mention /proc, /sys or /dev are skipped,
// so that no run reads something of this machine that changes from one execution to the next.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace hil::fuzz {

#ifdef HIL_FUZZ_FILES_DIR
inline constexpr const char* kFilesDir = HIL_FUZZ_FILES_DIR;
#else
inline constexpr const char* kFilesDir = "/nonexistent-dir";
#endif

inline bool names_a_special_file(const std::string& text) {
  return text.find("/proc") != std::string::npos || text.find("/sys") != std::string::npos ||
         text.find("/dev") != std::string::npos || text.find('\\') != std::string::npos;
}

inline std::string as_text(const uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace hil::fuzz
