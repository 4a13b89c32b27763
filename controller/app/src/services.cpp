#include "hil/controller_node/services.hpp"

#include <charconv>
#include <cmath>
#include <exception>
#include <variant>

#include "hil/control/params_yaml.hpp"
#include "hil/controller_node/report.hpp"

namespace hil::controller_node {

namespace dc = hil::dronecan;
using control::ParamKind;

double shortest_decimal(float f) {
  if (!std::isfinite(f)) return static_cast<double>(f);
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, f);  // the shortest form that reads back to f
  double d = static_cast<double>(f);
  (void)std::from_chars(buf, r.ptr, d);
  return d;
}

std::optional<double> value_from_wire(const control::ParamSpec& s, const dc::ParamValue& v) {
  using Tag = dc::ParamValue::Tag;
  switch (s.kind) {
    case ParamKind::kReal:
      if (v.tag == Tag::kReal) return shortest_decimal(v.real_value);
      if (v.tag == Tag::kInteger) return static_cast<double>(v.integer_value);
      return std::nullopt;
    case ParamKind::kInt:
      if (v.tag == Tag::kInteger) return static_cast<double>(v.integer_value);
      if (v.tag == Tag::kReal && std::isfinite(v.real_value) && std::round(v.real_value) == v.real_value)
        return static_cast<double>(v.real_value);
      return std::nullopt;
    case ParamKind::kBool:
      if (v.tag == Tag::kBoolean) return v.boolean_value != 0 ? 1.0 : 0.0;
      if (v.tag == Tag::kInteger && (v.integer_value == 0 || v.integer_value == 1))
        return static_cast<double>(v.integer_value);
      return std::nullopt;
    case ParamKind::kChoice:
      if (v.tag == Tag::kString) {
        if (const auto i = control::choice_index(s, v.string_view())) return static_cast<double>(*i);
        return std::nullopt;
      }
      if (v.tag == Tag::kInteger) return static_cast<double>(v.integer_value);
      return std::nullopt;
  }
  return std::nullopt;
}

dc::ParamValue value_to_wire(const control::ParamSpec& s, double v) {
  switch (s.kind) {
    case ParamKind::kReal: return dc::ParamValue::real(static_cast<float>(v));
    case ParamKind::kInt: return dc::ParamValue::integer(std::llround(v));
    case ParamKind::kBool: return dc::ParamValue::boolean(v != 0);
    case ParamKind::kChoice: return dc::ParamValue::string(control::format_value(s, v));
  }
  return {};
}

namespace {

dc::ParamNumericValue bound_to_wire(const control::ParamSpec& s, double v) {
  if (s.kind == ParamKind::kReal) return dc::ParamNumericValue::real(static_cast<float>(v));
  if (s.kind == ParamKind::kInt) return dc::ParamNumericValue::integer(std::llround(v));
  return {};  // booleans and choices: not applicable (the standard)
}

std::string clash(uint8_t node_id, const control::NodesConfig& n) {
  auto is = [&](uint8_t id) { return id == node_id; };
  if (is(n.ground_station) || is(n.imu) || is(n.mocap) || (node_id >= n.esc_base && node_id < n.esc_base + 4))
    return "would give another node this node's ID " + std::to_string(node_id);
  return {};
}

}  // namespace

ParamServer::ParamServer(const control::ParamValues& values, std::string file, uint8_t node_id)
    : values_(values), file_(std::move(file)), node_id_(node_id) {}

std::optional<control::ParamId> ParamServer::lookup(const dc::GetSetRequest& rq) const {
  if (rq.name_len > 0) return control::find_param(rq.name_view());
  if (rq.index < control::kParamCount) return control::param_table()[rq.index].id;
  return std::nullopt;
}

std::optional<ParamServer::Proposal> ParamServer::propose(control::ParamId id, const dc::ParamValue& value,
                                                          bool in_flight, std::string& why) const {
  const control::ParamSpec& s = control::spec(id);
  std::optional<double> v = value_from_wire(s, value);
  // A real that reads as the float32 of the value in force is that value (a client writing back
  // what it read changes nothing, and the exact double stays).
  if (v && s.kind == ParamKind::kReal && static_cast<float>(*v) == static_cast<float>(values_.get(id)))
    v = values_.get(id);
  if (!v) {
    why = "a value of that type does not fit this parameter";
    return std::nullopt;
  }
  if (const std::string bad = control::check_value(s, *v); !bad.empty()) {
    why = bad;
    return std::nullopt;
  }
  if (in_flight && !s.safe_in_flight && *v != values_.get(id)) {
    why = "not safe to change in flight (armed, IMU samples arriving)";
    return std::nullopt;
  }
  // Setting a value that is already in force changes nothing, in flight or not: no rebuild.
  Proposal p{values_, {}, s.safe_in_flight || *v == values_.get(id)};
  p.values.set(id, *v);
  try {
    p.config = control::make_config(p.values);
  } catch (const std::exception& e) {
    why = e.what();
    return std::nullopt;
  }
  if (const std::string c = clash(node_id_, p.config.nodes); !c.empty()) {
    why = c;
    return std::nullopt;
  }
  return p;
}

dc::GetSetResponse ParamServer::describe(control::ParamId id) const {
  const control::ParamSpec& s = control::spec(id);
  dc::GetSetResponse r;
  r.value = value_to_wire(s, values_.get(id));
  r.default_value = value_to_wire(s, s.default_value);
  r.max_value = bound_to_wire(s, s.max);
  r.min_value = bound_to_wire(s, s.min);
  r.set_name(s.key);
  return r;
}

