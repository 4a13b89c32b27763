#include "hil/plant_app/telemetry.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <stdexcept>

namespace hil::plant_app {
namespace {

// Appends to a fixed buffer; the caller guarantees room for one row (kMaxRowBytes).
struct Out {
  char* p;
  void ch(char c) { *p++ = c; }
  void num(double v) {
    *p++ = ',';
    p = std::to_chars(p, p + 32, v).ptr;
  }
  void integer(int64_t v) {
    *p++ = ',';
    p = std::to_chars(p, p + 24, v).ptr;
  }
  void vec(const plant::Vec3& v) {
    num(v.x());
    num(v.y());
    num(v.z());
  }
  // Seconds with exactly 6 decimals from integer µs (no rounding).
  void time_s(int64_t t_us) {
    if (t_us < 0) {
      *p++ = '-';
      t_us = -t_us;
    }
    p = std::to_chars(p, p + 24, t_us / 1'000'000).ptr;
    *p++ = '.';
    char frac[6];
    int64_t f = t_us % 1'000'000;
    for (int i = 5; i >= 0; --i) {
      frac[i] = static_cast<char>('0' + f % 10);
      f /= 10;
    }
    std::memcpy(p, frac, 6);
    p += 6;
  }
};

}  // namespace

std::string TelemetryWriter::make_header(const plant::World& w) {
  std::string h =
      "t_s,p_x_m,p_y_m,p_z_m,q_w,q_x,q_y,q_z,v_x_m_s,v_y_m_s,v_z_m_s,w_x_rad_s,w_y_rad_s,w_z_rad_s";
  for (int i = 0; i < plant::kNumRotors; ++i) h += ",omega" + std::to_string(i) + "_rad_s";
  for (int i = 0; i < plant::kNumRotors; ++i) h += ",esc_cmd" + std::to_string(i);
  h += ",contact_x_N,contact_y_N,contact_z_N,penetration_m";
  for (std::size_t i = 0; i < w.walls.size(); ++i) {
    const std::string p = ",wall" + std::to_string(i) + "_";
    h += p + "contact" + p + "penetration_m" + p + "fn_N" + p + "fx_N" + p + "fy_N" + p + "fz_N";
    if (w.walls[i].ft_sensor)
      h +=
          p + "ft_fx_N" + p + "ft_fy_N" + p + "ft_fz_N" + p + "ft_tx_N_m" + p + "ft_ty_N_m" + p + "ft_tz_N_m";
  }
  h += ",push_x_N,push_y_N,push_z_N";
  if (w.hand_ft) h += ",hand_ft_fx_N,hand_ft_fy_N,hand_ft_fz_N";
  h += ",battery_V";
  return h;
}

TelemetryWriter::TelemetryWriter(const std::string& path, const plant::World& world) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot create telemetry file: " + std::strerror(errno));
  owns_fd_ = true;
  init(world);
}

TelemetryWriter::TelemetryWriter(int fd, const plant::World& world) : fd_(fd), owns_fd_(false) {
  init(world);
}

void TelemetryWriter::init(const plant::World& world) {
  num_walls_ = static_cast<int>(world.walls.size());
  for (int i = 0; i < num_walls_; ++i) wall_has_ft_[i] = world.walls[i].ft_sensor.has_value();
  has_hand_ = world.hand_ft.has_value();
  header_ = make_header(world);
  columns_ = 1;
  for (char c : header_) columns_ += c == ',' ? 1 : 0;
  if (columns_ * 26 + 2 > kMaxRowBytes) throw std::runtime_error("telemetry: too many columns");
  std::memcpy(buf_.data(), header_.data(), header_.size());
  used_ = header_.size();
  buf_[used_++] = '\n';
}

TelemetryWriter::~TelemetryWriter() {
  (void)flush();
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
}

bool TelemetryWriter::add(const plant::GroundTruth& g) noexcept {
  bool ok = true;
  if (kBufferBytes - used_ < kMaxRowBytes) ok = flush();
  Out o{buf_.data() + used_};
  o.time_s(g.t_us);
  o.vec(g.p_WB_W_m);
  o.num(g.q_WB.w());
  o.num(g.q_WB.x());
  o.num(g.q_WB.y());
  o.num(g.q_WB.z());
  o.vec(g.v_WB_W_m_s);
  o.vec(g.w_WB_B_rad_s);
  for (double w : g.rotor_speed_rad_s) o.num(w);
  for (int32_t c : g.esc_command) o.integer(c);
  o.vec(g.contact_force_W_N);
  o.num(g.penetration_m);
  for (int i = 0; i < num_walls_; ++i) {
    const plant::WallTruth& w = g.walls[i];
    o.integer(w.in_contact ? 1 : 0);
    o.num(w.penetration_m);
    o.num(w.normal_force_N);
    o.vec(w.force_on_vehicle_W_N);
    if (wall_has_ft_[i]) {
      o.vec(w.sensor_force_S_N);
      o.vec(w.sensor_torque_S_N_m);
    }
  }
  o.vec(g.push_force_W_N);
  if (has_hand_) o.vec(g.hand_force_N);
  o.num(g.battery_voltage_V);
  o.ch('\n');
  used_ = static_cast<std::size_t>(o.p - buf_.data());
  ++rows_;
  return ok;
}

bool TelemetryWriter::write_all(const char* p, std::size_t n) noexcept {
  while (n > 0) {
    const ssize_t w = ::write(fd_, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      last_errno_ = errno;
      ++write_errors_;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
    bytes_written_ += static_cast<uint64_t>(w);
  }
  return true;
}

bool TelemetryWriter::flush() noexcept {
  if (used_ == 0 || fd_ < 0) return true;
  const bool ok = write_all(buf_.data(), used_);
  used_ = 0;
  return ok;
}

}  // namespace hil::plant_app
