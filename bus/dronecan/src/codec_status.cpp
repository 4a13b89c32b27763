#include "hil/dronecan/codec_status.hpp"

namespace hil::dronecan {

const char* to_string(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kTruncated: return "payload truncated";
    case DecodeStatus::kTrailingBytes: return "trailing bytes after the last field";
    case DecodeStatus::kArrayTooLong: return "dynamic array longer than its maximum";
    case DecodeStatus::kInvalidValue: return "field value not defined by the type";
    case DecodeStatus::kUnknownType: return "no decoder for this data type";
    case DecodeStatus::kCount: break;
  }
  return "unknown";
}

}  // namespace hil::dronecan