std::string ParamServer::save() const {
  if (file_.empty()) return "no parameter file (--params)";
  try {
    write_file_atomic(file_, control::params_yaml_text(values_,
                                                       "Controller parameters, saved by hil-controller "
                                                       "(uavcan.protocol.param.ExecuteOpcode SAVE)."));
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

std::optional<ParamServer::Proposal> ParamServer::erase(std::string& why) const {
  Proposal p{control::ParamValues{}, {}, false};
  try {
    p.config = control::make_config(p.values);
  } catch (const std::exception& e) {
    why = e.what();
    return std::nullopt;
  }
  if (const std::string c = clash(node_id_, p.config.nodes); !c.empty()) {
    why = "the defaults " + c;
    return std::nullopt;
  }
  if (file_.empty()) {
    why = "no parameter file (--params)";
    return std::nullopt;
  }
  try {
    write_file_atomic(file_, control::params_yaml_text(p.values,
                                                       "Controller parameters: the defaults, written by "
                                                       "hil-controller (ExecuteOpcode ERASE)."));
  } catch (const std::exception& e) {
    why = e.what();
    return std::nullopt;
  }
  return p;
}

ServiceAction answer_pending(ControllerNode& node, ParamServer& params, bool in_flight,
                             std::span<const bus::CanFrame>& frames) {
  ServiceAction act;
  frames = {};
  const ServiceRequest* rq = node.pending_request();
  if (rq == nullptr) return act;
  const uint8_t client = rq->can_id.source_node_id;
  if (const auto* gs = std::get_if<dc::GetSetRequest>(&rq->request)) {
    const std::optional<control::ParamId> id = params.lookup(*gs);
    if (!id) {
      frames = node.respond(dc::GetSetResponse{});  // no such parameter: empty name and value
      return act;
    }
    if (!gs->value.empty()) {
      std::string why;
      const std::string_view key = control::spec(*id).key;
      if (const auto p = params.propose(*id, gs->value, in_flight, why)) {
        if (node.apply_config(p->config, p->state_kept)) {
          params.commit(*p);
          act.log = "node " + std::to_string(client) + " set " + std::string(key) + " = " +
                    control::format_value(control::spec(*id), params.values().get(*id));
        } else {
          act.log = "node " + std::to_string(client) + ": " + std::string(key) +
                    " not changed: the force limit cannot hold the operator's bound with these gains";
        }
      } else {
        act.log = "node " + std::to_string(client) + ": " + std::string(key) + " not changed: " + why;
      }
    }
    frames = node.respond(params.describe(*id));
    return act;
  }
  if (const auto* op = std::get_if<dc::ExecuteOpcodeRequest>(&rq->request)) {
    dc::ExecuteOpcodeResponse r;
    std::string why;
    if (op->opcode == dc::ExecuteOpcodeRequest::kOpcodeSave) {
      why = params.save();
      r.ok = why.empty();
      act.log = r.ok ? "parameters saved to " + params.file() : "SAVE failed: " + why;
    } else if (op->opcode == dc::ExecuteOpcodeRequest::kOpcodeErase) {
      if (in_flight) {
        act.log = "ERASE refused: in flight";
      } else if (const auto p = params.erase(why); p && node.apply_config(p->config, false)) {
        params.commit(*p);
        r.ok = true;
        act.log = "parameters erased: defaults in force and written to " + params.file();
      } else {
        act.log = "ERASE failed: " + why;
      }
    } else {
      act.log = "ExecuteOpcode: unknown opcode " + std::to_string(op->opcode);
    }
    if (!r.ok) r.argument = 1;  // an error code (the standard defines none yet)
    frames = node.respond(r);
    return act;
  }
  if (const auto* rs = std::get_if<dc::RestartNodeRequest>(&rq->request)) {
    dc::RestartNodeResponse r;
    if (rs->magic_number != dc::RestartNodeRequest::kMagicNumber) {
      act.log = "RestartNode refused: wrong magic number";
    } else if (in_flight) {
      act.log = "RestartNode refused: in flight";
    } else {
      r.ok = true;
      act.restart = true;
      act.log = "RestartNode from node " + std::to_string(client) + ": restarting";
    }
    frames = node.respond(r);
    return act;
  }
  if (const auto* se = std::get_if<dc::SessionRequest>(&rq->request)) {
    dc::SessionResponse r;
    if (se->opcode == dc::SessionRequest::kOpcodeStart) {
      if (in_flight) {
        r.status = dc::SessionResponse::kStatusArmed;
        act.log = "session START refused: in flight";
      } else {
        node.start_session();
        act.log =
            "session " + std::to_string(node.sessions()) + " started (node " + std::to_string(client) + ")";
      }
    } else if (se->opcode != dc::SessionRequest::kOpcodeQuery) {
      r.status = dc::SessionResponse::kStatusBadOpcode;
    }
    r.armed = node.controller().armed();
    r.session = node.sessions();
    r.cycles = static_cast<uint32_t>(std::min<uint64_t>(node.session_cycles(), UINT32_MAX));
    r.params_fingerprint = control::params_fingerprint();
    frames = node.respond(r);
    return act;
  }
  return act;
}

}  // namespace hil::controller_node
