// A small DSDL (UAVCAN v0 / DroneCAN) parser and the data type signature rule (spec 3 "Signature").
//
// Enough of the language for the types this project uses: comments, constants (parsed and dropped),
// cast modes, bool/intN/uintN/floatN, voidN, static arrays T[N], dynamic arrays T[<=N] and T[<N],
// nested compound types by full or namespace-relative name, services (`---`), @union and
// OVERRIDE_SIGNATURE. Used at load/build/test time only: it allocates and throws DsdlError with
// "<source>:<line>: <what>".
//
// Signature rule:
//  - normalized text: full type name, then one line per field ("saturated uint32 uptime_sec",
//    "saturated uint8[<=80] name", "uavcan.protocol.NodeStatus status", "void4"), constants and
//    comments removed, services with a "---" line, "@union" where declared; lines joined by "\n", no
//    trailing newline (pydronecan's exact form);
//  - DSDL signature = CRC-64-WE of that text;
//  - data type signature = the DSDL signature extended (crc.hpp extend_signature) by the data type
//    signature of every compound field, in declaration order (request, then response).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace hil::dronecan::dsdl {

class DsdlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Category : uint8_t { kBool, kUint, kInt, kFloat, kVoid, kCompound };
enum class ArrayMode : uint8_t { kNone, kStatic, kDynamic };

struct Field {
  Category category = Category::kUint;
  unsigned bits = 0;       ///< primitives and void
  bool truncated = false;  ///< cast mode (primitives only)
  std::string compound;    ///< full type name (kCompound)
  ArrayMode array = ArrayMode::kNone;
  unsigned array_max = 0;  ///< static size or dynamic maximum
  std::string name;        ///< empty for void
};

struct Definition {
  std::string full_name;                 ///< e.g. "uavcan.protocol.NodeStatus"
  std::optional<uint16_t> default_dtid;  ///< from the file name
  bool service = false;
  bool request_union = false;  ///< message: the struct; service: the request
  bool response_union = false;
  std::vector<Field> request;  ///< message: its fields; service: the request fields
  std::vector<Field> response;
  std::optional<uint64_t> override_signature;
  std::string source;  ///< where it came from (error messages)
};

/// Parses one definition. `full_name` is "namespace.Type"; `source` names it in errors.
[[nodiscard]] Definition parse(std::string_view text, std::string_view full_name,
                               std::optional<uint16_t> default_dtid = std::nullopt,
                               std::string_view source = "<text>");

/// The normalized definition text the DSDL signature is computed over.
[[nodiscard]] std::string normalized_text(const Definition& def);

/// "uavcan/protocol/341.NodeStatus.uavcan" -> ("uavcan.protocol.NodeStatus", 341).
[[nodiscard]] std::pair<std::string, std::optional<uint16_t>> name_from_path(
    const std::filesystem::path& rel);

/// A set of definitions that can refer to each other.
class Registry {
 public:
  void add(Definition def);
  /// Parses and adds text; returns the full name.
  std::string add_text(std::string_view text, std::string_view full_name,
                       std::optional<uint16_t> dtid = std::nullopt);
  /// Adds every *.uavcan file below root (namespaces from folders). Throws DsdlError on bad files.
  void add_directory(const std::filesystem::path& root);

  [[nodiscard]] const Definition& get(std::string_view full_name) const;
  [[nodiscard]] bool contains(std::string_view full_name) const {
    return defs_.count(std::string(full_name)) != 0;
  }
  [[nodiscard]] std::vector<std::string> names() const;

  [[nodiscard]] uint64_t dsdl_signature(std::string_view full_name) const;
  [[nodiscard]] uint64_t data_type_signature(std::string_view full_name) const;

  /// Largest serialized size in bits on classic CAN (TAO applied to the top-level last array) or on
  /// CAN FD (no TAO). Services: pass which part.
  [[nodiscard]] std::size_t max_bits(std::string_view full_name, bool fd, bool response = false) const;
  [[nodiscard]] std::size_t max_bytes(std::string_view full_name, bool fd, bool response = false) const {
    return (max_bits(full_name, fd, response) + 7) / 8;
  }

 private:
  [[nodiscard]] std::size_t fields_max_bits(const std::vector<Field>& fields, bool is_union,
                                            bool tao_last) const;
  [[nodiscard]] std::size_t field_max_bits(const Field& f, bool tao) const;
  [[nodiscard]] std::size_t type_min_bits(const Field& element) const;
  [[nodiscard]] std::size_t compound_min_bits(std::string_view name) const;

  std::map<std::string, Definition, std::less<>> defs_;
};

}  // namespace hil::dronecan::dsdl
