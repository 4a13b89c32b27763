// Data type signatures computed from DSDL text by the spec's rule.
// - Standard types: the DSDL of the types we use, transcribed here (with comments and constants, which
//   the normalisation must drop), against the published signatures.
// - The project's own types: the files in bus/dsdl (HIL_DSDL_DIR), against the C++ catalog's
//   constants, sizes and DTIDs; and a field-by-field layout check of each C++ encoder against a
//   generic encoder driven by the parsed file.
#include <gtest/gtest.h>

#include <vector>

#include "hil/dronecan/bits.hpp"
#include "hil/dronecan/catalog.hpp"
#include "hil/dronecan/crc.hpp"
#include "hil/dronecan/dsdl.hpp"

namespace hil::dronecan {
namespace {

using dsdl::Registry;

constexpr const char* kNodeStatus = R"(#
# Abstract node status information.
uint16 MAX_BROADCASTING_PERIOD_MS = 1000
uint16 OFFLINE_TIMEOUT_MS = 3000
uint32 uptime_sec
uint2 HEALTH_OK         = 0     # The node is functioning properly.
uint2 health
uint3 MODE_OPERATIONAL      = 0         # Normal operating mode.
uint3 mode
uint3 sub_mode
uint16 vendor_specific_status_code
)";

constexpr const char* kRawCommand = "int14[<=20] cmd   # [-8192, 8191]\n";

constexpr const char* kEscStatus = R"(
uint32 error_count          # Resets when the motor restarts
float16 voltage             # Volt
float16 current             # Ampere
float16 temperature         # Kelvin
int18 rpm
uint7 power_rating_pct
uint5 esc_index
)";

constexpr const char* kSoftwareVersion = R"(
uint8 major
uint8 minor
uint8 OPTIONAL_FIELD_FLAG_VCS_COMMIT = 1
uint8 OPTIONAL_FIELD_FLAG_IMAGE_CRC  = 2
uint8 optional_field_flags
uint32 vcs_commit
uint64 image_crc
)";

constexpr const char* kHardwareVersion = R"(
uint8 major
uint8 minor
uint8[16] unique_id
uint8[<=255] certificate_of_authenticity
)";

constexpr const char* kGetNodeInfo = R"(
# Full node info request.
---
NodeStatus status
SoftwareVersion software_version
HardwareVersion hardware_version
uint8[<=80] name
)";

constexpr const char* kTimestamp = "uint56 UNKNOWN = 0\ntruncated uint56 usec     # Microseconds\n";

Registry standard_registry() {
  Registry r;
  r.add_text(kNodeStatus, "uavcan.protocol.NodeStatus", 341);
  r.add_text(kRawCommand, "uavcan.equipment.esc.RawCommand", 1030);
  r.add_text(kEscStatus, "uavcan.equipment.esc.Status", 1034);
  r.add_text(kSoftwareVersion, "uavcan.protocol.SoftwareVersion");
  r.add_text(kHardwareVersion, "uavcan.protocol.HardwareVersion");
  r.add_text(kGetNodeInfo, "uavcan.protocol.GetNodeInfo", 1);
  r.add_text(kTimestamp, "uavcan.Timestamp");
  return r;
}

TEST(Signatures, NormalizedTextOfNodeStatus) {
  const Registry r = standard_registry();
  EXPECT_EQ(dsdl::normalized_text(r.get("uavcan.protocol.NodeStatus")),
            "uavcan.protocol.NodeStatus\nsaturated uint32 uptime_sec\nsaturated uint2 health\nsaturated "
            "uint3 mode\n"
            "saturated uint3 sub_mode\nsaturated uint16 vendor_specific_status_code");
  EXPECT_EQ(
      dsdl::normalized_text(r.get("uavcan.protocol.GetNodeInfo")),
      "uavcan.protocol.GetNodeInfo\n---\nuavcan.protocol.NodeStatus status\n"
      "uavcan.protocol.SoftwareVersion software_version\nuavcan.protocol.HardwareVersion hardware_version\n"
      "saturated uint8[<=80] name");
}

