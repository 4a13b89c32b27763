// Small text helpers shared by every writer of run and sweep folders.
#pragma once

#include <string>
#include <string_view>

namespace hil::harness {

/// Writes `text` to `path` through `path`.tmp and a rename, so a reader (or a crash) never sees a
/// half-written file. Throws std::runtime_error naming the file when it cannot be written.
void write_file_atomically(const std::string& path, const std::string& text);

/// `s` escaped for an XML attribute or text node; control characters other than newline and tab
/// (not allowed in XML 1.0) are dropped.
[[nodiscard]] std::string xml_escape(std::string_view s);

}  // namespace hil::harness
