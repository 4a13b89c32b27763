// Ground-truth telemetry of hil-plant: one CSV row per telemetry period of simulated time.
//
// Columns (header line first; units in the names; W = world NED, B = body FRD, S = sensor frame):
//   t_s                                  simulated time, exact (µs printed as seconds with 6 decimals)
//   p_x_m p_y_m p_z_m                    p_WB_W, CoM position
//   q_w q_x q_y q_z                      q_WB, Hamilton
//   v_x_m_s v_y_m_s v_z_m_s              v_WB_W
//   w_x_rad_s w_y_rad_s w_z_rad_s        ω_WB_B, body rate
//   omega0_rad_s .. omega3_rad_s         rotor speeds
//   esc_cmd0 .. esc_cmd3                 ESC commands latched over the step that ended at t (a command
//                                        effective at t_e shows from t_e + dt on), RawCommand units
//   contact_x_N contact_y_N contact_z_N  Σ contact force on the vehicle (W)
//   penetration_m                        deepest penetration over all walls
//   per wall i (index in the world's `walls`):
//     wall<i>_contact (0/1) wall<i>_penetration_m wall<i>_fn_N wall<i>_fx_N wall<i>_fy_N wall<i>_fz_N
//     and if the wall has an F/T sensor, its input before sensor effects (no bias/noise/filter):
//     wall<i>_ft_fx_N wall<i>_ft_fy_N wall<i>_ft_fz_N wall<i>_ft_tx_N_m wall<i>_ft_ty_N_m wall<i>_ft_tz_N_m
//   push_x_N push_y_N push_z_N           Σ push force on the vehicle (W)
//   hand_ft_fx_N hand_ft_fy_N hand_ft_fz_N   hand-tool F/T input before sensor effects (if configured)
//   battery_V
// Numbers are the shortest decimal text that reads back to the same double (std::to_chars), so the
// file is exact and byte-reproducible.
//
// Cost: rows are formatted into a 64 KiB buffer that goes out with one write(2) when it cannot hold
// another row, and at flush(). Formatting and writing never allocate.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "hil/plant/plant.hpp"

namespace hil::plant_app {

class TelemetryWriter {
 public:
  static constexpr std::size_t kBufferBytes = 64 * 1024;
  static constexpr std::size_t kMaxRowBytes = 8 * 1024;  // 150 columns of at most 25 characters + separators

  /// Creates (truncates) `path` and writes the header. Throws std::runtime_error naming the path.
  TelemetryWriter(const std::string& path, const plant::World& world);
  /// Writes to an open descriptor (not closed), e.g. /dev/null in benchmarks.
  TelemetryWriter(int fd, const plant::World& world);
  ~TelemetryWriter();
  TelemetryWriter(const TelemetryWriter&) = delete;
  TelemetryWriter& operator=(const TelemetryWriter&) = delete;

  /// Formats one row from the ground truth. Returns false if a write failed (the row is lost and
  /// counted; later rows are still attempted).
  bool add(const plant::GroundTruth& g) noexcept;
  /// Writes what is buffered. False on a write error.
  bool flush() noexcept;

  uint64_t rows() const noexcept { return rows_; }
  uint64_t bytes_written() const noexcept { return bytes_written_; }
  uint64_t write_errors() const noexcept { return write_errors_; }
  int last_errno() const noexcept { return last_errno_; }
  std::size_t columns() const noexcept { return columns_; }
  const std::string& header() const noexcept { return header_; }

  /// The header line (without newline) for a world.
  static std::string make_header(const plant::World& world);

 private:
  void init(const plant::World& world);
  bool write_all(const char* p, std::size_t n) noexcept;

  int fd_ = -1;
  bool owns_fd_ = false;
  int num_walls_ = 0;
  std::array<bool, plant::kMaxWalls> wall_has_ft_{};
  bool has_hand_ = false;
  std::string header_;
  std::size_t columns_ = 0;
  std::array<char, kBufferBytes> buf_{};
  std::size_t used_ = 0;
  uint64_t rows_ = 0, bytes_written_ = 0, write_errors_ = 0;
  int last_errno_ = 0;
};

}  // namespace hil::plant_app
