// hil bench1d: the paper's Section III benchmark (Figures 3 and 4), see bench1d/bench1d.hpp.
// Writes one CSV per run, one PNG per figure (gnuplot) and summary.csv into --out, and prints the
// summary table. Bad options: a message and exit 2, before anything is written.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "bench1d/bench1d.hpp"
#include "hil/cli/conventions.hpp"
#include "hil/input/cli_numbers.hpp"
#include "plot.hpp"
#include "text_file.hpp"
#include "verbs.hpp"

namespace hil::harness {

namespace {

namespace b1 = bench1d;
namespace fs = std::filesystem;

struct Run {
  std::string figure;  // "fig3" or "fig4"
  double ratio;
  b1::Params params;
  std::string csv;  // file name inside --out
  std::vector<b1::Sample> trace;
  b1::Summary summary{};
};

std::string ratio_tag(double r) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", r);
  return b;
}

std::string trace_csv(const std::vector<b1::Sample>& tr) {
  std::string s = "t_s,x_r_m,v_r_m_s,x_v_m,v_v_m_s,f_wall_N,penetration_m\n";
  char line[256];
  for (const auto& x : tr) {
    std::snprintf(line, sizeof line, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", x.t, x.x_r, x.v_r, x.x_v, x.v_v,
                  x.f_wall, x.penetration);
    s += line;
  }
  return s;
}

plot::Figure figure_of(const std::string& name, const std::string& title, const std::string& ratio_name,
                       const std::vector<const Run*>& runs, const fs::path& out) {
  plot::Figure f;
  f.png_path = (out / (name + ".png")).string();
  f.title = title;
  plot::Panel pos{"positions: x_r solid, x_v dashed", "t [s]", "x [m]", {}};
  plot::Panel force{"wall force |f_ext|", "t [s]", "f [N]", {}};
  int color = 1;
  double steady_max = 0.0;
  for (const Run* r : runs) {
    const std::string csv = (out / r->csv).string();
    const std::string tag = ratio_name + " = " + ratio_tag(r->ratio);
    pos.series.push_back({csv, 1, 2, 1.0, tag, false, color});
    pos.series.push_back({csv, 1, 4, 1.0, "", true, color});  // x_v in the same colour, no key entry
    // The wall force is negative (it pushes toward −x); plot its magnitude as the paper does.
    force.series.push_back({csv, 1, 6, -1.0, tag, false, color});
    if (std::isfinite(r->summary.ss_force_N)) steady_max = std::max(steady_max, r->summary.ss_force_N);
    ++color;
  }
  force.key = false;  // the same colours and labels as the positions' key
  f.panels = {pos, force};
  if (steady_max > 0.0) {
    // The impact peak is many times the steady force: a second panel zooms onto the steady forces.
    plot::Panel zoom = force;
    zoom.title = "wall force |f_ext|, steady (zoom)";
    zoom.key = false;
    zoom.y_range = std::make_pair(0.0, 2.0 * steady_max);
    f.panels.push_back(zoom);
  }
  return f;
}

// The choices of the command line that are not parameters.
struct BenchChoices {
  std::string coupling, scheme, dv_scaling;
  bool dv2_given = false, no_plot = false;
  std::vector<double> kv_ratios, mv_ratios;
};

// The runs of both figures, their parameters checked (b1::validate). Throws std::invalid_argument
// (std::runtime_error without gnuplot) before anything is written.
std::vector<Run> plan_runs(b1::Params& p, const BenchChoices& c) {
  std::vector<Run> runs;
  p.coupling = c.coupling == "generic" ? b1::Coupling::kGeneric : b1::Coupling::kQuadrotor;
  p.scheme = c.scheme == "zoh" ? b1::Scheme::kZoh : b1::Scheme::kRk4;
  if (p.coupling == b1::Coupling::kQuadrotor) {
    if (c.dv2_given) throw std::invalid_argument("--d-v2 is not used with --coupling quadrotor (eq. 20)");
    p.d_v2 = 0.0;
  }
  if (c.kv_ratios.empty() || c.mv_ratios.empty())
    throw std::invalid_argument("--kv-ratios/--mv-ratios need values");
  b1::validate(p);
  for (double r : c.kv_ratios) {
    if (!(std::isfinite(r) && r > 0)) throw std::invalid_argument("--kv-ratios values must be > 0");
    Run run{"fig3", r, p, "fig3_kv_ratio_" + ratio_tag(r) + ".csv", {}, {}};
    run.params.k_v = r * p.k_r;
    if (c.dv_scaling == "sqrt") run.params.d_v = p.d_v * std::sqrt(r);
    b1::validate(run.params);
    runs.push_back(run);
  }
  for (double r : c.mv_ratios) {
    if (!(std::isfinite(r) && r > 0)) throw std::invalid_argument("--mv-ratios values must be > 0");
    Run run{"fig4", r, p, "fig4_mv_ratio_" + ratio_tag(r) + ".csv", {}, {}};
    run.params.m_v = r * p.m_r;
    b1::validate(run.params);
    runs.push_back(run);
  }
  if (!c.no_plot && !plot::gnuplot_available())
    throw std::runtime_error("gnuplot not found (Debian package gnuplot-nox); or pass --no-plot");
  return runs;
}

// Simulates every run: its CSV, its line of summary.csv and of the printed table. Throws on I/O.
void simulate_and_write(std::vector<Run>& runs, const fs::path& out) {
  std::string summary_csv =
      "figure,ratio,impact_time_s,settling_time_s,settled,peak_force_N,ss_force_N,expected_ss_force_N,ss_x_"
      "r_m,ss_x_v_m\n";
  std::printf("%-5s %6s %10s %11s %10s %10s %12s %10s %10s\n", "fig", "ratio", "impact[s]", "settling[s]",
              "peak[N]", "ss f[N]", "k_r/k_v f_v", "ss x_r[m]", "ss x_v[m]");
  for (Run& r : runs) {
    r.trace = b1::simulate(r.params, &r.summary);
    write_file_atomically((out / r.csv).string(), trace_csv(r.trace));
    const b1::Summary& s = r.summary;
    const double expected = r.params.k_r / r.params.k_v * std::abs(r.params.f_v);
    char line[512];
    std::snprintf(line, sizeof line, "%s,%g,%.6f,%.6f,%d,%.9g,%.9g,%.9g,%.9g,%.9g\n", r.figure.c_str(),
                  r.ratio, s.impact_time_s, s.settling_time_s, s.settled ? 1 : 0, s.peak_force_N,
                  s.ss_force_N, expected, s.ss_x_r_m, s.ss_x_v_m);
    summary_csv += line;
    std::printf("%-5s %6g %10.4f %10.3f%s %10.5f %10.5f %12.5f %10.5f %10.5f\n", r.figure.c_str(), r.ratio,
                s.impact_time_s, s.settling_time_s, s.settled ? " " : "*", s.peak_force_N, s.ss_force_N,
                expected, s.ss_x_r_m, s.ss_x_v_m);
  }
  write_file_atomically((out / "summary.csv").string(), summary_csv);
  if (std::any_of(runs.begin(), runs.end(), [](const Run& r) { return !r.summary.settled; }))
    std::printf("* not settled within 90%% of --duration: the steady-state columns are not final\n");
}

// fig3.png and fig4.png. Throws std::runtime_error when gnuplot fails.
void draw_figures(const std::vector<Run>& runs, b1::Coupling coupling, const fs::path& out) {
  std::vector<const Run*> f3, f4;
  for (const Run& r : runs) (r.figure == "fig3" ? f3 : f4).push_back(&r);
  const char* form = coupling == b1::Coupling::kGeneric ? "generic coupling" : "quadrotor coupling (eq. 20)";
  for (const auto& [name, title, ratio_name, list] :
       {std::tuple{std::string("fig3"), std::string("Fig. 3: k_v/k_r sweep, ") + form, std::string("k_v/k_r"),
                   f3},
        std::tuple{std::string("fig4"), std::string("Fig. 4: m_v/m_r sweep, ") + form, std::string("m_v/m_r"),
                   f4}}) {
    const plot::Result res = plot::render(figure_of(name, title, ratio_name, list, out));
    if (!res.ok) throw std::runtime_error("gnuplot failed for " + name + ".png: " + res.error);
  }
}

}  // namespace

