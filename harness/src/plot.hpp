// Paper-style plots through gnuplot, run as a child process (Debian gnuplot-nox). A Figure is a stack
// of panels drawn from CSV files (first line = header, skipped; comma separated) or from binary
// files of doubles (gnuplot reads those without parsing text: several times faster on long runs);
// each series picks two columns, a colour and a solid or dashed line. The PNG is written with the pngcairo
// terminal, or the plain png terminal where pngcairo is missing, first to PATH.tmp and then renamed, so a
// failed run never leaves a half-written image.
//
// Layout: the panels of a figure share one left and one right margin, so their time axes line up;
// only the bottom panel carries the x tick labels and the x label. Each panel's title is written
// inside it, top left; its key (legend) sits inside, top right, in a small box. Labels are plain text
// (no enhanced-text markup: "f_v" is drawn as typed).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hil::harness::plot {

struct Series {
  std::string csv_path;  ///< the data file: CSV, or binary when binary_doubles > 0
  int x_column = 1;      ///< 1-based
  int y_column = 2;
  double y_scale = 1.0;  ///< the plotted value is column × y_scale (e.g. −1 for a magnitude)
  std::string title;
  bool dashed = false;
  int color = 1;  ///< gnuplot line colour index (1..8 are distinct)
  /// 0: csv_path is CSV text. N > 0: records of N native doubles (no header; NaN = no value).
  int binary_doubles = 0;
  /// A closed form or other reference: drawn black, dotted and a little thicker than the data.
  bool reference = false;
  /// 0: every point is drawn. N > 0 (1-based column): points where that column is not above 0.5
  /// are not drawn (e.g. the controller's state before it is armed and valid).
  int mask_column = 0;
};

struct Panel {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  std::optional<std::pair<double, double>> y_range =
      std::nullopt;  ///< fixed y axis (a zoom); autoscaled if empty
  bool key = true;   ///< draw the key (legend) of this panel
};

struct Figure {
  std::string png_path;
  std::string title;
  int width_px = 900;
  int height_px = 900;
  std::vector<Panel> panels;  ///< stacked top to bottom
  std::optional<std::pair<double, double>> x_range =
      std::nullopt;  ///< one x axis for every panel; autoscaled if empty
};

struct Result {
  bool ok = false;
  std::string terminal;  ///< the terminal that worked ("pngcairo" or "png")
  std::string error;     ///< gnuplot's stderr or the reason it could not run
};

/// The gnuplot script for fig with the given terminal, writing to output_path.
std::string script(const Figure& fig, std::string_view terminal, const std::string& output_path);

/// Renders fig. Never throws; the result says what went wrong.
Result render(const Figure& fig);

/// Renders several figures, one gnuplot process per figure, all at once (their start-up and the
/// cairo terminal's run on separate cores); one result per figure, in order. Never throws.
std::vector<Result> render_all(const std::vector<Figure>& figs);

/// render_all in two halves, so that the caller works while gnuplot draws: start() starts one
/// gnuplot per figure and returns at once; finish() waits for them (and retries with the png
/// terminal where pngcairo failed) and returns one result per figure. A Rendering that is destroyed
/// unfinished finishes first (no gnuplot is left behind). Never throws.
class Rendering {
 public:
  Rendering();
  ~Rendering();
  Rendering(Rendering&&) noexcept;
  Rendering& operator=(Rendering&&) noexcept;
  Rendering(const Rendering&) = delete;
  Rendering& operator=(const Rendering&) = delete;

  static Rendering start(std::vector<Figure> figs);
  /// The results, in the order of the figures; empty if nothing was started or already finished.
  std::vector<Result> finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Thins a table for drawing: `rec` holds rows of `width` values, column 0 the x value (ascending).
/// With more than 2 × `buckets` rows, the rows are split into `buckets` runs of consecutive rows and
/// each run becomes two rows: the per-column minimum at the run's first x and the per-column maximum
/// at its last x (NaN values are skipped; a column with none in a run stays NaN). A line through them
/// covers, in each run, exactly the range the full data covers there, so at one run per pixel column
/// the picture keeps every peak and crossing while gnuplot draws a fraction of the segments.
/// Fewer rows are returned unchanged.
[[nodiscard]] std::vector<double> min_max_decimate(const std::vector<double>& rec, std::size_t width,
                                                   std::size_t buckets);

/// True if a `gnuplot` executable can be started.
bool gnuplot_available();

/// Quotes s for a gnuplot single-quoted string.
std::string quote(std::string_view s);

}  // namespace hil::harness::plot