TEST(Signatures, StandardTypesMatchPublishedValues) {
  const Registry r = standard_registry();
  EXPECT_EQ(r.data_type_signature("uavcan.protocol.NodeStatus"), 0x0F0868D0C1A7C6F1ULL);
  EXPECT_EQ(r.data_type_signature("uavcan.equipment.esc.RawCommand"), 0x217F5C87D7EC951DULL);
  EXPECT_EQ(r.data_type_signature("uavcan.equipment.esc.Status"), 0xA9AF28AEA2FBB254ULL);
  EXPECT_EQ(r.data_type_signature("uavcan.protocol.SoftwareVersion"), 0xDD46FD376527FEA1ULL);
  EXPECT_EQ(r.data_type_signature("uavcan.protocol.HardwareVersion"), 0x0AD5C4C933F4A0C4ULL);
  EXPECT_EQ(r.data_type_signature("uavcan.protocol.GetNodeInfo"), 0xEE468A8121C46A9EULL);
  EXPECT_EQ(r.data_type_signature("uavcan.Timestamp"), 0x05BD0B5C81087E0DULL);
  // And the catalog's constants are those values.
  EXPECT_EQ(NodeStatus::kSignature, r.data_type_signature("uavcan.protocol.NodeStatus"));
  EXPECT_EQ(RawCommand::kSignature, r.data_type_signature("uavcan.equipment.esc.RawCommand"));
  EXPECT_EQ(EscStatus::kSignature, r.data_type_signature("uavcan.equipment.esc.Status"));
  EXPECT_EQ(GetNodeInfoResponse::kSignature, r.data_type_signature("uavcan.protocol.GetNodeInfo"));
}

TEST(Signatures, StandardSizesMatchTheCatalog) {
  const Registry r = standard_registry();
  EXPECT_EQ(r.max_bytes("uavcan.protocol.NodeStatus", false), NodeStatus::kMaxBytesClassic);
  EXPECT_EQ(r.max_bytes("uavcan.equipment.esc.RawCommand", false), RawCommand::kMaxBytesClassic);
  EXPECT_EQ(r.max_bytes("uavcan.equipment.esc.RawCommand", true), RawCommand::kMaxBytesFd);
  EXPECT_EQ(r.max_bytes("uavcan.equipment.esc.Status", false), EscStatus::kMaxBytesClassic);
  EXPECT_EQ(r.max_bytes("uavcan.protocol.GetNodeInfo", false, true), GetNodeInfoResponse::kMaxBytesClassic);
  EXPECT_EQ(r.max_bytes("uavcan.protocol.GetNodeInfo", true, true), GetNodeInfoResponse::kMaxBytesFd);
  EXPECT_EQ(r.max_bytes("uavcan.protocol.GetNodeInfo", false, false), 0U);
}

TEST(Signatures, ExtensionRuleByHand) {
  // GetNodeInfo = CRC64(normalized) extended by NodeStatus, SoftwareVersion, HardwareVersion in order.
  const Registry r = standard_registry();
  uint64_t h = r.dsdl_signature("uavcan.protocol.GetNodeInfo");
  for (const char* n :
       {"uavcan.protocol.NodeStatus", "uavcan.protocol.SoftwareVersion", "uavcan.protocol.HardwareVersion"}) {
    Crc64We c = Crc64We::resume(h);
    c.add_u64_le(r.data_type_signature(n));
    c.add_u64_le(h);
    h = c.value();
  }
  EXPECT_EQ(h, 0xEE468A8121C46A9EULL);
}

