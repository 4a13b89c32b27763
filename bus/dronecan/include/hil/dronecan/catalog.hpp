// The vehicle message catalog: every DroneCAN type the project sends or receives, its run-time data
// type ID, and decoding of a received transfer into a typed message.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <type_traits>
#include <variant>

#include "hil/dronecan/codec_status.hpp"
#include "hil/dronecan/hil_types.hpp"
#include "hil/dronecan/param_types.hpp"
#include "hil/dronecan/reassembler.hpp"
#include "hil/dronecan/standard_types.hpp"

namespace hil::dronecan {

/// Data type IDs of the project's own types. The spec wants vendor DTIDs changeable by the end user;
/// every node builds its publishers and receivers from one of these (e.g. loaded from parameters).
struct DataTypeIds {
  uint16_t imu_sample = ImuSample::kDefaultDtid;
  uint16_t mocap_pose = MocapPose::kDefaultDtid;
  uint16_t wrench = Wrench::kDefaultDtid;
  uint16_t interaction_command = InteractionCommand::kDefaultDtid;
  uint16_t interaction_state = InteractionState::kDefaultDtid;
  uint16_t session = SessionRequest::kDefaultDtid;  ///< a service: vendor range [200, 256)

  /// Throws std::invalid_argument naming the field if a message DTID is outside the vendor range
  /// [20000, 21000), two of them are equal, or the session service's is outside [200, 256).
  void validate() const;
  friend bool operator==(const DataTypeIds&, const DataTypeIds&) = default;
};

/// A decoded transfer of any catalog type (monostate = nothing decoded).
using Message =
    std::variant<std::monostate, NodeStatus, RawCommand, EscStatus, GetNodeInfoRequest, GetNodeInfoResponse,
                 ImuSample, MocapPose, Wrench, InteractionCommand, InteractionState, GetSetRequest,
                 GetSetResponse, ExecuteOpcodeRequest, ExecuteOpcodeResponse, RestartNodeRequest,
                 RestartNodeResponse, SessionRequest, SessionResponse>;

/// One entry of the catalog as the wire sees it.
struct CatalogEntry {
  std::string_view full_name;
  TransferKind kind;  ///< kMessage, or kRequest/kResponse for the two halves of a service
  uint16_t dtid;
  uint64_t signature;
  std::size_t max_bytes_classic;
  std::size_t max_bytes_fd;
};

inline constexpr std::size_t kCatalogSize = 18;

/// The catalog with the given DTIDs (standard types at their standard DTIDs).
[[nodiscard]] std::array<CatalogEntry, kCatalogSize> catalog(const DataTypeIds& ids) noexcept;

/// The entry of (kind, dtid), or nullptr.
[[nodiscard]] const CatalogEntry* find_entry(const std::array<CatalogEntry, kCatalogSize>& cat,
                                             TransferKind kind, uint16_t dtid) noexcept;

/// The DTID of a message or service type T under `ids`.
template <class T>
[[nodiscard]] constexpr uint16_t dtid_of(const DataTypeIds& ids) noexcept {
  if constexpr (std::is_same_v<T, ImuSample>)
    return ids.imu_sample;
  else if constexpr (std::is_same_v<T, MocapPose>)
    return ids.mocap_pose;
  else if constexpr (std::is_same_v<T, Wrench>)
    return ids.wrench;
  else if constexpr (std::is_same_v<T, InteractionCommand>)
    return ids.interaction_command;
  else if constexpr (std::is_same_v<T, InteractionState>)
    return ids.interaction_state;
  else if constexpr (std::is_same_v<T, SessionRequest> || std::is_same_v<T, SessionResponse>)
    return ids.session;
  else
    return T::kDefaultDtid;
}

/// Registers every catalog type with a reassembler (throws as Reassembler::add_type does).
void register_catalog(Reassembler& r, const DataTypeIds& ids);

/// Decodes a complete transfer into `out` (monostate on error). kUnknownType for types not in the catalog.
[[nodiscard]] DecodeStatus decode_message(const RxTransfer& t, const DataTypeIds& ids, Message& out) noexcept;

/// Full type name of a (kind, dtid), or "" when not in the catalog.
[[nodiscard]] std::string_view type_name(TransferKind kind, uint16_t dtid, const DataTypeIds& ids) noexcept;

}  // namespace hil::dronecan
