#include "hil/plant/world_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>
#include <vector>

#include "hil/input/input_file.hpp"
#include "hil/input/numbers.hpp"
#include "hil/input/yaml_document.hpp"
#include "hil/plant/world_keys.hpp"

namespace hil::plant {
namespace {

class Loader {
 public:
  Loader(std::string name, std::string base_dir, std::span<const std::string_view> foreign_keys)
      : name_(std::move(name)),
        base_dir_(std::move(base_dir)),
        foreign_(foreign_keys.begin(), foreign_keys.end()) {}

  World load(const std::string& text);

 private:
  // One YAML mapping: its entries by key, checked on construction against the keys the key table
  // (world_keys.hpp) allows under its path.
  class Map {
   public:
    Map(Loader& l, const YAML::Node& node, std::string path, std::span<const std::string_view> skipped = {})
        : l_(l), path_(std::move(path)) {
      const std::vector<std::string_view> allowed = world_keys_under(path_);
      if (!node.IsMap())
        l.fail(l.at(node, path_), path_.empty() ? "(top level)" : path_, "expected a mapping");
      for (const auto& kv : node) {
        if (!kv.first.IsScalar())
          l.fail(kv.first.Mark(), path_.empty() ? "(top level)" : path_, "keys must be plain names");
        const std::string key = kv.first.Scalar();
        if (std::find(skipped.begin(), skipped.end(), key) != skipped.end()) continue;
        if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
          std::vector<std::string_view> names = allowed;  // a skipped (foreign) key may be meant too
          names.insert(names.end(), skipped.begin(), skipped.end());
          const std::string near = closest_name(key, names);
          l.fail(kv.first.Mark(), join(key),
                 near.empty() ? "unknown key" : "unknown key (did you mean '" + near + "'?)");
        }
        if (entries_.count(key)) l.fail(kv.first.Mark(), join(key), "duplicate key");
        entries_.emplace(key, std::make_pair(kv.first, kv.second));
      }
    }
    std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
    const YAML::Node* get(const std::string& key) {
      const auto it = entries_.find(key);
      if (it == entries_.end()) return nullptr;
      const YAML::Mark m = input::value_mark(it->second.first, it->second.second);
      l_.marks_[join(key)] = m;
      l_.context_[join(key)] = m;
      return &it->second.second;
    }
    bool has(const std::string& key) const { return entries_.count(key) != 0; }

    void num(const char* key, double* out) {
      if (const YAML::Node* n = get(key)) *out = l_.as_double(*n, join(key));
    }
    void integer(const char* key, int64_t* out) {
      if (const YAML::Node* n = get(key)) *out = l_.as_int(*n, join(key));
    }
    void boolean(const char* key, bool* out) {
      if (const YAML::Node* n = get(key)) *out = l_.as_bool(*n, join(key));
    }
    void vec3(const char* key, Vec3* out) {
      if (const YAML::Node* n = get(key)) *out = l_.as_vec<3>(*n, join(key));
    }
    void vec6(const char* key, Vec6* out) {
      if (const YAML::Node* n = get(key)) *out = l_.as_vec<6>(*n, join(key));
    }
    // A time given as `<base>_us` (integer) or `<base>_s` (seconds); at most one of them.
    void time(const std::string& base, int64_t* out) {
      const std::string us = base + "_us";
      const std::string s = base + "_s";
      if (has(us) && has(s))
        l_.fail(l_.at(*get(s), join(s)), join(s), "give either " + us + " or " + s + ", not both");
      if (const YAML::Node* n = get(us)) {
        *out = l_.as_int(*n, join(us));
        l_.marks_[join(s)] = l_.at(*n, join(us));
        l_.spelled_[join(s)] = join(us);
      } else if (const YAML::Node* n2 = get(s)) {
        const double sec = l_.as_double(*n2, join(s));
        if (!std::isfinite(sec) || std::abs(sec) > 1e9)
          l_.fail(l_.at(*n2, join(s)), join(s), "must be a finite time");
        *out = static_cast<int64_t>(std::llround(sec * 1e6));
        l_.marks_[join(us)] = l_.at(*n2, join(s));
        l_.spelled_[join(us)] = join(s);
      }
    }
    const std::string& path() const { return path_; }

