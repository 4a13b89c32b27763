#include "hil/plant_app/telemetry.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "hil/plant_app/report.hpp"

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

namespace {

constexpr char kRowsMagic[8] = {'H', 'I', 'L', 'R', 'O', 'W', 'S', '1'};

// One row's values in column order: f(kind, value) for each column ('t', 'i' or 'd').
template <class F>
void visit_truth(const plant::GroundTruth& g, int num_walls, const bool* wall_has_ft, bool has_hand, F&& f) {
  auto vec = [&](const plant::Vec3& v) {
    f('d', v.x());
    f('d', v.y());
    f('d', v.z());
  };
  f('t', static_cast<double>(g.t_us));
  vec(g.p_WB_W_m);
  f('d', g.q_WB.w());
  f('d', g.q_WB.x());
  f('d', g.q_WB.y());
  f('d', g.q_WB.z());
  vec(g.v_WB_W_m_s);
  vec(g.w_WB_B_rad_s);
  for (double w : g.rotor_speed_rad_s) f('d', w);
  for (int32_t c : g.esc_command) f('i', static_cast<double>(c));
  vec(g.contact_force_W_N);
  f('d', g.penetration_m);
  for (int i = 0; i < num_walls; ++i) {
    const plant::WallTruth& w = g.walls[static_cast<std::size_t>(i)];
    f('i', w.in_contact ? 1.0 : 0.0);
    f('d', w.penetration_m);
    f('d', w.normal_force_N);
    vec(w.force_on_vehicle_W_N);
    if (wall_has_ft[i]) {
      vec(w.sensor_force_S_N);
      vec(w.sensor_torque_S_N_m);
    }
  }
  vec(g.push_force_W_N);
  if (has_hand) vec(g.hand_force_N);
  f('d', g.battery_voltage_V);
}

// Formats `rows` rows of `kinds.size()` values into `out` through `emit(text, n)` (called with at
// most `cap` bytes at a time). Returns false if emit failed.
template <class Emit>
bool format_csv_rows(const double* v, std::size_t rows, std::string_view kinds, char* out, std::size_t cap,
                     std::size_t& used, Emit&& emit) {
  bool ok = true;
  for (std::size_t r = 0; r < rows; ++r) {
    if (cap - used < TelemetryWriter::kMaxRowBytes) {
      ok = emit(out, used) && ok;
      used = 0;
    }
    Out o{out + used};
    for (std::size_t c = 0; c < kinds.size(); ++c) {
      const double x = v[r * kinds.size() + c];
      if (kinds[c] == 't') {
        o.time_s(static_cast<int64_t>(x));
      } else if (kinds[c] == 'i') {
        o.integer(static_cast<int64_t>(x));
      } else {
        o.num(x);
      }
    }
    o.ch('\n');
    used = static_cast<std::size_t>(o.p - out);
  }
  return ok;
}

}  // namespace

TelemetryWriter::TelemetryWriter(const std::string& path, const plant::World& world) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot create telemetry file: " + std::strerror(errno));
  owns_fd_ = true;
  rows_path_ = path + ".rows";
  ::unlink(rows_path_.c_str());  // a leftover of an earlier run is not this run's
  init(world);
}

TelemetryWriter::TelemetryWriter(int fd, const plant::World& world) : fd_(fd), owns_fd_(false) {
  init(world);
}

template <class F>
void TelemetryWriter::visit(const plant::GroundTruth& g, F&& f) const noexcept {
  visit_truth(g, num_walls_, wall_has_ft_.data(), has_hand_, f);
}

void TelemetryWriter::init(const plant::World& world) {
  num_walls_ = static_cast<int>(world.walls.size());
  for (int i = 0; i < num_walls_; ++i) wall_has_ft_[i] = world.walls[i].ft_sensor.has_value();
  has_hand_ = world.hand_ft.has_value();
  header_ = make_header(world);
  columns_ = 1;
  for (char c : header_) columns_ += c == ',' ? 1 : 0;
  if (columns_ * 26 + 2 > kMaxRowBytes || header_.size() > kMaxRowBytes)
    throw std::runtime_error("telemetry: too many columns");
  std::size_t k = 0;
  visit(plant::GroundTruth{}, [&](char kind, double) {
    if (k < kinds_.size()) kinds_[k] = kind;
    ++k;
  });
  if (k != columns_) throw std::logic_error("telemetry: header and row disagree");
  // The header goes out now: until finish() the file is a valid CSV with no rows.
  std::string h = header_ + "\n";
  if (!write_all(fd_, h.data(), h.size())) throw std::runtime_error("telemetry: cannot write the header");
}

TelemetryWriter::~TelemetryWriter() {
  (void)finish();
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
  if (rows_fd_ >= 0) ::close(rows_fd_);
}

bool TelemetryWriter::add(const plant::GroundTruth& g) noexcept {
  bool ok = true;
  if (rowbuf_.size() - row_values_ < columns_) ok = spill();
  double* p = rowbuf_.data() + row_values_;
  visit(g, [&](char, double v) { *p++ = v; });
  row_values_ += columns_;
  ++rows_;
  return ok;
}

