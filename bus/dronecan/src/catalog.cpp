#include "hil/dronecan/catalog.hpp"

#include <stdexcept>
#include <string>

namespace hil::dronecan {

void DataTypeIds::validate() const {
  const std::pair<const char*, uint16_t> fields[] = {{"imu_sample", imu_sample},
                                                     {"mocap_pose", mocap_pose},
                                                     {"wrench", wrench},
                                                     {"interaction_command", interaction_command},
                                                     {"interaction_state", interaction_state}};
  for (const auto& [name, v] : fields)
    if (v < 20000 || v >= 21000)
      throw std::invalid_argument(std::string("DataTypeIds.") + name + " = " + std::to_string(v) +
                                  " is outside the vendor range [20000, 21000)");
  for (std::size_t i = 0; i < std::size(fields); ++i)
    for (std::size_t j = i + 1; j < std::size(fields); ++j)
      if (fields[i].second == fields[j].second)
        throw std::invalid_argument(std::string("DataTypeIds.") + fields[i].first + " and " +
                                    fields[j].first + " are both " + std::to_string(fields[i].second));
  if (session < 200 || session > 255)
    throw std::invalid_argument("DataTypeIds.session = " + std::to_string(session) +
                                " is outside the vendor service range [200, 256)");
}

namespace {
template <class T>
constexpr CatalogEntry entry(TransferKind kind, uint16_t dtid) {
  return CatalogEntry{T::kFullName, kind, dtid, T::kSignature, T::kMaxBytesClassic, T::kMaxBytesFd};
}
}  // namespace

std::array<CatalogEntry, kCatalogSize> catalog(const DataTypeIds& ids) noexcept {
  using K = TransferKind;
  return {
      entry<NodeStatus>(K::kMessage, NodeStatus::kDefaultDtid),
      entry<RawCommand>(K::kMessage, RawCommand::kDefaultDtid),
      entry<EscStatus>(K::kMessage, EscStatus::kDefaultDtid),
      entry<GetNodeInfoRequest>(K::kRequest, GetNodeInfoRequest::kDefaultDtid),
      entry<GetNodeInfoResponse>(K::kResponse, GetNodeInfoResponse::kDefaultDtid),
      entry<ImuSample>(K::kMessage, ids.imu_sample),
      entry<MocapPose>(K::kMessage, ids.mocap_pose),
      entry<Wrench>(K::kMessage, ids.wrench),
      entry<InteractionCommand>(K::kMessage, ids.interaction_command),
      entry<InteractionState>(K::kMessage, ids.interaction_state),
      entry<GetSetRequest>(K::kRequest, GetSetRequest::kDefaultDtid),
      entry<GetSetResponse>(K::kResponse, GetSetResponse::kDefaultDtid),
      entry<ExecuteOpcodeRequest>(K::kRequest, ExecuteOpcodeRequest::kDefaultDtid),
      entry<ExecuteOpcodeResponse>(K::kResponse, ExecuteOpcodeResponse::kDefaultDtid),
      entry<RestartNodeRequest>(K::kRequest, RestartNodeRequest::kDefaultDtid),
      entry<RestartNodeResponse>(K::kResponse, RestartNodeResponse::kDefaultDtid),
      entry<SessionRequest>(K::kRequest, ids.session),
      entry<SessionResponse>(K::kResponse, ids.session),
  };
}

const CatalogEntry* find_entry(const std::array<CatalogEntry, kCatalogSize>& cat, TransferKind kind,
                               uint16_t dtid) noexcept {
  for (const auto& e : cat)
    if (e.kind == kind && e.dtid == dtid) return &e;
  return nullptr;
}

void register_catalog(Reassembler& r, const DataTypeIds& ids) {
  for (const auto& e : catalog(ids))
    r.add_type(e.kind, e.dtid, e.signature,
               r.config().transport == Transport::kFd ? e.max_bytes_fd : e.max_bytes_classic);
}

namespace {
template <class T>
DecodeStatus decode_as(const RxTransfer& t, Message& out) noexcept {
  T& m = out.emplace<T>();
  const DecodeStatus s = decode(t.payload, m, t.transport);
  if (s != DecodeStatus::kOk) out.emplace<std::monostate>();
  return s;
}
}  // namespace

DecodeStatus decode_message(const RxTransfer& t, const DataTypeIds& ids, Message& out) noexcept {
  const uint16_t d = t.can_id.data_type_id;
  switch (t.can_id.kind) {
    case TransferKind::kRequest:
      if (d == GetNodeInfoRequest::kDefaultDtid) return decode_as<GetNodeInfoRequest>(t, out);
      if (d == GetSetRequest::kDefaultDtid) return decode_as<GetSetRequest>(t, out);
      if (d == ExecuteOpcodeRequest::kDefaultDtid) return decode_as<ExecuteOpcodeRequest>(t, out);
      if (d == RestartNodeRequest::kDefaultDtid) return decode_as<RestartNodeRequest>(t, out);
      if (d == ids.session) return decode_as<SessionRequest>(t, out);
      break;
    case TransferKind::kResponse:
      if (d == GetNodeInfoResponse::kDefaultDtid) return decode_as<GetNodeInfoResponse>(t, out);
      if (d == GetSetResponse::kDefaultDtid) return decode_as<GetSetResponse>(t, out);
      if (d == ExecuteOpcodeResponse::kDefaultDtid) return decode_as<ExecuteOpcodeResponse>(t, out);
      if (d == RestartNodeResponse::kDefaultDtid) return decode_as<RestartNodeResponse>(t, out);
      if (d == ids.session) return decode_as<SessionResponse>(t, out);
      break;
    case TransferKind::kMessage:
      if (d == NodeStatus::kDefaultDtid) return decode_as<NodeStatus>(t, out);
      if (d == RawCommand::kDefaultDtid) return decode_as<RawCommand>(t, out);
      if (d == EscStatus::kDefaultDtid) return decode_as<EscStatus>(t, out);
      if (d == ids.imu_sample) return decode_as<ImuSample>(t, out);
      if (d == ids.mocap_pose) return decode_as<MocapPose>(t, out);
      if (d == ids.wrench) return decode_as<Wrench>(t, out);
      if (d == ids.interaction_command) return decode_as<InteractionCommand>(t, out);
      if (d == ids.interaction_state) return decode_as<InteractionState>(t, out);
      break;
  }
  out.emplace<std::monostate>();
  return DecodeStatus::kUnknownType;
}

std::string_view type_name(TransferKind kind, uint16_t dtid, const DataTypeIds& ids) noexcept {
  const auto cat = catalog(ids);
  const CatalogEntry* e = find_entry(cat, kind, dtid);
  return e ? e->full_name : std::string_view{};
}

}  // namespace hil::dronecan
