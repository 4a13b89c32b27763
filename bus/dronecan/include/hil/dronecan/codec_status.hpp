// Result codes of the DSDL message codec.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hil::dronecan {

/// Why a payload could not be decoded into a typed message. Every value is a counted reason.
enum class DecodeStatus : uint8_t {
  kOk = 0,
  kTruncated,      ///< payload ends before the type's fixed fields do
  kTrailingBytes,  ///< classic CAN: whole bytes left after the last field (FD: zero padding is allowed)
  kArrayTooLong,   ///< dynamic array longer than its declared maximum (prefix or TAO count)
  kInvalidValue,   ///< a field value the type does not define (e.g. an enum code)
  kUnknownType,    ///< no decoder for this (kind, data type ID)
  kCount
};

inline constexpr std::size_t kDecodeStatusCount = static_cast<std::size_t>(DecodeStatus::kCount);

[[nodiscard]] const char* to_string(DecodeStatus s) noexcept;

/// Returned by encode() when the output buffer is smaller than the type's maximum size.
inline constexpr std::size_t kEncodeFailed = static_cast<std::size_t>(-1);

}  // namespace hil::dronecan
