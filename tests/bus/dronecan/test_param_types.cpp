// The configuration services (GetSet, ExecuteOpcode, RestartNode, hil.control.Session):
// - signatures and sizes computed from the copies of the standard definitions in bus/dronecan/dsdl
//   (and the project's own file), against the C++ constants and the values the DroneCAN tools
//   publish for the standard ones;
// - every C++ layout against a generic encoder driven by the parsed definition (unions, nested
//   types, void padding, dynamic arrays with and without the tail-array optimisation);
// - round trips at the limits, saturation, and each decode error with its reason;
// - a whole GetSet exchange through the transfer layer and the catalog's receiver.
#include <gtest/gtest.h>

#include <bit>
#include <string>
#include <vector>

#include "hil/dronecan/bits.hpp"
#include "hil/dronecan/catalog.hpp"
#include "hil/dronecan/dsdl.hpp"
#include "hil/dronecan/node.hpp"

namespace hil::dronecan {
namespace {

using dsdl::Registry;

Registry standard_and_project() {
  Registry r;
  r.add_directory(HIL_STANDARD_DSDL_DIR);
  r.add_directory(HIL_DSDL_DIR);
  return r;
}

TEST(ParamTypes, StandardFilesAreTheOnesTheProjectUses) {
  Registry r;
  r.add_directory(HIL_STANDARD_DSDL_DIR);
  const std::vector<std::string> want{
      "uavcan.equipment.esc.RawCommand",     "uavcan.equipment.esc.Status",
      "uavcan.protocol.GetNodeInfo",         "uavcan.protocol.HardwareVersion",
      "uavcan.protocol.NodeStatus",          "uavcan.protocol.RestartNode",
      "uavcan.protocol.SoftwareVersion",     "uavcan.protocol.param.Empty",
      "uavcan.protocol.param.ExecuteOpcode", "uavcan.protocol.param.GetSet",
      "uavcan.protocol.param.NumericValue",  "uavcan.protocol.param.Value"};
  EXPECT_EQ(r.names(), want);
  EXPECT_EQ(r.get("uavcan.protocol.param.GetSet").default_dtid, 11);
  EXPECT_EQ(r.get("uavcan.protocol.param.ExecuteOpcode").default_dtid, 10);
  EXPECT_EQ(r.get("uavcan.protocol.RestartNode").default_dtid, 5);
}

TEST(ParamTypes, NormalizedTextOfGetSet) {
  const Registry r = standard_and_project();
  // Written here from the standard's definition: comments and constants gone, cast modes explicit,
  // nested types by full name, void fields by width, "---" between request and response.
  EXPECT_EQ(dsdl::normalized_text(r.get("uavcan.protocol.param.GetSet")),
            "uavcan.protocol.param.GetSet\nsaturated uint13 index\nuavcan.protocol.param.Value value\n"
            "saturated uint8[<=92] name\n---\nvoid5\nuavcan.protocol.param.Value value\nvoid5\n"
            "uavcan.protocol.param.Value default_value\nvoid6\nuavcan.protocol.param.NumericValue max_value\n"
            "void6\nuavcan.protocol.param.NumericValue min_value\nsaturated uint8[<=92] name");
  EXPECT_EQ(dsdl::normalized_text(r.get("uavcan.protocol.param.Value")),
            "uavcan.protocol.param.Value\n@union\nuavcan.protocol.param.Empty empty\nsaturated int64 "
            "integer_value\nsaturated float32 real_value\nsaturated uint8 boolean_value\nsaturated "
            "uint8[<=128] string_value");
  EXPECT_EQ(dsdl::normalized_text(r.get("uavcan.protocol.param.Empty")), "uavcan.protocol.param.Empty");
}

TEST(ParamTypes, SignaturesFromTheFiles) {
  const Registry r = standard_and_project();
  // The values the DroneCAN tools and libraries publish for the standard services.
  EXPECT_EQ(r.data_type_signature("uavcan.protocol.param.GetSet"), 0xA7B622F939D1A4D5ULL);
  EXPECT_EQ(r.data_type_signature("uavcan.protocol.param.ExecuteOpcode"), 0x3B131AC5EB69D2CDULL);
  EXPECT_EQ(r.data_type_signature("uavcan.protocol.RestartNode"), 0x569E05394A3017F0ULL);
  // The files the project always used agree with the copies (the other test transcribes them).
  EXPECT_EQ(r.data_type_signature("uavcan.protocol.NodeStatus"), NodeStatus::kSignature);
  EXPECT_EQ(r.data_type_signature("uavcan.protocol.GetNodeInfo"), GetNodeInfoResponse::kSignature);
  EXPECT_EQ(r.data_type_signature("uavcan.equipment.esc.RawCommand"), RawCommand::kSignature);
  EXPECT_EQ(r.data_type_signature("uavcan.equipment.esc.Status"), EscStatus::kSignature);
  // And the C++ constants are those values.
  EXPECT_EQ(GetSetRequest::kSignature, r.data_type_signature(GetSetRequest::kFullName));
  EXPECT_EQ(GetSetResponse::kSignature, r.data_type_signature(GetSetResponse::kFullName));
  EXPECT_EQ(ExecuteOpcodeRequest::kSignature, r.data_type_signature(ExecuteOpcodeRequest::kFullName));
  EXPECT_EQ(RestartNodeRequest::kSignature, r.data_type_signature(RestartNodeRequest::kFullName));
  EXPECT_EQ(SessionRequest::kSignature, r.data_type_signature(SessionRequest::kFullName))
      << "signature from the file: 0x" << std::hex << r.data_type_signature(SessionRequest::kFullName);
  EXPECT_EQ(SessionResponse::kSignature, SessionRequest::kSignature);
  EXPECT_EQ(r.get(SessionRequest::kFullName).default_dtid, SessionRequest::kDefaultDtid);
}

template <class Rq, class Rs>
void expect_sizes(const Registry& r) {
  SCOPED_TRACE(std::string(Rq::kFullName));
  EXPECT_EQ(r.max_bytes(Rq::kFullName, false, false), Rq::kMaxBytesClassic);
  EXPECT_EQ(r.max_bytes(Rq::kFullName, true, false), Rq::kMaxBytesFd);
  EXPECT_EQ(r.max_bytes(Rq::kFullName, false, true), Rs::kMaxBytesClassic);
  EXPECT_EQ(r.max_bytes(Rq::kFullName, true, true), Rs::kMaxBytesFd);
}

TEST(ParamTypes, SizesFromTheFiles) {
  const Registry r = standard_and_project();
  expect_sizes<GetSetRequest, GetSetResponse>(r);
  expect_sizes<ExecuteOpcodeRequest, ExecuteOpcodeResponse>(r);
  expect_sizes<RestartNodeRequest, RestartNodeResponse>(r);
  expect_sizes<SessionRequest, SessionResponse>(r);
  // By hand: Value = 3-bit tag + its largest member (8-bit length + 128 bytes) = 1035 bits.
  EXPECT_EQ(r.max_bits("uavcan.protocol.param.Value", true), 1035U);
  EXPECT_EQ(r.max_bits("uavcan.protocol.param.NumericValue", true), 66U);
  // Every response fits the receivers' slots (sized for GetNodeInfo).
  EXPECT_LE(GetSetResponse::kMaxBytesFd, GetNodeInfoResponse::kMaxBytesFd);
}

// ---- a generic encoder driven by the parsed definition -------------------------------------------

// A value tree: primitives carry their raw bits; a struct's items are its non-void fields in order;
// a union is {tag, items[0] = the member's value}; an array's items are its elements.
struct GV {
  uint64_t raw = 0;
  unsigned tag = 0;
  std::vector<GV> items;
};
GV prim(uint64_t v) {
  return GV{v, 0, {}};
}
GV node(std::vector<GV> items) {
  return GV{0, 0, std::move(items)};
}
GV alt(unsigned tag, GV v) {
  return GV{0, tag, {std::move(v)}};
}
GV bytes_of(std::string_view s) {
  GV g;
  for (char c : s) g.items.push_back(prim(static_cast<uint8_t>(c)));
  return g;
}

class Generic {
 public:
  explicit Generic(const Registry& r) : r_(r) {}