   private:
    Loader& l_;
    std::string path_;
    std::map<std::string, std::pair<YAML::Node, YAML::Node>> entries_;  // key -> (key node, value)
  };

  [[noreturn]] void fail(const YAML::Mark& m, const std::string& path, const std::string& msg) const {
    std::ostringstream o;
    o << name_ << ":" << (m.line + 1) << ":" << (m.column + 1) << ": " << path << ": " << msg;
    throw WorldFileError(o.str());
  }

  // Numbers are decimal (hil/input/numbers.hpp): no hexadecimal, no .inf/.nan.
  double as_double(const YAML::Node& n, const std::string& path) const {
    double v = 0.0;
    if (n.IsScalar() && n.Tag() != "!") {
      const input::NumberError e = input::parse_real(n.Scalar(), v);
      if (e == input::NumberError::kNone) return v;
      if (e == input::NumberError::kRange)
        fail(at(n, path), path, "must be finite, got '" + n.Scalar() + "'");
    }
    fail(at(n, path), path, "expected a number" + got(n));
  }
  int64_t as_int(const YAML::Node& n, const std::string& path) const {
    int64_t v = 0;
    if (n.IsScalar() && n.Tag() != "!") {
      const input::NumberError e = input::parse_int64(n.Scalar(), v);
      if (e == input::NumberError::kNone) return v;
      if (e == input::NumberError::kRange)
        fail(at(n, path), path, "'" + n.Scalar() + "' is out of range (a 64-bit integer)");
    }
    fail(at(n, path), path, "expected an integer" + got(n));
  }
  uint64_t as_uint(const YAML::Node& n, const std::string& path) const {
    uint64_t v = 0;
    if (n.IsScalar() && n.Tag() != "!") {
      const input::NumberError e = input::parse_uint64(n.Scalar(), v);
      if (e == input::NumberError::kNone) return v;
      if (e == input::NumberError::kRange)
        fail(at(n, path), path, "'" + n.Scalar() + "' is out of range (0 .. 18446744073709551615)");
    }
    fail(at(n, path), path, "expected a non-negative integer" + got(n));
  }
  bool as_bool(const YAML::Node& n, const std::string& path) const {
    if (n.IsScalar()) {
      try {
        return n.as<bool>();
      } catch (const YAML::Exception&) {
      }
    }
    fail(at(n, path), path, "expected true or false" + got(n));
  }
  std::string as_string(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail(at(n, path), path, "expected a string");
    return n.Scalar();
  }
  template <int N>
  Eigen::Matrix<double, N, 1> as_vec(const YAML::Node& n, const std::string& path) {
    if (!n.IsSequence() || n.size() != N) {
      fail(at(n, path), path, "expected a list of " + std::to_string(N) + " numbers");
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = as_double(element(n, path, i), path + "[" + std::to_string(i) + "]");
    return v;
  }
  // Element i of sequence `seq` (found at `path`), its context recorded for messages.
  YAML::Node element(const YAML::Node& seq, const std::string& path, std::size_t i) {
    YAML::Node e = seq[i];
    const std::string p = path + "[" + std::to_string(i) + "]";
    context_[p] = input::element_mark(at(seq, path), e);
    return e;
  }
  // Where an error about node `n`, found at key path `path`, is reported: its own mark, or the
  // mark recorded for the path (its key) when n is empty or an alias anchored before it.
  YAML::Mark at(const YAML::Node& n, std::string path) const {
    const YAML::Mark own = n.IsDefined() ? n.Mark() : YAML::Mark::null_mark();
    while (!path.empty()) {
      const auto it = context_.find(path);
      if (it != context_.end()) {
        if (!n.IsDefined() || n.IsNull()) return it->second;
        return input::element_mark(it->second, n);
      }
      const size_t cut = path.find_last_of(".[");
      if (cut == std::string::npos) break;
      path.resize(cut);
    }
    return own.line < 0 ? YAML::Mark() : own;
  }
  static std::string got(const YAML::Node& n) {
    if (n.IsScalar()) return ", got '" + n.Scalar() + "'";
    if (n.IsSequence()) return ", got a list";
    if (n.IsMap()) return ", got a mapping";
    return ", got nothing";
  }
  const YAML::Node& seq(const YAML::Node& n, const std::string& path) const {
    if (!n.IsSequence()) fail(at(n, path), path, "expected a list");
    return n;
  }

  void physics(Map m, World* w);
  void vehicle(Map m, VehicleParams* v);
  void initial(Map m, World* w);
  void ft(Map& m, FtSensorParams* p);
  void wall(Map m, WallParams* wall, int64_t dt_us);
  void push(Map m, PushParams* p);
  void read_csv(const YAML::Node& n, const std::string& path, PushParams* p);
  void imu(Map m, ImuParams* p);
  void mocap(Map m, MocapParams* p);
  void esc(Map m, EscParams* p);
  void gs_command(Map m, GroundStationCommand* c);

  // Mark of a validation error's field, or of its nearest recorded ancestor.
  YAML::Mark mark_for(std::string field) const {
    while (!field.empty()) {
      const auto it = marks_.find(field);
      if (it != marks_.end()) return it->second;
      const size_t cut = field.find_last_of(".[");
      if (cut == std::string::npos) break;
      field.resize(cut);
    }
    YAML::Mark top;
    top.line = 0;
    top.column = 0;
    return top;
  }

  std::string name_;
  std::string base_dir_;
  std::vector<std::string_view> foreign_;
  std::map<std::string, YAML::Mark> marks_;
  // A time given as NAME_s is known to the rules as NAME_us too (and the other way round): the key
  // as the file spells it, for messages.
  std::map<std::string, std::string> spelled_;
  std::map<std::string, YAML::Mark> context_;  // key path -> where its value is reported
};

void Loader::physics(Map m, World* w) {
  m.integer("dt_us", &w->dt_us);
  m.num("gravity_m_s2", &w->gravity_m_s2);
}

void Loader::vehicle(Map m, VehicleParams* v) {
  if (const YAML::Node* n = m.get("preset")) {
    if (as_string(*n, m.join("preset")) != "pelican")
      fail(at(*n, m.join("preset")), m.join("preset"), "unknown preset (have: pelican)");
  }
  m.num("mass_kg", &v->mass_kg);
  m.vec3("inertia_diag_kg_m2", &v->inertia_diag_kg_m2);
  if (m.has("arm_length_m") && m.has("rotor_positions_B_m")) {
    fail(at(*m.get("rotor_positions_B_m"), m.join("rotor_positions_B_m")), m.join("rotor_positions_B_m"),
         "give either arm_length_m or rotor_positions_B_m, not both");
  }
  if (const YAML::Node* n = m.get("arm_length_m")) {
    v->rotor_positions_B_m = plus_layout(as_double(*n, m.join("arm_length_m")));
    marks_[m.join("rotor_positions_B_m")] = at(*n, m.join("arm_length_m"));
  }
  if (const YAML::Node* n = m.get("rotor_positions_B_m")) {
    const std::string path = m.join("rotor_positions_B_m");
    if (!n->IsSequence() || n->size() != kNumRotors)
      fail(at(*n, path), path, "expected a list of 4 positions");
    for (int i = 0; i < kNumRotors; ++i) {
      v->rotor_positions_B_m[i] = as_vec<3>(element(*n, path, i), path + "[" + std::to_string(i) + "]");
    }
  }
  if (const YAML::Node* n = m.get("rotor_spin")) {
    const Eigen::Vector4d s = as_vec<4>(*n, m.join("rotor_spin"));
    for (int i = 0; i < kNumRotors; ++i) {
      if (s[i] != 1.0 && s[i] != -1.0)
        fail(at(*n, m.join("rotor_spin")), m.join("rotor_spin"), "each entry must be +1 or -1");
      v->rotor_spin[i] = static_cast<int>(s[i]);
    }
  }
  m.num("k_f_N_per_rad2_s2", &v->k_f_N_per_rad2_s2);
  m.num("moment_constant_m", &v->moment_constant_m);
  m.num("omega_max_rad_s", &v->omega_max_rad_s);
  m.num("tau_up_s", &v->tau_up_s);
  m.num("tau_down_s", &v->tau_down_s);
  m.num("rotor_inertia_kg_m2", &v->rotor_inertia_kg_m2);
  m.vec3("drag_linear_N_s_m", &v->drag_linear_N_s_m);
  m.vec3("drag_quadratic_N_s2_m2", &v->drag_quadratic_N_s2_m2);
  m.vec3("drag_angular_N_m_s", &v->drag_angular_N_m_s);
  m.vec3("probe_B_m", &v->probe_B_m);
  if (const YAML::Node* n = m.get("extra_contact_points_B_m")) {
    const std::string path = m.join("extra_contact_points_B_m");
    v->extra_contact_points_B_m.clear();
    for (size_t i = 0; i < seq(*n, path).size(); ++i) {
      const std::string p = path + "[" + std::to_string(i) + "]";
      const YAML::Node e = element(*n, path, i);
      marks_[p] = at(e, p);
      v->extra_contact_points_B_m.push_back(as_vec<3>(e, p));
    }
  }
}

void Loader::initial(Map m, World* w) {
  InitialState& x = w->initial;
  m.vec3("p_WB_W_m", &x.p_WB_W_m);
  if (m.has("q_WB_wxyz") && m.has("rpy_deg")) {
    fail(at(*m.get("rpy_deg"), m.join("rpy_deg")), m.join("rpy_deg"),
         "give either q_WB_wxyz or rpy_deg, not both");
  }
  if (const YAML::Node* n = m.get("q_WB_wxyz")) {
    const Eigen::Vector4d q = as_vec<4>(*n, m.join("q_WB_wxyz"));
    x.q_WB = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  }
  if (const YAML::Node* n = m.get("rpy_deg")) {
    // Aerospace z-y-x sequence: R_WB = Rz(yaw) Ry(pitch) Rx(roll).
    const Vec3 rpy = as_vec<3>(*n, m.join("rpy_deg")) * (std::numbers::pi / 180.0);
    x.q_WB = Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
             Eigen::AngleAxisd(rpy.x(), Vec3::UnitX());
    marks_[m.join("q_WB_wxyz")] = at(*n, m.join("rpy_deg"));
  }
  m.vec3("v_WB_W_m_s", &x.v_WB_W_m_s);
  m.vec3("w_WB_B_rad_s", &x.w_WB_B_rad_s);
  if (const YAML::Node* n = m.get("rotor_speed_rad_s")) {
    const std::string path = m.join("rotor_speed_rad_s");
    if (n->IsScalar() && n->Scalar() == "hover") {
      // k_f ω² = m g / 4 on each rotor.
      const double omega =
          std::sqrt(w->vehicle.mass_kg * w->gravity_m_s2 / (4.0 * w->vehicle.k_f_N_per_rad2_s2));
      x.rotor_speed_rad_s = {omega, omega, omega, omega};
    } else if (n->IsSequence()) {
      const Eigen::Vector4d s = as_vec<4>(*n, path);
      for (int i = 0; i < kNumRotors; ++i) x.rotor_speed_rad_s[i] = s[i];
    } else {
      fail(at(*n, path), path, "expected a list of 4 speeds or 'hover'" + got(*n));
    }
  }
}

void Loader::ft(Map& m, FtSensorParams* p) {
  m.num("rate_hz", &p->rate_hz);
  m.num("bandwidth_hz", &p->bandwidth_hz);
  m.vec6("bias", &p->bias);
  m.vec6("noise_std", &p->noise_std);
  m.vec6("range", &p->range);
  m.vec6("resolution", &p->resolution);
}

void Loader::wall(Map m, WallParams* wall, int64_t) {
  if (const YAML::Node* n = m.get("name")) wall->name = as_string(*n, m.join("name"));
  m.vec3("point_W_m", &wall->point_W_m);
  m.vec3("normal_W", &wall->normal_W);
  m.num("stiffness_N_per_m", &wall->stiffness_N_per_m);
  m.num("damping_N_s_per_m2", &wall->damping_N_s_per_m2);
  m.num("exponent", &wall->exponent);
  m.num("friction_mu", &wall->friction_mu);
  m.num("friction_slip_m_s", &wall->friction_slip_m_s);
  m.num("friction_viscous_N_s_m", &wall->friction_viscous_N_s_m);
  if (const YAML::Node* n = m.get("ft_sensor")) {
    Map s(*this, *n, m.join("ft_sensor"));
    FtSensorParams p;
    ft(s, &p);
    wall->ft_sensor = p;
    if (s.has("origin_W_m")) {
      Vec3 o;
      s.vec3("origin_W_m", &o);
      wall->ft_origin_W_m = o;
    }
    s.vec3("x_hint_W", &wall->ft_x_hint_W);
  }
}

void Loader::read_csv(const YAML::Node& n, const std::string& path, PushParams* p) {
  const std::string file = as_string(n, path);
  const std::filesystem::path full = std::filesystem::path(file).is_absolute()
                                         ? std::filesystem::path(file)
                                         : std::filesystem::path(base_dir_) / file;
  std::string text;
  try {
    text = input::read_input_file(full.string(), input::kCsvFileMaxBytes, "push CSV");
  } catch (const input::InputFileError& e) {
    fail(at(n, path), path, e.what());
  }
  const Vec3 d = p->direction.norm() > 0.0 ? Vec3(p->direction.normalized()) : Vec3(p->direction);
  int line_no = 0;
  int columns = 0;
  p->samples.clear();
  std::vector<double> values;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    const std::string_view line(text.data() + pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || line[first] == '#') continue;
    values.clear();
    bool numeric = true;
    for (std::size_t c = 0; c <= line.size();) {
      std::size_t comma = line.find(',', c);
      if (comma == std::string_view::npos) comma = line.size();
      std::string_view cell = line.substr(c, comma - c);
      const std::size_t b = cell.find_first_not_of(" \t\r");
      const std::size_t e = cell.find_last_not_of(" \t\r");
      cell = b == std::string_view::npos ? std::string_view() : cell.substr(b, e - b + 1);
      double v = 0.0;
      if (input::parse_real(cell, v) == input::NumberError::kNone)
        values.push_back(v);
      else
        numeric = false;
      c = comma + 1;
      if (values.size() > 4) break;
    }
    const std::string where = path + " (" + file + ":" + std::to_string(line_no) + ")";
    if (!numeric) {
      if (columns == 0 && p->samples.empty()) continue;  // a header line
      const std::string shown =
          line.size() > 80 ? std::string(line.substr(0, 80)) + "..." : std::string(line);
      fail(at(n, path), where, "not a row of decimal numbers: '" + shown + "'");
    }
    if (values.size() != 2 && values.size() != 4) {
      fail(at(n, path), where, "expected 2 columns (t_s, f_N) or 4 (t_s, fx_N, fy_N, fz_N)");
    }
    if (columns != 0 && static_cast<int>(values.size()) != columns)
      fail(at(n, path), where, "column count changed");
    columns = static_cast<int>(values.size());
    if (p->samples.size() >= static_cast<std::size_t>(kMaxPushSamples))
      fail(at(n, path), where, "more than " + std::to_string(kMaxPushSamples) + " samples in one push");
    if (!(std::abs(values[0]) <= 1e9)) fail(at(n, path), where, "the time must be in [-1e9, 1e9] s");
    PushSample s;
    s.t_us = static_cast<int64_t>(std::llround(values[0] * 1e6));
    s.force_N = columns == 2 ? Vec3(values[1] * d) : Vec3(values[1], values[2], values[3]);
    p->samples.push_back(s);
  }
}

void Loader::push(Map m, PushParams* p) {
  if (const YAML::Node* n = m.get("profile")) {
    const std::string s = as_string(*n, m.join("profile"));
    if (s == "step") {
      p->profile = PushProfile::kStep;
    } else if (s == "ramp") {
      p->profile = PushProfile::kRamp;
    } else if (s == "half_sine") {
      p->profile = PushProfile::kHalfSine;
    } else if (s == "csv") {
      p->profile = PushProfile::kSamples;
    } else {
      fail(at(*n, m.join("profile")), m.join("profile"),
           "unknown profile '" + s + "' (have: step, ramp, half_sine, csv)");
    }
  }
  m.time("start", &p->start_us);
  m.time("duration", &p->duration_us);
  m.time("ramp", &p->ramp_us);
  m.num("magnitude_N", &p->magnitude_N);
  m.vec3("direction", &p->direction);
  if (const YAML::Node* n = m.get("frame")) {
    const std::string s = as_string(*n, m.join("frame"));
    if (s == "world") {
      p->frame = PushFrame::kWorld;
    } else if (s == "body") {
      p->frame = PushFrame::kBody;
    } else {
      fail(at(*n, m.join("frame")), m.join("frame"), "expected world or body, got '" + s + "'");
    }
  }
  m.vec3("point_B_m", &p->point_B_m);
  m.boolean("measured_by_hand_sensor", &p->measured_by_hand_sensor);
  const YAML::Node* csv = m.get("csv");
  if ((csv != nullptr) != (p->profile == PushProfile::kSamples)) {
    fail(csv ? at(*csv, m.join("csv")) : mark_for(m.path()), m.join("csv"),
         "csv is required by, and only allowed with, profile: csv");
  }
  if (csv) read_csv(*csv, m.join("csv"), p);
}

void Loader::imu(Map m, ImuParams* p) {
  m.num("rate_hz", &p->rate_hz);
  m.num("gyro_noise_density", &p->gyro_noise_density);
  m.vec3("gyro_bias_rad_s", &p->gyro_bias_rad_s);
  m.num("gyro_range_rad_s", &p->gyro_range_rad_s);
  m.num("accel_noise_density", &p->accel_noise_density);
  m.vec3("accel_bias_m_s2", &p->accel_bias_m_s2);
  m.num("accel_range_m_s2", &p->accel_range_m_s2);
}

void Loader::mocap(Map m, MocapParams* p) {
  m.num("rate_hz", &p->rate_hz);
  m.time("latency", &p->latency_us);
  m.num("position_noise_m", &p->position_noise_m);
  m.num("attitude_noise_rad", &p->attitude_noise_rad);
}

void Loader::esc(Map m, EscParams* p) {
  m.time("timeout", &p->timeout_us);
  m.num("status_rate_hz", &p->status_rate_hz);
  m.num("efficiency", &p->efficiency);
  m.num("idle_power_W", &p->idle_power_W);
  m.num("thermal_resistance_K_per_W", &p->thermal_resistance_K_per_W);
  m.num("thermal_time_constant_s", &p->thermal_time_constant_s);
  m.num("ambient_K", &p->ambient_K);
  if (const YAML::Node* n = m.get("battery")) {
    Map b(*this, *n, m.join("battery"));
    b.num("voltage_full_V", &p->battery.voltage_full_V);
    b.num("voltage_empty_V", &p->battery.voltage_empty_V);
    b.num("capacity_Ah", &p->battery.capacity_Ah);
    b.num("internal_resistance_ohm", &p->battery.internal_resistance_ohm);
    b.num("initial_soc", &p->battery.initial_soc);
  }
}

void Loader::gs_command(Map m, GroundStationCommand* c) {
  if (!m.has("t_us") && !m.has("t_s"))
    fail(mark_for(m.path()), m.join("t_s"), "every command needs t_s or t_us");
  m.time("t", &c->t_us);
  if (m.has("arm")) {
    bool a = false;
    m.boolean("arm", &a);
    c->arm = a;
  }
  if (const YAML::Node* n = m.get("mode")) {
    const std::string s = as_string(*n, m.join("mode"));
    c->mode = gs_mode_from_string(s);
    if (!c->mode)
      fail(at(*n, m.join("mode")), m.join("mode"),
           "unknown mode '" + s + "' (have: hold, interaction, land)");
  }
  if (m.has("f_v_W_N")) {
    Vec3 v;
    m.vec3("f_v_W_N", &v);
    c->f_v_W_N = v;
  }
  if (m.has("p_ref_W_m")) {
    Vec3 v;
    m.vec3("p_ref_W_m", &v);
    c->p_ref_W_m = v;
  }
  if (m.has("yaw_rad")) {
    double y = 0.0;
    m.num("yaw_rad", &y);
    c->yaw_ref_rad = y;
  }
  if (m.has("force_limit_N")) {
    double f = 0.0;
    m.num("force_limit_N", &f);
    c->force_limit_N = f;
  }
}

World Loader::load(const std::string& text) {
  if (text.size() > input::kYamlFileMaxBytes)
    throw WorldFileError(name_ + ": " + std::to_string(text.size()) +
                         " bytes, more than the 1 MiB a world file may have");
  YAML::Node root;
  try {
    root = input::load_yaml_document(text, name_);
  } catch (const input::YamlDocumentError& e) {
    throw WorldFileError(e.what());
  }
  World w;
  if (root.IsNull()) {
    validate_world(w);
    return w;
  }
  Map top(*this, root, "", foreign_);
  if (const YAML::Node* n = top.get("seed")) w.seed = as_uint(*n, "seed");
  top.time("duration", &w.duration_us);
  // Sections in dependency order (the initial state may refer to the vehicle: "hover").
  if (const YAML::Node* n = top.get("physics")) physics(Map(*this, *n, "physics"), &w);
  if (const YAML::Node* n = top.get("vehicle")) {
    vehicle(Map(*this, *n, "vehicle"), &w.vehicle);
  }
  if (const YAML::Node* n = top.get("initial")) {
    initial(Map(*this, *n, "initial"), &w);
  }
  if (const YAML::Node* n = top.get("walls")) {
    for (size_t i = 0; i < seq(*n, "walls").size(); ++i) {
      const std::string path = "walls[" + std::to_string(i) + "]";
      const YAML::Node e = element(*n, "walls", i);
      marks_[path] = at(e, path);
      WallParams wall;
      this->wall(Map(*this, e, path), &wall, w.dt_us);
      w.walls.push_back(wall);
    }
  }
  if (const YAML::Node* n = top.get("pushes")) {
    for (size_t i = 0; i < seq(*n, "pushes").size(); ++i) {
      const std::string path = "pushes[" + std::to_string(i) + "]";
      const YAML::Node e = element(*n, "pushes", i);
      marks_[path] = at(e, path);
      PushParams p;
      push(Map(*this, e, path), &p);
      w.pushes.push_back(p);
    }
  }
  if (const YAML::Node* n = top.get("hand_ft_sensor")) {
    Map m(*this, *n, "hand_ft_sensor");
    HandFtParams h;
    ft(m, &h.sensor);
    if (const YAML::Node* f = m.get("frame")) {
      const std::string s = as_string(*f, "hand_ft_sensor.frame");
      if (s != "world" && s != "body")
        fail(at(*f, "hand_ft_sensor.frame"), "hand_ft_sensor.frame",
             "expected world or body, got '" + s + "'");
      h.frame = s == "world" ? PushFrame::kWorld : PushFrame::kBody;
    }
    w.hand_ft = h;
  }
  if (const YAML::Node* n = top.get("imu")) {
    imu(Map(*this, *n, "imu"), &w.imu);
  }
  if (const YAML::Node* n = top.get("mocap")) {
    mocap(Map(*this, *n, "mocap"), &w.mocap);
  }
  if (const YAML::Node* n = top.get("esc")) {
    esc(Map(*this, *n, "esc"), &w.esc);
  }
  if (const YAML::Node* n = top.get("ground_station")) {
    for (size_t i = 0; i < seq(*n, "ground_station").size(); ++i) {
      const std::string path = "ground_station[" + std::to_string(i) + "]";
      const YAML::Node e = element(*n, "ground_station", i);
      marks_[path] = at(e, path);
      GroundStationCommand c;
      gs_command(Map(*this, e, path), &c);
      w.ground_station.push_back(c);
    }
  }
  try {
    validate_world(w);
  } catch (const WorldError& e) {
    const auto sp = spelled_.find(e.field());
    fail(mark_for(e.field()), sp == spelled_.end() ? e.field() : sp->second, e.message());
  }
  return w;
}

}  // namespace

World parse_world(const std::string& text, const std::string& name, const std::string& base_dir,
                  std::span<const std::string_view> foreign_keys) {
  return Loader(name, base_dir, foreign_keys).load(text);
}

World load_world_file(const std::string& path, const WorldFileOptions& options) {
  std::string text;
  try {
    text = input::read_input_file(path, input::kYamlFileMaxBytes, "world file");
  } catch (const input::InputFileError& e) {
    throw WorldFileError(e.what());
  }
  std::string dir = options.base_dir;
  if (dir.empty()) dir = std::filesystem::path(path).parent_path().string();
  std::vector<std::string_view> foreign(options.foreign_keys.begin(), options.foreign_keys.end());
  return parse_world(text, path, dir.empty() ? "." : dir, foreign);
}

}  // namespace hil::plant
