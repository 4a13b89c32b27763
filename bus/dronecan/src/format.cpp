#include "hil/dronecan/format.hpp"

#include <cmath>
#include <cstdio>

#include "hil/json/json.hpp"

namespace hil::dronecan {

namespace {

void visit(const NodeStatus& m, FieldVisitor& v) {
  v.u("uptime_sec", m.uptime_sec);
  static constexpr const char* kHealth[] = {"ok", "warning", "error", "critical"};
  v.text("health", kHealth[m.health & 3]);
  static constexpr const char* kMode[] = {"operational", "initialization", "maintenance", "software_update",
                                          "reserved4",   "reserved5",      "reserved6",   "offline"};
  v.text("mode", kMode[m.mode & 7]);
  v.u("sub_mode", m.sub_mode);
  v.u("vendor_specific_status_code", m.vendor_specific_status_code);
}
void visit(const RawCommand& m, FieldVisitor& v) {
  v.ints("cmd", m.values());
}
void visit(const EscStatus& m, FieldVisitor& v) {
  v.u("error_count", m.error_count);
  v.f("voltage", m.voltage);
  v.f("current", m.current);
  v.f("temperature", m.temperature);
  v.i("rpm", m.rpm);
  v.u("power_rating_pct", m.power_rating_pct);
  v.u("esc_index", m.esc_index);
}
void visit(const GetNodeInfoRequest&, FieldVisitor&) {}
void visit(const GetNodeInfoResponse& m, FieldVisitor& v) {
  visit(m.status, v);
  const auto& sw = m.software_version;
  v.u("sw_major", sw.major);
  v.u("sw_minor", sw.minor);
  v.u("sw_optional_field_flags", sw.optional_field_flags);
  v.u("sw_vcs_commit", sw.vcs_commit);
  v.u("sw_image_crc", sw.image_crc);
  const auto& hw = m.hardware_version;
  v.u("hw_major", hw.major);
  v.u("hw_minor", hw.minor);
  v.bytes("hw_unique_id", hw.unique_id);
  v.bytes("hw_certificate_of_authenticity", std::span<const uint8_t>(hw.coa.data(), hw.coa_len));
  v.text("name", m.name_view());
}
void visit(const ImuSample& m, FieldVisitor& v) {
  v.i("timestamp_us", m.timestamp_us);
  v.floats("angular_velocity_B", m.angular_velocity_B);
  v.floats("specific_force_B", m.specific_force_B);
}
void visit(const MocapPose& m, FieldVisitor& v) {
  v.i("timestamp_us", m.timestamp_us);
  v.floats("p_WB_W", m.p_WB_W);
  v.floats("q_WB", m.q_WB);
}
void visit(const Wrench& m, FieldVisitor& v) {
  v.i("timestamp_us", m.timestamp_us);
  v.floats("force_S", m.force_S);
  v.floats("torque_S", m.torque_S);
}
void visit(const InteractionCommand& m, FieldVisitor& v) {
  v.u("sequence", m.sequence);
  v.text("action", to_string(m.action));
  v.text("mode", to_string(m.mode));
  v.floats("f_v_W", m.f_v_W);
  v.floats("p_ref_W", m.p_ref_W);
  v.f("yaw_ref", m.yaw_ref);
  v.f("contact_force_limit", m.contact_force_limit);
}
void visit(const InteractionState& m, FieldVisitor& v) {
  v.i("timestamp_us", m.timestamp_us);
  v.text("mode", to_string(m.mode));
  v.b("armed", m.armed);
  v.text("failsafe_action", to_string(m.failsafe_action));
  v.text("failsafe_reason", to_string(m.failsafe_reason));
  v.u("failsafe_reason_code", static_cast<uint8_t>(m.failsafe_reason));
  v.floats("p_v_W", m.p_v_W);
  v.floats("v_v_W", m.v_v_W);
  v.floats("f_ext_W", m.f_ext_W);
}

std::string value_text(const ParamValue& p) {
  char buf[48];
  switch (p.tag) {
    case ParamValue::Tag::kEmpty: return "empty";
    case ParamValue::Tag::kInteger: return "integer:" + std::to_string(p.integer_value);
    case ParamValue::Tag::kReal: std::snprintf(buf, sizeof buf, "real:%.9g", p.real_value); return buf;
    case ParamValue::Tag::kBoolean: return p.boolean_value ? "boolean:true" : "boolean:false";
    case ParamValue::Tag::kString: return "string:" + std::string(p.string_view());
  }
  return "?";
}
std::string numeric_text(const ParamNumericValue& p) {
  char buf[48];
  switch (p.tag) {
    case ParamNumericValue::Tag::kEmpty: return "empty";
    case ParamNumericValue::Tag::kInteger: return "integer:" + std::to_string(p.integer_value);
    case ParamNumericValue::Tag::kReal: std::snprintf(buf, sizeof buf, "real:%.9g", p.real_value); return buf;
  }
  return "?";
}
void visit(const GetSetRequest& m, FieldVisitor& v) {
  v.u("index", m.index);
  v.text("value", value_text(m.value));
  v.text("name", m.name_view());
}
void visit(const GetSetResponse& m, FieldVisitor& v) {
  v.text("value", value_text(m.value));
  v.text("default_value", value_text(m.default_value));
  v.text("max_value", numeric_text(m.max_value));
  v.text("min_value", numeric_text(m.min_value));
  v.text("name", m.name_view());
}
void visit(const ExecuteOpcodeRequest& m, FieldVisitor& v) {
  v.text("opcode", m.opcode == ExecuteOpcodeRequest::kOpcodeSave    ? "save"
                   : m.opcode == ExecuteOpcodeRequest::kOpcodeErase ? "erase"
                                                                    : "unknown");
  v.u("opcode_code", m.opcode);
  v.i("argument", m.argument);
}
void visit(const ExecuteOpcodeResponse& m, FieldVisitor& v) {
  v.i("argument", m.argument);
  v.b("ok", m.ok);
}
void visit(const RestartNodeRequest& m, FieldVisitor& v) {
  v.u("magic_number", m.magic_number);
}
void visit(const RestartNodeResponse& m, FieldVisitor& v) {
  v.b("ok", m.ok);
}
void visit(const SessionRequest& m, FieldVisitor& v) {
  v.text("opcode", m.opcode == SessionRequest::kOpcodeQuery   ? "query"
                   : m.opcode == SessionRequest::kOpcodeStart ? "start"
                                                              : "unknown");
  v.u("opcode_code", m.opcode);
}
void visit(const SessionResponse& m, FieldVisitor& v) {
  v.text("status", m.status == SessionResponse::kStatusOk          ? "ok"
                   : m.status == SessionResponse::kStatusArmed     ? "armed"
                   : m.status == SessionResponse::kStatusBadOpcode ? "bad_opcode"
                                                                   : "unknown");
  v.b("armed", m.armed);
  v.u("session", m.session);
  v.u("cycles", m.cycles);
  v.u("params_fingerprint", m.params_fingerprint);
}

// Appends items as "[a,b,c]" (append-only: GCC 12 warns falsely on "," + std::string temporaries).
template <class Seq, class Fn>
std::string list(const Seq& v, Fn fn) {
  std::string s = "[";
  bool first = true;
  for (const auto& x : v) {
    if (!first) s.push_back(',');
    first = false;
    s.append(fn(x));
  }
  s.push_back(']');
  return s;
}

std::string num(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

class TextVisitor final : public FieldVisitor {
 public:
  std::string out;
  void u(std::string_view n, uint64_t v) override { put(n, std::to_string(v)); }
  void i(std::string_view n, int64_t v) override { put(n, std::to_string(v)); }
  void f(std::string_view n, double v) override { put(n, num(v)); }
  void b(std::string_view n, bool v) override { put(n, v ? "true" : "false"); }
  void text(std::string_view n, std::string_view v) override { put(n, std::string(v)); }
  void floats(std::string_view n, std::span<const float> v) override {
    put(n, list(v, [](auto x) { return num(x); }));
  }
  void ints(std::string_view n, std::span<const int32_t> v) override {
    put(n, list(v, [](auto x) { return std::to_string(x); }));
  }
  void bytes(std::string_view n, std::span<const uint8_t> v) override {
    std::string s;
    char buf[4];
    for (uint8_t x : v) {
      std::snprintf(buf, sizeof buf, "%02X", x);
      s += buf;
    }
    put(n, s.empty() ? "-" : s);
  }

 private:
  void put(std::string_view n, const std::string& v) {
    if (!out.empty()) out += ' ';
    out.append(n);
    out += '=';
    out += v;
  }
};

class JsonVisitor final : public FieldVisitor {
 public:
  json::Json out = json::Json::object();
  void u(std::string_view n, uint64_t v) override { out[key(n)] = v; }
  void i(std::string_view n, int64_t v) override { out[key(n)] = v; }
  void f(std::string_view n, double v) override { out[key(n)] = json_number(v); }
  void b(std::string_view n, bool v) override { out[key(n)] = v; }
  void text(std::string_view n, std::string_view v) override { out[key(n)] = json_bytes(v); }
  void floats(std::string_view n, std::span<const float> v) override {
    json::Json& a = out[key(n)] = json::Json::array();
    for (const float x : v) a.push_back(json_number(x));
  }
  void ints(std::string_view n, std::span<const int32_t> v) override {
    json::Json& a = out[key(n)] = json::Json::array();
    for (const int32_t x : v) a.push_back(x);
  }
  void bytes(std::string_view n, std::span<const uint8_t> v) override {
    json::Json& a = out[key(n)] = json::Json::array();
    for (const uint8_t x : v) a.push_back(x);
  }

 private:
  static std::string key(std::string_view n) { return std::string(n); }  // field names are ASCII
};

}  // namespace

void visit_fields(const Message& m, FieldVisitor& v) {
  std::visit(
      [&](const auto& msg) {
        if constexpr (!std::is_same_v<std::decay_t<decltype(msg)>, std::monostate>) visit(msg, v);
      },
      m);
}

std::string_view message_type_name(const Message& m) noexcept {
  return std::visit(
      [](const auto& msg) -> std::string_view {
        using T = std::decay_t<decltype(msg)>;
        if constexpr (std::is_same_v<T, std::monostate>)
          return {};
        else
          return T::kFullName;
      },
      m);
}

std::string fields_text(const Message& m) {
  TextVisitor v;
  visit_fields(m, v);
  return v.out;
}

json::Json fields_json_value(const Message& m) {
  JsonVisitor v;
  visit_fields(m, v);
  return std::move(v.out);
}

std::string fields_json(const Message& m) {
  return json::text_line(fields_json_value(m), true);
}

json::Json json_bytes(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x80) {
      out += c;
    } else {  // U+0080..U+00FF in UTF-8
      out += static_cast<char>(0xC0 | (u >> 6));
      out += static_cast<char>(0x80 | (u & 0x3F));
    }
  }
  return out;
}

json::Json json_number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  return json::number(json::rounded(v, "%.9g"));  // a whole number as an integer, as "%.9g" writes it
}

}  // namespace hil::dronecan