TEST(Dsdl, ParserErrorsNameTheLine) {
  try {
    (void)dsdl::parse("uint8 a\nuint99 b\n", "ns.T", std::nullopt, "ns/T.uavcan");
    FAIL() << "no error";
  } catch (const dsdl::DsdlError& e) {
    EXPECT_NE(std::string(e.what()).find("ns/T.uavcan:2:"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)dsdl::parse("uint8 a b\n", "ns.T"), dsdl::DsdlError);
  EXPECT_THROW((void)dsdl::parse("uint8[<=0] a\n", "ns.T"), dsdl::DsdlError);
  EXPECT_THROW((void)dsdl::parse("saturated void3\n", "ns.T"), dsdl::DsdlError);
  EXPECT_THROW((void)dsdl::parse("---\n---\n", "ns.T"), dsdl::DsdlError);
  EXPECT_THROW((void)dsdl::parse("@assert x\n", "ns.T"), dsdl::DsdlError);
  const auto d = dsdl::parse("uint8[<5] a\nvoid3\n@union\n", "ns.T");
  EXPECT_EQ(d.request[0].array_max, 4U);
  EXPECT_EQ(dsdl::normalized_text(d), "ns.T\n@union\nsaturated uint8[<=4] a\nvoid3");
  const auto [name, dtid] = dsdl::name_from_path("hil/sensors/20600.ImuSample.uavcan");
  EXPECT_EQ(name, "hil.sensors.ImuSample");
  EXPECT_EQ(dtid, 20600);
}

Registry project_registry() {
  Registry r;
  r.add_directory(HIL_DSDL_DIR);
  return r;
}

template <class T>
void expect_type_matches_file(const Registry& r) {
  SCOPED_TRACE(std::string(T::kFullName));
  ASSERT_TRUE(r.contains(T::kFullName));
  const auto& def = r.get(T::kFullName);
  EXPECT_EQ(def.default_dtid, T::kDefaultDtid);
  EXPECT_EQ(r.data_type_signature(T::kFullName), T::kSignature)
      << "signature from the file: 0x" << std::hex << r.data_type_signature(T::kFullName);
  EXPECT_EQ(r.max_bytes(T::kFullName, false), T::kMaxBytesClassic);
  EXPECT_EQ(r.max_bytes(T::kFullName, true), T::kMaxBytesFd);
  EXPECT_GE(*def.default_dtid, 20000);
  EXPECT_LT(*def.default_dtid, 21000);
}

TEST(Signatures, ProjectTypesMatchTheirFiles) {
  const Registry r = project_registry();
  expect_type_matches_file<ImuSample>(r);
  expect_type_matches_file<MocapPose>(r);
  expect_type_matches_file<Wrench>(r);
  expect_type_matches_file<InteractionCommand>(r);
  expect_type_matches_file<InteractionState>(r);
  EXPECT_EQ(r.names().size(), 6U);  // and hil.control.Session (a service: test_param_types.cpp)
}

// A generic encoder driven by a parsed definition: `raw` holds one raw value per primitive (array
// elements one by one), in declaration order. Proves the hand-written C++ encoders lay the fields out
// exactly as the file says (order, widths, voids).
std::vector<uint8_t> generic_encode(const dsdl::Definition& d, const std::vector<uint64_t>& raw) {
  std::vector<uint8_t> buf(64, 0);
  BitWriter w(buf);
  std::size_t k = 0;
  for (const auto& f : d.request) {
    if (f.category == dsdl::Category::kVoid) {
      w.write_void(f.bits);
      continue;
    }
    EXPECT_NE(f.category, dsdl::Category::kCompound);
    EXPECT_NE(f.array, dsdl::ArrayMode::kDynamic);
    const unsigned n = f.array == dsdl::ArrayMode::kStatic ? f.array_max : 1;
    for (unsigned i = 0; i < n; ++i) w.write(raw.at(k++), f.bits);
  }
  EXPECT_EQ(k, raw.size());
  buf.resize(w.size_bytes());
  return buf;
}

template <class T>
std::vector<uint8_t> cpp_encode(const T& m) {
  std::vector<uint8_t> buf(T::kMaxBytesFd);
  buf.resize(encode(m, buf));
  return buf;
}

uint64_t h(float x) {
  return float16_from_float(x);
}
uint64_t f32(float x) {
  return std::bit_cast<uint32_t>(x);
}
uint64_t i15(int v) {
  return static_cast<uint64_t>(v) & 0x7FFF;
}

TEST(Signatures, CppLayoutsMatchTheFiles) {
  const Registry r = project_registry();
  const ImuSample imu{0x00123456789ABCLL, {0.5F, -1, 2}, {3, -4, 5.5F}};
  EXPECT_EQ(cpp_encode(imu), generic_encode(r.get(ImuSample::kFullName), {0x00123456789ABCULL, h(0.5F), h(-1),
                                                                          h(2), h(3), h(-4), h(5.5F)}));
  const Wrench wr{77, {1, 2, 3}, {-1, -2, -3}};
  EXPECT_EQ(cpp_encode(wr),
            generic_encode(r.get(Wrench::kFullName), {77, h(1), h(2), h(3), h(-1), h(-2), h(-3)}));
  // q = (0, 0.6, 0, 0.8): largest is z (index 3); the others w, x, y scaled by 16383*sqrt(2).
  const MocapPose mp{5, {1.25F, -2, 3}, {0, 0.6F, 0, 0.8F}};
  EXPECT_EQ(cpp_encode(mp), generic_encode(r.get(MocapPose::kFullName),
                                           {5, f32(1.25F), f32(-2), f32(3), 3, i15(0), i15(13901), i15(0)}));
  const InteractionCommand ic{
      9, InteractionCommand::Action::kArm, InteractionMode::kInteraction, {1, 0, -1}, {0.5F, 1.5F, -2}, 0.25F,
      10};
  EXPECT_EQ(cpp_encode(ic),
            generic_encode(r.get(InteractionCommand::kFullName),
                           {9, 1, 2, h(1), h(0), h(-1), f32(0.5F), f32(1.5F), f32(-2), h(0.25F), h(10)}));
  InteractionState st;
  st.timestamp_us = 123;
  st.mode = InteractionMode::kHold;
  st.armed = true;
  st.failsafe_action = InteractionState::FailsafeAction::kLand;
  st.failsafe_reason = InteractionState::FailsafeReason::kMocapSilence;
  st.p_v_W = {1, 2, 3};
  st.v_v_W = {-1, -2, -3};
  st.f_ext_W = {4, 5, 6};
  EXPECT_EQ(cpp_encode(st),
            generic_encode(r.get(InteractionState::kFullName),
                           {123, 1, 1, 2, 2, f32(1), f32(2), f32(3), h(-1), h(-2), h(-3), h(4), h(5), h(6)}));
}

}  // namespace
}  // namespace hil::dronecan