// The option table reads best in one piece; the work after parsing is plan_runs,
// simulate_and_write and draw_figures.
int verb_bench1d(int argc, char** argv) {
  CLI::App app{
      "The paper's Section III benchmark: a real and a virtual mass against a Hunt-Crossley wall.\n"
      "Figure 3 sweeps k_v/k_r, Figure 4 sweeps m_v/m_r; one CSV per run, one PNG per figure.",
      "hil bench1d"};
  b1::Params p;
  std::string coupling = "generic", scheme = "zoh", dv_scaling = "sqrt";
  std::vector<double> kv_ratios{0.5, 1.0, 2.0}, mv_ratios{0.1, 1.0, 10.0};
  std::string out_dir = "bench1d";
  bool no_plot = false;
  app.add_option("--m-r", p.m_r, "real mass m_r [kg]")->capture_default_str();
  app.add_option("--m-v", p.m_v, "virtual mass m_v [kg] (Fig. 4 scales it by its ratios)")
      ->capture_default_str();
  app.add_option("--k-r", p.k_r, "coupling stiffness of the real mass k_r [N/m]")->capture_default_str();
  app.add_option("--d-r", p.d_r, "damping of the real mass d_r [N s/m]")->capture_default_str();
  app.add_option("--k-v", p.k_v, "coupling stiffness of the virtual mass k_v [N/m] (Fig. 3 sets k_v = r k_r)")
      ->capture_default_str();
  app.add_option("--d-v", p.d_v, "damping of the virtual mass d_v [N s/m]")->capture_default_str();
  auto* dv2 =
      app.add_option("--d-v2", p.d_v2, "absolute damping d_v2 of the virtual mass [N s/m] (generic only)")
          ->capture_default_str();
  app.add_option("--f-v", p.f_v, "force on the virtual mass from t = 0 [N]")->capture_default_str();
  app.add_option("--k-wall", p.k_wall, "Hunt-Crossley stiffness k [N/m]")->capture_default_str();
  app.add_option("--lambda-wall", p.lambda_wall, "Hunt-Crossley damping lambda [N s/m^2]")
      ->capture_default_str();
  app.add_option("--x-wall", p.x_wall, "wall position x_w [m]")->capture_default_str();
  app.add_option("--kv-ratios", kv_ratios, "Figure 3: k_v/k_r values")->delimiter(',')->capture_default_str();
  app.add_option("--mv-ratios", mv_ratios, "Figure 4: m_v/m_r values")->delimiter(',')->capture_default_str();
  app.add_option("--dv-scaling", dv_scaling,
                 "Figure 3: d_v scales with sqrt(k_v/k_r) (constant damping ratio) or not (none)")
      ->check(CLI::IsMember({"sqrt", "none"}))
      ->capture_default_str();
  app.add_option("--coupling", coupling,
                 "generic (eqs. 9-10, relative d_r, d_v plus d_v2) or quadrotor (eq. 20)")
      ->check(CLI::IsMember({"generic", "quadrotor"}))
      ->capture_default_str();
  app.add_option("--scheme", scheme, "zoh (sampled controller, what flies) or rk4 (the continuous system)")
      ->check(CLI::IsMember({"zoh", "rk4"}))
      ->capture_default_str();
  app.add_option("--duration", p.duration_s, "simulated time [s]")->capture_default_str();
  app.add_option("--dt", p.dt_s, "integration step [s]")->capture_default_str();
  app.add_option("--sample", p.sample_s, "CSV sample interval [s]")->capture_default_str();
  app.add_option("--out", out_dir, "output folder (created)")->capture_default_str();
  app.add_flag("--no-plot", no_plot, "write the CSVs and the summary only (no gnuplot)");

  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil bench1d");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }

  BenchChoices c{coupling, scheme, dv_scaling, dv2->count() > 0, no_plot, kv_ratios, mv_ratios};
  std::vector<Run> runs;
  try {
    runs = plan_runs(p, c);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  try {
    const fs::path out(out_dir);
    fs::create_directories(out);
    simulate_and_write(runs, out);
    if (!no_plot) draw_figures(runs, p.coupling, out);
    std::printf("wrote %zu CSV files, summary.csv%s to %s\n", runs.size(),
                no_plot ? "" : ", fig3.png, fig4.png", out_dir.c_str());
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  return 0;
}

}  // namespace hil::harness
