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
// Cost: no text is formatted while the simulation runs. add() stores a row as binary doubles in a
// 64 KiB buffer (a copy of the values); a full buffer goes to the rows file with one write(2).
// finish() (at the end of the run) writes the CSV from those rows, in 64 KiB writes. Nothing
// allocates after construction, add() and finish() included.
//
// The rows file: PATH.rows beside the CSV, created when the first 64 KiB are full (a short run never
// needs one) and removed by finish(); with a descriptor instead of a path, an anonymous memory file.
// Until finish() the CSV holds its header line only. A process that dies before finish() leaves
// PATH.rows behind, every row it wrote complete: recover() turns it into the CSV (hil run does, after
// a plant that crashed). Its layout (native byte order): "HILROWS1", uint32 columns, uint32 header
// length, one kind byte per column ('t' time in µs, 'i' integer, 'd' double), the header text,
// zero padding to a multiple of 8 bytes, then the rows, each `columns` doubles.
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

  /// Stores one row of the ground truth. Returns false if a write of the rows file failed (those
  /// rows are lost and counted; later rows are still attempted).
  bool add(const plant::GroundTruth& g) noexcept;
  /// Writes the CSV rows of everything added so far (and removes the rows file). False on a write
  /// error. Rows added later go out at the next finish().
  bool finish() noexcept;

  /// Turns the rows file PATH.rows that a process left behind into the CSV PATH (replaced), and
  /// removes it. Returns the number of rows written, or -1 with `error` set (no such file: error
  /// empty). A row cut off at the end is dropped.
  static int64_t recover(const std::string& csv_path, std::string& error);

  uint64_t rows() const noexcept { return rows_; }
  uint64_t bytes_written() const noexcept { return bytes_written_; }  ///< CSV bytes
  uint64_t write_errors() const noexcept { return write_errors_; }
  int last_errno() const noexcept { return last_errno_; }
  std::size_t columns() const noexcept { return columns_; }
  const std::string& header() const noexcept { return header_; }

  /// The header line (without newline) for a world.
  static std::string make_header(const plant::World& world);

 private:
  static constexpr std::size_t kMaxColumns = kMaxRowBytes / 26;
  void init(const plant::World& world);
  bool write_all(int fd, const char* p, std::size_t n) noexcept;
  bool spill() noexcept;  // the row buffer to the rows file
  bool format_rows(const double* v, std::size_t rows) noexcept;
  template <class F>
  void visit(const plant::GroundTruth& g, F&& f) const noexcept;

  int fd_ = -1;
  bool owns_fd_ = false;
  std::string rows_path_;  // PATH.rows ("" with a descriptor: a memory file)
  int rows_fd_ = -1;
  uint64_t rows_data_offset_ = 0;  // where the rows start in the rows file
  uint64_t spilled_rows_ = 0;      // rows in the rows file
  int num_walls_ = 0;
  std::array<bool, plant::kMaxWalls> wall_has_ft_{};
  bool has_hand_ = false;
  std::string header_;
  std::size_t columns_ = 0;
  std::array<char, kMaxColumns> kinds_{};
  std::array<double, kBufferBytes / sizeof(double)> rowbuf_{};
  std::size_t row_values_ = 0;            // doubles used in rowbuf_
  std::array<char, kBufferBytes> buf_{};  // CSV text
  std::size_t used_ = 0;
  uint64_t rows_ = 0, bytes_written_ = 0, write_errors_ = 0;
  int last_errno_ = 0;
};

}  // namespace hil::plant_app
