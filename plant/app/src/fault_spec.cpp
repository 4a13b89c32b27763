#include "hil/plant_app/fault_spec.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <sstream>

#include "hil/input/input_file.hpp"
#include "hil/input/numbers.hpp"
#include "hil/input/yaml_document.hpp"

namespace hil::plant_app {
namespace {

using Keys = std::initializer_list<const char*>;

std::string where_of(const std::string& file, const YAML::Mark& m) {
  if (m.is_null()) return file;
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

[[noreturn]] void fail(const std::string& file, const YAML::Mark& m, const std::string& path,
                       const std::string& msg) {
  throw FaultSpecError(where_of(file, m) + ": " + path + ": " + msg);
}

std::string got(const YAML::Node& n) {
  if (n.IsScalar()) return ", got '" + n.Scalar() + "'";
  if (n.IsSequence()) return ", got a list";
  if (n.IsMap()) return ", got a mapping";
  return ", got nothing";
}

std::string fmt(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

/// One mapping: keys checked against `allowed` (unknown and duplicate keys are errors).
class Map {
 public:
  Map(const YAML::Node& node, std::string file, std::string path, Keys allowed)
      : file_(std::move(file)), path_(std::move(path)), mark_(node.Mark()) {
    if (!node.IsMap()) fail(file_, node.Mark(), path_, "expected a mapping" + got(node));
    for (const auto& kv : node) {
      const std::string key = kv.first.Scalar();
      bool ok = false;
      for (const char* a : allowed) ok = ok || key == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(file_, kv.first.Mark(), join(key), "unknown key (allowed here: " + list + ")");
      }
      if (entries_.count(key) != 0) fail(file_, kv.first.Mark(), join(key), "given twice");
      entries_.emplace(key, std::make_pair(kv.first, kv.second));
    }
  }
  [[nodiscard]] std::string join(const std::string& key) const { return path_ + "." + key; }
  [[nodiscard]] bool has(const std::string& key) const { return entries_.count(key) != 0; }
  [[nodiscard]] const YAML::Node& node(const std::string& key) const { return entries_.at(key).second; }
  [[nodiscard]] YAML::Mark key_mark(const std::string& key) const { return entries_.at(key).first.Mark(); }
  /// Where an error about the value of `key` is reported (the key for an empty value or an alias).
  [[nodiscard]] YAML::Mark value_mark(const std::string& key) const {
    const auto& kv = entries_.at(key);
    return input::value_mark(kv.first, kv.second);
  }
  [[noreturn]] void fail_at(const std::string& key, const std::string& msg) const {
    if (key.empty() || !has(key)) fail(file_, mark_, path_, msg);
    fail(file_, value_mark(key), join(key), msg);
  }

  double number(const std::string& key, double lo, double hi) const {
    const YAML::Node& n = node(key);
    double v = 0;
    if (!n.IsScalar() || input::parse_real(n.Scalar(), v) != input::NumberError::kNone)
      fail(file_, value_mark(key), join(key), "expected a finite decimal number" + got(n));
    if (v < lo || v > hi)
      fail(file_, value_mark(key), join(key), "must be in [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(v));
    return v;
  }
  double number_or(const std::string& key, double def, double lo, double hi) const {
    return has(key) ? number(key, lo, hi) : def;
  }
  int64_t integer(const std::string& key, int64_t lo, int64_t hi) const {
    const YAML::Node& n = node(key);
    int64_t v = 0;
    const input::NumberError e =
        n.IsScalar() ? input::parse_int64(n.Scalar(), v) : input::NumberError::kSyntax;
    if (e == input::NumberError::kSyntax)
      fail(file_, value_mark(key), join(key), "expected a decimal integer" + got(n));
    if (e == input::NumberError::kRange)
      fail(file_, value_mark(key), join(key),
           "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + n.Scalar());
    if (v < lo || v > hi)
      fail(file_, value_mark(key), join(key),
           "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
    return v;
  }
  int64_t integer_or(const std::string& key, int64_t def, int64_t lo, int64_t hi) const {
    return has(key) ? integer(key, lo, hi) : def;
  }
  bool boolean_or(const std::string& key, bool def) const {
    if (!has(key)) return def;
    const YAML::Node& n = node(key);
    if (n.IsScalar()) {
      try {
        return n.as<bool>();
      } catch (const YAML::Exception&) {
      }
    }
    fail(file_, value_mark(key), join(key), "expected true or false" + got(n));
  }
  /// One of `choices` (index into it).
  std::size_t choice(const std::string& key, std::initializer_list<const char*> choices) const {
    const YAML::Node& n = node(key);
    std::string list;
    for (const char* c : choices) list += std::string(list.empty() ? "" : ", ") + c;
    if (!n.IsScalar()) fail(file_, value_mark(key), join(key), "expected one of " + list + got(n));
    std::size_t i = 0;
    for (const char* c : choices) {
      if (n.Scalar() == c) return i;
      ++i;
    }
    fail(file_, value_mark(key), join(key), "must be one of " + list + ", got '" + n.Scalar() + "'");
  }
  std::array<double, 3> vec3_or(const std::string& key, double lo, double hi) const {
    std::array<double, 3> v{};
    if (!has(key)) return v;
    const YAML::Node& n = node(key);
    if (!n.IsSequence() || n.size() != 3)
      fail(file_, value_mark(key), join(key), "expected a list of 3 numbers" + got(n));
    for (std::size_t i = 0; i < 3; ++i) {
      const YAML::Node e = n[i];
      double x = 0;
      const bool ok = e.IsScalar() && input::parse_real(e.Scalar(), x) == input::NumberError::kNone;
      const std::string p = join(key) + "[" + std::to_string(i) + "]";
      const YAML::Mark at = input::element_mark(value_mark(key), e);
      if (!ok) fail(file_, at, p, "expected a finite decimal number" + got(e));
      if (x < lo || x > hi)
        fail(file_, at, p, "must be in [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(x));
      v[i] = x;
    }
    return v;
  }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

 private:
  std::string file_;
  std::string path_;
  YAML::Mark mark_;
  std::map<std::string, std::pair<YAML::Node, YAML::Node>> entries_;
};

constexpr const char* kMessages[] = {"any",        "imu",           "mocap",
                                     "esc_status", "node_status",   "interaction_command",
                                     "wrench",     "get_node_info", "raw_command"};

bool single_frame_only(FaultMessage m) {
  // On classic CAN these transfers always fit one frame (no CRC): NodeStatus (7 B), RawCommand (<= 7 B).
  return m == FaultMessage::kNodeStatus || m == FaultMessage::kRawCommand;
}

int64_t to_us(double s) {
  return static_cast<int64_t>(std::llround(s * 1e6));
}

void read_trigger(const Map& m, FaultTrigger& t) {
  if (m.has("probability") && m.has("every"))
    m.fail_at("every", "give either probability or every, not both");
  if (m.has("probability")) {
    t.probability = m.number("probability", 0.0, 1.0);
    if (t.probability <= 0.0) m.fail_at("probability", "must be > 0 (a fault that never acts)");
  }
  if (m.has("every")) t.every = static_cast<uint32_t>(m.integer("every", 1, 1000000));
}

std::string trigger_text(const FaultTrigger& t) {
  if (t.probability < 1.0) return " p=" + fmt(t.probability);
  if (t.every > 1) return " every " + std::to_string(t.every);
  return "";
}

void read_frames(const Map& m, FaultEntry& e) {
  FrameFault& f = e.frames;
  f.message = static_cast<FaultMessage>(
      m.has("message")
          ? m.choice("message", {"any", "imu", "mocap", "esc_status", "node_status", "interaction_command",
                                 "wrench", "get_node_info", "raw_command"})
          : 0);
  f.direction = m.has("direction") && m.choice("direction", {"tx", "rx"}) == 1 ? FaultDirection::kRx
                                                                               : FaultDirection::kTx;
  if (f.message == FaultMessage::kRawCommand && !m.has("direction")) f.direction = FaultDirection::kRx;
  const bool rx = f.direction == FaultDirection::kRx;
  switch (f.message) {
    case FaultMessage::kImu:
    case FaultMessage::kMocap:
    case FaultMessage::kEscStatus:
    case FaultMessage::kInteractionCommand:
    case FaultMessage::kWrench:
      if (rx)
        m.fail_at("direction", std::string(kMessages[static_cast<int>(f.message)]) +
                                   " is sent by the plant: direction tx");
      break;
    case FaultMessage::kRawCommand:
      if (!rx) m.fail_at("direction", "raw_command is received by the plant: direction rx");
      break;
    default: break;
  }
  f.node = static_cast<int>(m.integer_or("node", -1, 1, 127));
  if (!m.has("action"))
    m.fail_at("", "a frames fault needs an action: drop, delay, duplicate, reorder, corrupt or lose");
  f.action = static_cast<FrameAction>(
      m.choice("action", {"drop", "delay", "duplicate", "reorder", "corrupt", "lose"}));
  read_trigger(m, f.trigger);
  if (f.action == FrameAction::kCorrupt) {
    f.mode = m.has("mode") ? static_cast<CorruptMode>(m.choice("mode", {"bit_flip", "tail", "dlc"}))
                           : CorruptMode::kBitFlip;
    if (f.mode == CorruptMode::kBitFlip) f.bits = static_cast<int>(m.integer_or("bits", 1, 1, 3));
    if (f.mode != CorruptMode::kTail && single_frame_only(f.message))
      m.fail_at("mode",
                std::string(kMessages[static_cast<int>(f.message)]) +
                    " is a single-frame transfer without a CRC: DroneCAN cannot detect a damaged data byte "
                    "in it (on a real bus CAN's own CRC drops such a frame: use action drop), so only mode "
                    "tail applies");
  } else {
    if (m.has("mode")) m.fail_at("mode", "'mode' belongs to action corrupt");
    if (m.has("bits")) m.fail_at("bits", "'bits' belongs to action corrupt, mode bit_flip");
  }
  if (f.mode != CorruptMode::kBitFlip && m.has("bits")) m.fail_at("bits", "'bits' belongs to mode bit_flip");
  if (f.action == FrameAction::kDelay) {
    if (!m.has("delay_s")) m.fail_at("", "action delay needs delay_s");
    f.delay_us = to_us(m.number("delay_s", 0.0, 10.0));
    if (f.delay_us <= 0) m.fail_at("delay_s", "must be > 0");
  } else if (m.has("delay_s")) {
    m.fail_at("delay_s", "'delay_s' belongs to action delay");
  }
  if (rx && f.action == FrameAction::kReorder)
    m.fail_at("action",
              "reorder applies to transfers the plant sends (tx): the plant answers each sample with one "
              "RawCommand in lockstep, so there is nothing to reorder on its receive side");
  if (rx && f.action == FrameAction::kDelay && f.message != FaultMessage::kRawCommand)
    m.fail_at("action", "on the receive side only raw_command can be delayed (the command then acts later)");
  e.label = std::string("frames: ") + to_string(f.action) +
            (f.action == FrameAction::kCorrupt ? std::string("(") + to_string(f.mode) + ")" : "") +
            (f.action == FrameAction::kDelay ? " " + fmt(static_cast<double>(f.delay_us) / 1e6) + " s" : "") +
            " " + to_string(f.message) + (rx ? " rx" : " tx") +
            (f.node > 0 ? " node " + std::to_string(f.node) : "") + trigger_text(f.trigger);
}

void read_sensor(const Map& m, FaultEntry& e) {
  SensorFault& s = e.sensor;
  if (!m.has("device")) m.fail_at("", "a sensor fault needs a device: imu, mocap, wall_ft or hand_ft");
  if (!m.has("mode")) m.fail_at("", "a sensor fault needs a mode: stuck, noise, bias or dropout");
  s.device = static_cast<SensorDevice>(m.choice("device", {"imu", "mocap", "wall_ft", "hand_ft"}));
  s.mode = static_cast<SensorMode>(m.choice("mode", {"stuck", "noise", "bias", "dropout"}));
  s.wall = static_cast<int>(m.integer_or("wall", -1, 0, 63));
  if (m.has("wall") && s.device != SensorDevice::kWallFt)
    m.fail_at("wall", "'wall' belongs to device wall_ft");
  const bool values = s.mode == SensorMode::kNoise || s.mode == SensorMode::kBias;
  const double lo = s.mode == SensorMode::kNoise ? 0.0 : -1e6;
  struct Field {
    const char* key;
    SensorDevice dev1, dev2;
    std::array<double, 3>* out;
  };
  const Field fields[] = {{"gyro_rad_s", SensorDevice::kImu, SensorDevice::kImu, &s.gyro_rad_s},
                          {"accel_m_s2", SensorDevice::kImu, SensorDevice::kImu, &s.accel_m_s2},
                          {"position_m", SensorDevice::kMocap, SensorDevice::kMocap, &s.position_m},
                          {"attitude_rad", SensorDevice::kMocap, SensorDevice::kMocap, &s.attitude_rad},
                          {"force_N", SensorDevice::kWallFt, SensorDevice::kHandFt, &s.force_N},
                          {"torque_N_m", SensorDevice::kWallFt, SensorDevice::kHandFt, &s.torque_N_m}};
  bool any = false;
  for (const Field& f : fields) {
    if (!m.has(f.key)) continue;
    if (!values) m.fail_at(f.key, std::string("'") + f.key + "' belongs to mode noise or bias");
    if (s.device != f.dev1 && s.device != f.dev2)
      m.fail_at(f.key, std::string("'") + f.key + "' does not belong to device " + to_string(s.device));
    *f.out = m.vec3_or(f.key, lo, 1e6);
    any = true;
  }
  if (values && !any)
    m.fail_at("mode", std::string("mode ") + to_string(s.mode) + " needs the values it adds (e.g. " +
                          (s.device == SensorDevice::kImu     ? "gyro_rad_s, accel_m_s2"
                           : s.device == SensorDevice::kMocap ? "position_m, attitude_rad"
                                                              : "force_N, torque_N_m") +
                          ")");
  e.label = std::string("sensor: ") + to_string(s.device) + " " + to_string(s.mode);
}

void read_process(const Map& m, FaultEntry& e) {
  e.kind = FaultKind::kProcess;
  e.process.process =
      m.choice("process", {"controller", "plant"}) == 0 ? ProcessName::kController : ProcessName::kPlant;
  static constexpr std::pair<const char*, int> kSigs[] = {{"KILL", 9},  {"SEGV", 11}, {"ABRT", 6},
                                                          {"TERM", 15}, {"INT", 2},   {"STOP", 19}};
  if (m.has("signal")) {
    const std::size_t i = m.choice("signal", {"KILL", "SEGV", "ABRT", "TERM", "INT", "STOP"});
    e.process.signal_name = kSigs[i].first;
    e.process.signal = kSigs[i].second;
  }
  if (m.has("until_s")) m.fail_at("until_s", "a process fault is an instant (a signal at at_s): no until_s");
  e.label = std::string("process: SIG") + e.process.signal_name + " to " +
            (e.process.process == ProcessName::kController ? "hil-controller" : "hil-plant");
}

FaultEntry read_entry(const YAML::Node& n, const std::string& file, const std::string& path,
                      int64_t duration_us) {
  // Process faults are flat (process, signal); every other kind is one nested mapping.
  static const Keys kAll = {"at_s",  "until_s", "process", "signal",          "frames", "sensor",
                            "motor", "esc",     "flood",   "foreign_command", "bus_off"};
  const Map m(n, file, path, kAll);
  FaultEntry e;
  e.where = where_of(file, n.Mark());
  if (!m.has("at_s")) m.fail_at("", "a fault needs at_s (its start in simulated seconds)");
  const double dur_s = duration_us > 0 ? static_cast<double>(duration_us) / 1e6 : 1e9;
  e.at_us = to_us(m.number("at_s", 0.0, dur_s));
  int kinds = 0;
  for (const char* k : {"process", "frames", "sensor", "motor", "esc", "flood", "foreign_command", "bus_off"})
    kinds += m.has(k) ? 1 : 0;
  if (kinds != 1)
    m.fail_at(
        "",
        kinds == 0
            ? "a fault needs one kind: process, frames, sensor, motor, esc, flood, foreign_command or bus_off"
            : "one kind per fault entry (process, frames, sensor, motor, esc, flood, foreign_command, "
              "bus_off)");
  if (m.has("signal") && !m.has("process")) m.fail_at("signal", "'signal' belongs to a process fault");
  if (m.has("process")) {
    read_process(m, e);
    return e;
  }
  if (m.has("until_s")) {
    e.until_us = to_us(m.number("until_s", 0.0, dur_s));
    if (e.until_us <= e.at_us) m.fail_at("until_s", "must be after at_s");
  }
  if (m.has("frames")) {
    e.kind = FaultKind::kFrames;
    read_frames(
        Map(m.node("frames"), file, m.join("frames"),
            {"message", "direction", "node", "action", "mode", "bits", "delay_s", "probability", "every"}),
        e);
  } else if (m.has("sensor")) {
    e.kind = FaultKind::kSensor;
    read_sensor(Map(m.node("sensor"), file, m.join("sensor"),
                    {"device", "mode", "wall", "gyro_rad_s", "accel_m_s2", "position_m", "attitude_rad",
                     "force_N", "torque_N_m"}),
                e);
  } else if (m.has("motor")) {
    e.kind = FaultKind::kMotor;
    const Map s(m.node("motor"), file, m.join("motor"), {"index", "thrust_scale"});
    if (!s.has("index")) s.fail_at("", "a motor fault needs index (0..3)");
    e.motor.index = static_cast<int>(s.integer("index", 0, 3));
    e.motor.thrust_scale = s.number_or("thrust_scale", 0.0, 0.0, 1.0);
    if (e.motor.thrust_scale >= 1.0) s.fail_at("thrust_scale", "must be below 1 (1 is a healthy motor)");
    e.label = "motor " + std::to_string(e.motor.index) +
              (e.motor.thrust_scale == 0.0 ? std::string(" dead") : " thrust x" + fmt(e.motor.thrust_scale));
  } else if (m.has("esc")) {
    e.kind = FaultKind::kEsc;
    const Map s(m.node("esc"), file, m.join("esc"), {"index", "mode"});
    if (!s.has("index")) s.fail_at("", "an esc fault needs index (0..3)");
    e.esc.index = static_cast<int>(s.integer("index", 0, 3));
    if (s.has("mode")) (void)s.choice("mode", {"silent"});
    e.label = "esc " + std::to_string(e.esc.index) + " silent";
  } else if (m.has("flood")) {
    e.kind = FaultKind::kFlood;
    const Map s(m.node("flood"), file, m.join("flood"), {"node", "rate_hz", "priority", "bus"});
    e.flood.node = static_cast<int>(s.integer_or("node", 99, 1, 127));
    e.flood.rate_hz = s.number_or("rate_hz", 1000.0, 1.0, 100000.0);
    e.flood.priority = static_cast<int>(s.integer_or("priority", 0, 0, 31));
    e.flood.instrument = s.has("bus") && s.choice("bus", {"vehicle", "instrument"}) == 1;
    e.label = "flood: node " + std::to_string(e.flood.node) + " at " + fmt(e.flood.rate_hz) +
              " Hz, priority " + std::to_string(e.flood.priority);
  } else if (m.has("foreign_command")) {
    e.kind = FaultKind::kForeignCommand;
    const Map s(m.node("foreign_command"), file, m.join("foreign_command"),
                {"node", "rate_hz", "arm", "mode"});
    e.foreign.node = static_cast<int>(s.integer_or("node", 41, 1, 127));
    e.foreign.rate_hz = s.number_or("rate_hz", 10.0, 0.1, 1000.0);
    e.foreign.arm = s.boolean_or("arm", false);
    if (s.has("mode"))
      e.foreign.mode = static_cast<int>(s.choice("mode", {"idle", "hold", "interaction", "land"}));
    e.label =
        "foreign_command: node " + std::to_string(e.foreign.node) + " at " + fmt(e.foreign.rate_hz) + " Hz";
  } else {
    e.kind = FaultKind::kBusOff;
    const Map s(m.node("bus_off"), file, m.join("bus_off"), {"bus"});
    e.bus_off.instrument = s.has("bus") && s.choice("bus", {"vehicle", "instrument"}) == 1;
    e.label = std::string("bus_off: the plant's ") + (e.bus_off.instrument ? "instrument" : "vehicle") +
              " endpoint";
  }
  return e;
}

}  // namespace

const char* to_string(FaultMessage m) noexcept {
  const auto i = static_cast<std::size_t>(m);
  return i < std::size(kMessages) ? kMessages[i] : "?";
}
const char* to_string(FrameAction a) noexcept {
  switch (a) {
    case FrameAction::kDrop: return "drop";
    case FrameAction::kDelay: return "delay";
    case FrameAction::kDuplicate: return "duplicate";
    case FrameAction::kReorder: return "reorder";
    case FrameAction::kCorrupt: return "corrupt";
    case FrameAction::kLose: return "lose";
  }
  return "?";
}
const char* to_string(CorruptMode m) noexcept {
  switch (m) {
    case CorruptMode::kBitFlip: return "bit_flip";
    case CorruptMode::kTail: return "tail";
    case CorruptMode::kDlc: return "dlc";
  }
  return "?";
}
const char* to_string(SensorDevice d) noexcept {
  switch (d) {
    case SensorDevice::kImu: return "imu";
    case SensorDevice::kMocap: return "mocap";
    case SensorDevice::kWallFt: return "wall_ft";
    case SensorDevice::kHandFt: return "hand_ft";
  }
  return "?";
}
const char* to_string(SensorMode m) noexcept {
  switch (m) {
    case SensorMode::kStuck: return "stuck";
    case SensorMode::kNoise: return "noise";
    case SensorMode::kBias: return "bias";
    case SensorMode::kDropout: return "dropout";
  }
  return "?";
}
const char* to_string(FaultKind k) noexcept {
  switch (k) {
    case FaultKind::kProcess: return "process";
    case FaultKind::kFrames: return "frames";
    case FaultKind::kSensor: return "sensor";
    case FaultKind::kMotor: return "motor";
    case FaultKind::kEsc: return "esc";
    case FaultKind::kFlood: return "flood";
    case FaultKind::kForeignCommand: return "foreign_command";
    case FaultKind::kBusOff: return "bus_off";
  }
  return "?";
}

bool FaultPlan::has_plant_faults() const noexcept {
  for (const FaultEntry& e : entries)
    if (e.plant_side()) return true;
  return false;
}

FaultPlan parse_fault_list(const YAML::Node& list, const std::string& file, int64_t duration_us) {
  if (!list.IsSequence()) fail(file, list.Mark(), "faults", "expected a list of fault entries" + got(list));
  FaultPlan plan;
  for (std::size_t i = 0; i < list.size(); ++i)
    plan.entries.push_back(read_entry(list[i], file, "faults[" + std::to_string(i) + "]", duration_us));
  return plan;
}

FaultPlan parse_faults_text(const std::string& text, const std::string& file, int64_t duration_us) {
  YAML::Node root;
  if (text.size() > input::kYamlFileMaxBytes)
    throw FaultSpecError(file + ": more than the 1 MiB a YAML input file may have");
  try {
    root = input::load_yaml_document(text, file);
  } catch (const input::YamlDocumentError& e) {
    throw FaultSpecError(e.what());
  }
  if (!root.IsDefined() || root.IsNull()) return {};
  if (!root.IsMap()) fail(file, root.Mark(), "faults", "a faults file is a mapping with a 'faults' list");
  if (!root["faults"]) return {};
  return parse_fault_list(root["faults"], file, duration_us);
}

FaultPlan load_faults_file(const std::string& path, int64_t duration_us) {
  std::string text;
  try {
    text = input::read_input_file(path, input::kYamlFileMaxBytes, "faults file");
  } catch (const input::InputFileError& e) {
    throw FaultSpecError(e.what());
  }
  return parse_faults_text(text, path, duration_us);
}

void check_against_world(const FaultPlan& plan, const WorldShape& w) {
  for (std::size_t i = 0; i < plan.entries.size(); ++i) {
    const FaultEntry& e = plan.entries[i];
    const std::string at = e.where + ": faults[" + std::to_string(i) + "]";
    if (e.kind == FaultKind::kSensor && e.sensor.device == SensorDevice::kWallFt) {
      if (e.sensor.wall >= 0) {
        if (e.sensor.wall >= w.walls || !w.wall_has_sensor[static_cast<std::size_t>(e.sensor.wall)])
          throw FaultSpecError(at + ".sensor.wall: wall " + std::to_string(e.sensor.wall) +
                               " has no F/T sensor");
      } else {
        bool any = false;
        for (bool b : w.wall_has_sensor) any = any || b;
        if (!any) throw FaultSpecError(at + ".sensor.device: no wall has an F/T sensor");
      }
    }
    if (e.kind == FaultKind::kSensor && e.sensor.device == SensorDevice::kHandFt && !w.hand_sensor)
      throw FaultSpecError(at + ".sensor.device: the world has no hand_ft_sensor");
    if (e.kind == FaultKind::kFlood) {
      const double per_step = e.flood.rate_hz * static_cast<double>(w.dt_us) / 1e6;
      if (per_step > 64.0)
        throw FaultSpecError(at + ".flood.rate_hz: more than 64 frames per physics step (" +
                             std::to_string(per_step) + "); the flood is sent at step boundaries");
    }
  }
}

}  // namespace hil::plant_app
