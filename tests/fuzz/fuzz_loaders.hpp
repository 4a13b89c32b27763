// Shared by the loader fuzz targets (scenario, world, parameters, faults): the input as text, and the
// rule that keeps a fuzz input from naming files. A world or scenario may name a push profile CSV
// by path, which the loader opens; an arbitrary input could name a device file (/dev/zero never
// ends), so inputs that mention "csv" are skipped and that path is left to the unit tests. A
// backslash is skipped too: a double-quoted YAML key can spell "csv" with escapes ("\x63sv").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace hil::fuzz {

inline bool names_a_file(const std::string& text) {
  return text.find("csv") != std::string::npos || text.find('\\') != std::string::npos;
}

inline std::string as_text(const uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace hil::fuzz