  std::vector<uint8_t> encode(const std::vector<dsdl::Field>& fields, bool is_union, const GV& v, bool fd) {
    std::vector<uint8_t> buf(512, 0);
    BitWriter w(buf);
    fields_(w, fields, is_union, v, !fd);
    EXPECT_FALSE(w.error());
    buf.resize(w.size_bytes());
    return buf;
  }

 private:
  void fields_(BitWriter& w, const std::vector<dsdl::Field>& fields, bool is_union, const GV& v,
               bool tao_last) {
    if (is_union) {
      const std::size_t n = fields.size();
      const auto tag_bits = static_cast<unsigned>(std::bit_width(std::max<std::size_t>(n - 1, 1)));
      w.write(v.tag, tag_bits);
      field_(w, fields.at(v.tag), v.items.at(0), false);
      return;
    }
    std::size_t k = 0;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const dsdl::Field& f = fields[i];
      if (f.category == dsdl::Category::kVoid) {
        w.write_void(f.bits);
        continue;
      }
      field_(w, f, v.items.at(k++), tao_last && i + 1 == fields.size());
    }
    EXPECT_EQ(k, v.items.size());
  }
  void field_(BitWriter& w, const dsdl::Field& f, const GV& v, bool tao) {
    dsdl::Field elem = f;
    elem.array = dsdl::ArrayMode::kNone;
    switch (f.array) {
      case dsdl::ArrayMode::kNone: type_(w, f, v, tao); return;
      case dsdl::ArrayMode::kStatic:
        EXPECT_EQ(v.items.size(), f.array_max);
        for (const GV& e : v.items) type_(w, elem, e, false);
        return;
      case dsdl::ArrayMode::kDynamic: {
        EXPECT_LE(v.items.size(), f.array_max);
        // TAO: only primitive elements of >= 8 bits occur in these types.
        const bool prefix = !(tao && f.category != dsdl::Category::kCompound && f.bits >= 8);
        if (prefix) w.write(v.items.size(), static_cast<unsigned>(std::bit_width(f.array_max)));
        for (const GV& e : v.items) type_(w, elem, e, false);
        return;
      }
    }
  }
  void type_(BitWriter& w, const dsdl::Field& f, const GV& v, bool tao) {
    if (f.category != dsdl::Category::kCompound) {
      w.write(v.raw, f.bits);
      return;
    }
    const dsdl::Definition& d = r_.get(f.compound);
    fields_(w, d.request, d.request_union, v, tao);
  }
  const Registry& r_;
};

template <class T>
std::vector<uint8_t> cpp_encode(const T& m, Transport t) {
  std::vector<uint8_t> buf(T::kMaxBytesFd);
  const std::size_t n = encode(m, buf, t);
  EXPECT_NE(n, kEncodeFailed);
  buf.resize(n == kEncodeFailed ? 0 : n);
  return buf;
}

uint64_t f32(float x) {
  return std::bit_cast<uint32_t>(x);
}
uint64_t i64(int64_t x) {
  return static_cast<uint64_t>(x);
}
GV empty_value() {
  return alt(0, node({}));
}

TEST(ParamTypes, GetSetLayoutsMatchTheFile) {
  const Registry r = standard_and_project();
  Generic g(r);
  const dsdl::Definition& d = r.get("uavcan.protocol.param.GetSet");
  for (const Transport t : {Transport::kClassic, Transport::kFd}) {
    SCOPED_TRACE(t == Transport::kFd ? "fd" : "classic");
    const bool fd = t == Transport::kFd;
    GetSetRequest rq;
    rq.index = 4242;
    rq.value = ParamValue::real(7.2F);
    rq.set_name("vm.x.stiffness");
    EXPECT_EQ(cpp_encode(rq, t),
              g.encode(d.request, false,
                       node({prim(4242), alt(2, prim(f32(7.2F))), bytes_of("vm.x.stiffness")}), fd));
    rq.value = ParamValue::integer(-5);
    rq.set_name("");
    EXPECT_EQ(cpp_encode(rq, t),
              g.encode(d.request, false, node({prim(4242), alt(1, prim(i64(-5))), bytes_of("")}), fd));
    rq.value = ParamValue::string("generic");
    rq.set_name("vm.coupling");
    EXPECT_EQ(cpp_encode(rq, t),
              g.encode(d.request, false,
                       node({prim(4242), alt(4, bytes_of("generic")), bytes_of("vm.coupling")}), fd));
    rq.value = ParamValue{};
    EXPECT_EQ(cpp_encode(rq, t),
              g.encode(d.request, false, node({prim(4242), empty_value(), bytes_of("vm.coupling")}), fd));

    GetSetResponse rs;
    rs.value = ParamValue::integer(40);
    rs.default_value = ParamValue::boolean(true);
    rs.max_value = ParamNumericValue::integer(127);
    rs.min_value = ParamNumericValue::real(-1.5F);
    rs.set_name("nodes.ground_station");
    EXPECT_EQ(cpp_encode(rs, t), g.encode(d.response, false,
                                          node({alt(1, prim(40)), alt(3, prim(1)), alt(1, prim(127)),
                                                alt(2, prim(f32(-1.5F))), bytes_of("nodes.ground_station")}),
                                          fd));
    GetSetResponse none;  // "no such parameter": everything empty
    EXPECT_EQ(
        cpp_encode(none, t),
        g.encode(d.response, false,
                 node({empty_value(), empty_value(), alt(0, node({})), alt(0, node({})), bytes_of("")}), fd));
  }
}

TEST(ParamTypes, OtherServiceLayoutsMatchTheFiles) {
  const Registry r = standard_and_project();
  Generic g(r);
  const auto& eo = r.get("uavcan.protocol.param.ExecuteOpcode");
  EXPECT_EQ(cpp_encode(ExecuteOpcodeRequest{1, -3}, Transport::kClassic),
            g.encode(eo.request, false, node({prim(1), prim(i64(-3) & 0xFFFFFFFFFFFFULL)}), false));
  EXPECT_EQ(cpp_encode(ExecuteOpcodeResponse{7, true}, Transport::kClassic),
            g.encode(eo.response, false, node({prim(7), prim(1)}), false));
  const auto& rn = r.get("uavcan.protocol.RestartNode");
  EXPECT_EQ(cpp_encode(RestartNodeRequest{RestartNodeRequest::kMagicNumber}, Transport::kClassic),
            g.encode(rn.request, false, node({prim(0xACCE551B1EULL)}), false));
  EXPECT_EQ(cpp_encode(RestartNodeResponse{true}, Transport::kClassic),
            g.encode(rn.response, false, node({prim(1)}), false));
  const auto& se = r.get("hil.control.Session");
  EXPECT_EQ(cpp_encode(SessionRequest{SessionRequest::kOpcodeStart}, Transport::kClassic),
            g.encode(se.request, false, node({prim(1)}), false));
  const SessionResponse sr{SessionResponse::kStatusArmed, true, 7, 123456, 0x0123456789ABCDEFULL};
  EXPECT_EQ(cpp_encode(sr, Transport::kClassic),
            g.encode(se.response, false,
                     node({prim(1), prim(1), prim(7), prim(123456), prim(0x0123456789ABCDEFULL)}), false));
}

// ---- round trips, saturation, errors ------------------------------------------------------------

template <class T>
T roundtrip(const T& m, Transport t = Transport::kClassic) {
  const auto bytes = cpp_encode(m, t);
  T out;
  EXPECT_EQ(decode(bytes, out, t), DecodeStatus::kOk);
  return out;
}

TEST(ParamTypes, RoundTripsAtTheLimits) {
  for (const Transport t : {Transport::kClassic, Transport::kFd}) {
    GetSetRequest rq;
    rq.index = 8191;
    rq.value = ParamValue::string(std::string(128, 'x'));
    rq.set_name(std::string(92, 'n'));
    EXPECT_EQ(roundtrip(rq, t), rq);
    EXPECT_EQ(cpp_encode(rq, t).size(),
              t == Transport::kFd ? GetSetRequest::kMaxBytesFd : GetSetRequest::kMaxBytesClassic);
    GetSetResponse rs;
    rs.value = ParamValue::string(std::string(128, 'v'));
    rs.default_value = ParamValue::string(std::string(128, 'd'));
    rs.max_value = ParamNumericValue::integer(INT64_MAX);
    rs.min_value = ParamNumericValue::integer(INT64_MIN);
    rs.set_name(std::string(92, 'k'));
    EXPECT_EQ(roundtrip(rs, t), rs);
    EXPECT_EQ(cpp_encode(rs, t).size(),
              t == Transport::kFd ? GetSetResponse::kMaxBytesFd : GetSetResponse::kMaxBytesClassic);
    for (const ParamValue& v : {ParamValue{}, ParamValue::integer(INT64_MIN), ParamValue::real(-0.0F),
                                ParamValue::real(std::numeric_limits<float>::infinity()),
                                ParamValue::boolean(true), ParamValue::string("")}) {
      rq.value = v;
      EXPECT_EQ(roundtrip(rq, t).value, v);
    }
  }
  // Saturation: index to uint13, argument to int48, magic to uint40; names and strings are cut.
  GetSetRequest big;
  big.index = 60000;
  EXPECT_EQ(roundtrip(big).index, 8191);
  big.set_name(std::string(200, 'a'));
  EXPECT_EQ(big.name_len, 92);
  EXPECT_EQ(ParamValue::string(std::string(300, 'a')).string_len, 128);
  EXPECT_EQ(roundtrip(ExecuteOpcodeRequest{0, INT64_MAX}).argument, (int64_t{1} << 47) - 1);
  EXPECT_EQ(roundtrip(ExecuteOpcodeResponse{INT64_MIN, false}).argument, -(int64_t{1} << 47));
  EXPECT_EQ(roundtrip(RestartNodeRequest{~uint64_t{0}}).magic_number, (uint64_t{1} << 40) - 1);
  const SessionResponse s{2, true, 0xFFFFFFFF, 5, ~uint64_t{0}};
  EXPECT_EQ(roundtrip(s), s);
}

TEST(ParamTypes, DecodeErrorsAreNamed) {
  GetSetRequest rq;
  rq.value = ParamValue::integer(1);
  rq.set_name("a");
  auto bytes = cpp_encode(rq, Transport::kClassic);
  GetSetRequest out;
  // Tag 5..7 of Value is not defined: bits 13..15 of the stream (byte 1, low 3 bits).
  auto bad = bytes;
  bad[1] = static_cast<uint8_t>((bad[1] & 0xF8) | 0x07);
  EXPECT_EQ(decode(bad, out), DecodeStatus::kInvalidValue);
  // Cut inside the int64: truncated.
  EXPECT_EQ(decode(std::span<const uint8_t>(bytes.data(), 5), out), DecodeStatus::kTruncated);
  // A name longer than 92 bytes (TAO: the length follows from the payload).
  auto long_name = bytes;
  long_name.insert(long_name.end(), 100, 'z');
  EXPECT_EQ(decode(long_name, out), DecodeStatus::kArrayTooLong);
  // A string value whose length prefix says 200.
  rq.value = ParamValue::string("abc");
  auto sbytes = cpp_encode(rq, Transport::kClassic);
  sbytes[2] = 200;  // the 8-bit length right after index (13) + tag (3)
  EXPECT_EQ(decode(sbytes, out), DecodeStatus::kInvalidValue);
  // NumericValue tag 3 is not defined.
  GetSetResponse rs;
  auto rb = cpp_encode(rs, Transport::kClassic);  // void5+tag3 | void5+tag3 | void6+tag2 | void6+tag2
  rb[2] = 0x03;
  GetSetResponse rout;
  EXPECT_EQ(decode(rb, rout), DecodeStatus::kInvalidValue);
  // Fixed-size services: truncated and trailing bytes.
  ExecuteOpcodeRequest eo;
  auto e = cpp_encode(ExecuteOpcodeRequest{}, Transport::kClassic);
  e.pop_back();
  EXPECT_EQ(decode(e, eo), DecodeStatus::kTruncated);
  auto rn = cpp_encode(RestartNodeRequest{1}, Transport::kClassic);
  rn.push_back(0);
  RestartNodeRequest rno;
  EXPECT_EQ(decode(rn, rno), DecodeStatus::kTrailingBytes);
}

TEST(ParamTypes, ExchangeThroughTheCatalog) {
  // Client 126 asks node 10 for a parameter by name; the server's receiver decodes it, the answer
  // goes back with the same transfer ID and the client's receiver decodes that.
  ServiceClient client(126, Transport::kClassic, kPriorityLow);
  Receiver server_rx({.local_node_id = 10});
  Receiver client_rx({.local_node_id = 126});
  GetSetRequest rq;
  rq.set_name("vm.x.stiffness");
  rq.value = ParamValue::real(7.2F);
  std::array<bus::CanFrame, kServiceMaxFrames<GetSetResponse>> frames{};
  for (int k = 0; k < 3; ++k) {  // transfer IDs advance per request
    const EncodeResult r = client.request(10, GetSetRequest::kDefaultDtid, rq, frames);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(client.last_transfer_id(), k);
    const Receiver::Event* ev = nullptr;
    for (std::size_t i = 0; i < r.frames; ++i) ev = &server_rx.on_frame(frames[i], 1000 * k);
    ASSERT_NE(ev, nullptr);
    ASSERT_TRUE(std::holds_alternative<GetSetRequest>(ev->message));
    EXPECT_EQ(std::get<GetSetRequest>(ev->message), rq);
    GetSetResponse rs;
    rs.value = ParamValue::real(7.2F);
    rs.set_name("vm.x.stiffness");
    const RxTransfer rq_transfer = ev->transfer;
    const EncodeResult a = respond_to(rq_transfer, 10, rs, Transport::kClassic, frames);
    ASSERT_TRUE(a.ok());
    const CanId id = parse_can_id(frames[0].id);
    EXPECT_EQ(id.kind, TransferKind::kResponse);
    EXPECT_EQ(id.source_node_id, 10);
    EXPECT_EQ(id.destination_node_id, 126);
    EXPECT_EQ(id.priority, kPriorityLow);
    const Receiver::Event* back = nullptr;
    for (std::size_t i = 0; i < a.frames; ++i) back = &client_rx.on_frame(frames[i], 1000 * k + 1);
    ASSERT_TRUE(std::holds_alternative<GetSetResponse>(back->message));
    EXPECT_EQ(back->transfer.transfer_id, k);
    EXPECT_EQ(std::get<GetSetResponse>(back->message), rs);
  }
  // The server node ignores requests to other nodes.
  (void)client.request(11, GetSetRequest::kDefaultDtid, rq, frames);
  EXPECT_EQ(server_rx.on_frame(frames[0], 9000).rx, RxStatus::kNotForThisNode);
  EXPECT_EQ(type_name(TransferKind::kRequest, 11, DataTypeIds{}), "uavcan.protocol.param.GetSet");
  EXPECT_EQ(type_name(TransferKind::kResponse, 230, DataTypeIds{}), "hil.control.Session");
  DataTypeIds ids;
  ids.session = 199;
  EXPECT_THROW(ids.validate(), std::invalid_argument);
  ids.session = 231;
  EXPECT_NO_THROW(ids.validate());
  EXPECT_EQ(dtid_of<SessionRequest>(ids), 231);
}

TEST(ParamTypes, ReassemblerResetForgetsTransferIds) {
  // A sender that starts again with the transfer ID it last used is a duplicate until reset().
  Receiver rx({.local_node_id = 10});
  Publisher<NodeStatus> pub(20, NodeStatus::kDefaultDtid, kPriorityLow, Transport::kClassic);
  std::array<bus::CanFrame, 1> f{};
  ASSERT_TRUE(pub.publish(NodeStatus{}, f).ok());
  EXPECT_EQ(rx.on_frame(f[0], 0).rx, RxStatus::kComplete);
  EXPECT_EQ(rx.on_frame(f[0], 10).rx, RxStatus::kDuplicate);
  rx.reset();
  EXPECT_EQ(rx.on_frame(f[0], 20).rx, RxStatus::kComplete);
  EXPECT_EQ(rx.rx_counters()[RxStatus::kComplete], 2U);  // counters stay
}

}  // namespace
}  // namespace hil::dronecan