bool TelemetryWriter::spill() noexcept {
  if (row_values_ == 0) return true;
  if (rows_fd_ < 0) {
    // The rows file, with its header block.
    rows_fd_ = rows_path_.empty() ? static_cast<int>(::memfd_create("hil-telemetry-rows", MFD_CLOEXEC))
                                  : ::open(rows_path_.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (rows_fd_ < 0) {
      last_errno_ = errno;
      ++write_errors_;
      row_values_ = 0;
      return false;
    }
    std::array<char, 16 + kMaxColumns + kMaxRowBytes + 8> head{};
    std::size_t n = 0;
    std::memcpy(head.data(), kRowsMagic, 8);
    const auto cols = static_cast<uint32_t>(columns_);
    const auto hlen = static_cast<uint32_t>(header_.size());
    std::memcpy(head.data() + 8, &cols, 4);
    std::memcpy(head.data() + 12, &hlen, 4);
    n = 16;
    std::memcpy(head.data() + n, kinds_.data(), columns_);
    n += columns_;
    std::memcpy(head.data() + n, header_.data(), header_.size());
    n += header_.size();
    n = (n + 7) / 8 * 8;
    rows_data_offset_ = n;
    if (!write_all(rows_fd_, head.data(), n)) {
      row_values_ = 0;
      return false;
    }
  }
  const bool ok =
      write_all(rows_fd_, reinterpret_cast<const char*>(rowbuf_.data()), row_values_ * sizeof(double));
  if (ok) spilled_rows_ += row_values_ / columns_;
  row_values_ = 0;
  return ok;
}

bool TelemetryWriter::format_rows(const double* v, std::size_t rows) noexcept {
  return format_csv_rows(v, rows, std::string_view(kinds_.data(), columns_), buf_.data(), buf_.size(), used_,
                         [&](const char* p, std::size_t n) { return write_all(fd_, p, n); });
}

bool TelemetryWriter::finish() noexcept {
  if (fd_ < 0) return true;
  bool ok = true;
  used_ = 0;
  if (rows_fd_ >= 0) {
    // Rows in the file first, read back a buffer at a time (the row buffer, emptied by the spill).
    ok = spill() && ok;
    const std::size_t per_read = rowbuf_.size() / columns_;
    uint64_t done = 0;
    while (done < spilled_rows_) {
      const std::size_t n = static_cast<std::size_t>(std::min<uint64_t>(per_read, spilled_rows_ - done));
      const std::size_t bytes = n * columns_ * sizeof(double);
      const off_t at = static_cast<off_t>(rows_data_offset_ + done * columns_ * sizeof(double));
      std::size_t got = 0;
      while (got < bytes) {
        const ssize_t r = ::pread(rows_fd_, reinterpret_cast<char*>(rowbuf_.data()) + got, bytes - got,
                                  at + static_cast<off_t>(got));
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) break;
        got += static_cast<std::size_t>(r);
      }
      if (got < bytes) {
        last_errno_ = errno;
        ++write_errors_;
        ok = false;
        break;
      }
      ok = format_rows(rowbuf_.data(), n) && ok;
      done += n;
    }
    ::close(rows_fd_);
    rows_fd_ = -1;
    if (!rows_path_.empty()) ::unlink(rows_path_.c_str());
    spilled_rows_ = 0;
  } else {
    ok = format_rows(rowbuf_.data(), row_values_ / std::max<std::size_t>(columns_, 1)) && ok;
  }
  row_values_ = 0;
  if (used_ > 0) ok = write_all(fd_, buf_.data(), used_) && ok;
  used_ = 0;
  return ok;
}

int64_t TelemetryWriter::recover(const std::string& csv_path, std::string& error) {
  const std::string rows_path = csv_path + ".rows";
  const int fd = ::open(rows_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno != ENOENT) error = rows_path + ": " + std::strerror(errno);
    return -1;
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  std::string data;
  {
    char b[65536];
    for (;;) {
      const ssize_t r = ::read(fd, b, sizeof b);
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) {
        error = rows_path + ": " + std::strerror(errno);
        return -1;
      }
      if (r == 0) break;
      data.append(b, static_cast<std::size_t>(r));
    }
  }
  uint32_t cols = 0, hlen = 0;
  if (data.size() < 16 || std::memcmp(data.data(), kRowsMagic, 8) != 0) {
    error = rows_path + ": not a telemetry rows file";
    return -1;
  }
  std::memcpy(&cols, data.data() + 8, 4);
  std::memcpy(&hlen, data.data() + 12, 4);
  const std::size_t off = (16 + std::size_t{cols} + hlen + 7) / 8 * 8;
  if (cols == 0 || cols > kMaxColumns || data.size() < off) {
    error = rows_path + ": damaged header";
    return -1;
  }
  const std::string_view kinds(data.data() + 16, cols);
  const std::string header(data.data() + 16 + cols, hlen);
  const std::size_t rows = (data.size() - off) / (cols * sizeof(double));
  std::vector<double> v(rows * cols);
  std::memcpy(v.data(), data.data() + off, v.size() * sizeof(double));
  std::string text = header + "\n";
  std::vector<char> buf(kBufferBytes);
  std::size_t used = 0;
  (void)format_csv_rows(v.data(), rows, kinds, buf.data(), buf.size(), used,
                        [&](const char* p, std::size_t n) {
                          text.append(p, n);
                          return true;
                        });
  text.append(buf.data(), used);
  try {
    write_file_atomically(csv_path, text);
  } catch (const std::exception& e) {
    error = e.what();
    return -1;
  }
  ::unlink(rows_path.c_str());
  return static_cast<int64_t>(rows);
}

bool TelemetryWriter::write_all(int fd, const char* p, std::size_t n) noexcept {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      last_errno_ = errno;
      ++write_errors_;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
    if (fd == fd_) bytes_written_ += static_cast<uint64_t>(w);
  }
  return true;
}

}  // namespace hil::plant_app
