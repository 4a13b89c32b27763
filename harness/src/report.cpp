#include "report.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <stdexcept>

#include "evaluate.hpp"
#include "hil/json/json.hpp"
#include "metrics.hpp"
#include "plot.hpp"
#include "text_file.hpp"

namespace hil::harness {
namespace {

namespace fs = std::filesystem;
using json::Json;

// The plot data's column of the closed-form contact force (computed here, not a telemetry column).
const std::string kReferenceColumn = "closed_form_contact_N";

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

const char* mode_name(RunMode m) {
  return m == RunMode::kLockstep ? "lockstep" : "realtime";
}

/// A child's JSON report as it wrote it, if it is one JSON object; else null (a process that
/// crashed may have written none, or half of one).
Json json_report_or_null(const std::string& path) {
  const std::string raw = read_text(path);
  if (raw.empty()) return nullptr;
  try {
    Json j = json::parse(raw, path);
    return j.is_object() ? j : Json();
  } catch (const json::JsonError&) {
    return nullptr;
  }
}

Json process_json(const ProcessOutcome& p) {
  Json j = Json::object();
  j["name"] = p.name;
  if (p.exit) {
    j["exit"] = p.exit->describe();
    j["exit_code"] = p.exit->signaled ? -p.exit->signal : p.exit->code;
    j["cpu_user_s"] = p.exit->user_s;
    j["cpu_sys_s"] = p.exit->sys_s;
    j["peak_rss_kB"] = static_cast<int64_t>(p.exit->max_rss_kb);
  } else {
    j["exit"] = nullptr;
  }
  j["stopped_by_harness"] = p.stopped_by_harness;
  j["log"] = fs::path(p.log_path).filename().string();
  return j;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Json external_json(const ExternalReport& e) {
  Json j = Json::object();
  j["node"] = static_cast<uint64_t>(e.node);
  j["bus"] = e.bus;
  j["name"] = e.name;
  j["version"] = e.version;
  j["this_version"] = e.this_version;
  j["commit_differs"] = e.commit_differs;
  char fp[24];
  std::snprintf(fp, sizeof fp, "%016llx", static_cast<unsigned long long>(e.fingerprint));
  j["params_fingerprint"] = std::string(fp);
  j["session"] = static_cast<uint64_t>(e.session);
  j["params_read"] = static_cast<uint64_t>(e.params_read);
  j["params_set"] = e.params_set;
  Json& ph = j["phases_s"] = Json::object();  // wall seconds since the run started
  ph["found"] = e.found_s;
  ph["identified"] = e.identified_s;
  ph["session_started"] = e.session_s;
  ph["params_pushed"] = e.params_s;
  ph["announced"] = e.announced_s;
  ph["first_step"] = e.clock_s;
  std::vector<double> rtt = e.getset_rtt_us;
  std::sort(rtt.begin(), rtt.end());
  Json& rt = j["getset_round_trip_us"] = Json::object();
  rt["count"] = static_cast<uint64_t>(rtt.size());
  rt["median"] = median_of(rtt);
  rt["p90"] = rtt.empty() ? 0.0 : rtt[std::min(rtt.size() - 1, rtt.size() * 9 / 10)];
  rt["max"] = rtt.empty() ? 0.0 : rtt.back();
  return j;
}

double seconds(int64_t us) {
  return static_cast<double>(us) / 1e6;
}

// result.json's "outcome": how the run ended, its times and where its processes ran.
Json outcome_json(const Scenario& sc, const RunOutcome& run) {
  Json j = Json::object();
  j["end"] = to_string(run.end);
  j["message"] = run.message;
  j["sim_time_reached_s"] = seconds(std::max<int64_t>(run.sim_time_reached_us, 0));
  j["wall_time_s"] = run.wall_s;
  // Simulated time over wall time: the simulated time the run reached (all of it when it completed).
  const double sim_s = run.ran_to_end()
                           ? seconds(sc.duration_us())
                           : seconds(std::clamp<int64_t>(run.sim_time_reached_us, 0, sc.duration_us()));
  j["real_time_factor"] = run.wall_s > 0 ? sim_s / run.wall_s : 0.0;
  Json& ph = j["phases_s"] = Json::object();  // wall seconds since the run started
  ph["plant_ready"] = run.phases.plant_ready_s;
  ph["ended"] = run.phases.ended_s;
  ph["stopped"] = run.phases.stopped_s;
  ph["logs_merged"] = run.phases.merged_s;
  Json& pl = j["placement"] = Json::object();  // RunOptions::pin
  pl["plant_cpu"] = run.plant_cpu >= 0 ? Json(static_cast<int64_t>(run.plant_cpu)) : Json();
  pl["controller_cpu"] = run.controller_cpu >= 0 ? Json(static_cast<int64_t>(run.controller_cpu)) : Json();
  pl["how"] = run.placement;
  rusage self{};
  getrusage(RUSAGE_SELF, &self);
  j["harness_peak_rss_kB"] = static_cast<int64_t>(self.ru_maxrss);
  return j;
}

// result.json's "expectations": each expectation of the scenario with its verdict.
Json expectations_json(const Judgement& judgement) {
  Json a = Json::array();
  for (const auto& v : judgement.verdicts) {
    const Expectation& e = *v.expectation;
    Json j = Json::object();
    j["name"] = e.name;
    j["metric"] = e.metric;
    if (!is_builtin_metric(e.metric)) j["stat"] = to_string(e.stat);
    j["window_s"] = Json::array({seconds(e.t0_us), seconds(e.t1_us)});
    if (e.min) j["min"] = *e.min;
    if (e.max) j["max"] = *e.max;
    if (e.near) {
      j["near"] = *e.near;
      j["tol"] = e.tol;
      j["relative"] = e.relative;
    }
    j["value"] = v.value ? Json(*v.value) : Json();
    j["pass"] = v.pass;
    j["detail"] = v.detail;
    j["where"] = e.where;
    a.push_back(std::move(j));
  }
  return a;
}

// result.json's "bus": what bus.log holds, the recorder's counts, the SocketCAN links.
Json bus_json(const BusLogSummary& bus, const RunOutcome& run) {
  Json j = Json::object();
  j["frames"] = bus.frames;
  j["transfers"] = bus.transfers;
  Json& msgs = j["messages"] = Json::object();
  for (const auto& [k, n] : bus.messages) msgs[k] = n;
  Json& rej = j["rejected"] = Json::object();
  for (const auto& [k, n] : bus.rejected) rej[k] = n;
  Json& rec = j["recorder"] = Json::array();
  for (std::size_t i = 0; i < run.recorder.size() && i < run.buses.size(); ++i) {
    const auto& s = run.recorder[i];
    Json r = Json::object();
    r["bus"] = run.buses[i].label;
    r["uri"] = run.buses[i].uri;
    r["frames"] = s.frames;
    r["error_frames"] = s.error_frames;
    r["overrun"] = s.overrun;
    r["write_errors"] = s.write_errors;
    r["cpu_s"] = s.cpu_s;
    rec.push_back(std::move(r));
  }
  // SocketCAN: the interfaces as their drivers reported them before the start and how their
  // counters moved during the run; what the checks before the start warned about.
  Json& links = j["links"] = Json::array();
  for (const LinkRecord& l : run.links) {
    Json o = Json::object();
    o["role"] = l.role;
    o["interface"] = l.ifname;
    if (l.have_start)
      o["link"] = bus::can_link_json(l.start, l.have_end ? &l.end : nullptr);
    else
      o["error"] = l.error;
    links.push_back(std::move(o));
  }
  j["link_warnings"] = run.link_warnings;
  return j;
}

// result.json's "faults": every fault of the scenario; the plant's injector counts are in
// reports.hil-plant.faults.
Json faults_json(const Scenario& sc, const RunOutcome& run) {
  Json a = Json::array();
  for (std::size_t k = 0; k < sc.faults.entries.size(); ++k) {
    const plant_app::FaultEntry& f = sc.faults.entries[k];
    Json j = Json::object();
    j["index"] = static_cast<uint64_t>(k);
    j["kind"] = plant_app::to_string(f.kind);
    j["label"] = f.label;
    j["at_s"] = seconds(f.at_us);
    j["until_s"] = f.until_us >= 0 ? Json(seconds(f.until_us)) : Json();
    j["where"] = f.where;
    if (f.kind == plant_app::FaultKind::kProcess) {
      j["process"] = f.process.process == plant_app::ProcessName::kController ? "controller" : "plant";
      j["signal"] = "SIG" + f.process.signal_name;
      j["applied_at_s"] = nullptr;
      for (const auto& [idx, t] : run.faults_applied)
        if (idx < sc.process_faults.size() && sc.process_faults[idx].index == k)
          j["applied_at_s"] = seconds(t);
    }
    a.push_back(std::move(j));
  }
  return a;
}

}  // namespace

std::vector<RunCheck> run_checks(const RunOutcome& run, const BusLogSummary& bus,
                                 const std::string& expect_end, const RunAccounting* accounting) {
  std::vector<RunCheck> c;
  // An end that is not a verdict on the vehicle but a failure of the run itself.
  const bool crashed = run.end == RunEnd::kPlantFailed || run.end == RunEnd::kControllerDied ||
                       run.end == RunEnd::kControllerStalled || run.end == RunEnd::kHung ||
                       run.end == RunEnd::kWallTimeout || run.end == RunEnd::kSetupFailed ||
                       run.end == RunEnd::kInterrupted;
  if (expect_end == to_string(RunEnd::kCompleted)) {
    c.push_back({"run completed", run.ran_to_end(),
                 run.ran_to_end() ? run.message : std::string(to_string(run.end)) + ": " + run.message,
                 !run.ran_to_end() && crashed, run.phases.ended_s});
  } else {
    const bool as_expected = expect_end == to_string(run.end);
    c.push_back({"run ended as expected (" + expect_end + ")", as_expected,
                 std::string(to_string(run.end)) + ": " + run.message, !as_expected && crashed,
                 run.phases.ended_s});
  }
  uint64_t lost = 0;
  for (const auto& r : run.recorder) lost += r.overrun + r.write_errors;
  std::vector<std::string> problems;
  if (lost > 0) problems.push_back(std::to_string(lost) + " frames lost by the recorder");
  if (bus.bad_lines > 0) problems.push_back(std::to_string(bus.bad_lines) + " unreadable lines in bus.log");
  // A record of no frame at all is not complete: nothing was recorded to judge.
  if (lost == 0 && bus.bad_lines == 0 && bus.frames == 0)
    problems.push_back("no frame recorded (bus.log is empty)");
  if (accounting != nullptr)
    for (const std::string& p : accounting->problems())
      if (p.find("recorder") == std::string::npos) problems.push_back(p);
  std::string detail;
  if (problems.empty()) {
    detail = std::to_string(bus.frames) + " frames recorded, none lost";
    if (accounting != nullptr && accounting->computed) {
      uint64_t plant = 0, ctl = 0;
      bool have_plant = false, have_ctl = false;
      for (const BusAccount& b : accounting->buses) {
        if (b.plant_sent) plant += *b.plant_sent, have_plant = true;
        if (b.controller_sent) ctl += *b.controller_sent, have_ctl = true;
      }
      if (have_plant || have_ctl)
        detail += "; every frame sent was recorded (" +
                  (have_plant ? "hil-plant " + std::to_string(plant) : std::string()) +
                  (have_plant && have_ctl ? ", " : "") +
                  (have_ctl ? "hil-controller " + std::to_string(ctl) : std::string()) + ")";
    }
  } else {
    for (const std::string& p : problems) detail += (detail.empty() ? "" : "; ") + p;
  }
  c.push_back({"record complete", problems.empty(), detail, false,
               std::max(0.0, run.phases.merged_s - run.phases.ended_s)});
  return c;
}

bool Report::pass() const {
  if (!judgement->all_pass()) return false;
  return std::all_of(checks.begin(), checks.end(), [](const RunCheck& c) { return c.pass; });
}

void write_result_json(const Report& r, const std::string& path) {
  const Scenario& sc = *r.scenario;
  const RunOutcome& run = *r.run;
  Json j = Json::object();
  j["scenario"] = sc.name;
  j["file"] = sc.file;
  j["description"] = sc.description;
  j["seed"] = static_cast<uint64_t>(sc.world.seed);
  j["mode"] = mode_name(sc.mode);
  j["duration_s"] = seconds(sc.duration_us());
  j["pass"] = r.pass();
  j["outcome"] = outcome_json(sc, run);
  Json& checks = j["checks"] = Json::array();
  for (const auto& c : r.checks)
    checks.push_back(Json::object({{"name", c.name}, {"pass", c.pass}, {"detail", c.detail}}));
  j["expectations"] = expectations_json(*r.judgement);
  Json& metrics = j["metrics"] = Json::array();
  for (const auto& m : r.judgement->metrics)
    metrics.push_back(Json::object({{"name", m.name},
                                    {"unit", m.unit},
                                    {"value", m.value ? Json(*m.value) : Json()},
                                    {"note", m.note}}));
  j["bus"] = bus_json(*r.bus, run);
  j["accounting"] = r.accounting != nullptr ? accounting_json(*r.accounting) : Json();
  j["faults"] = faults_json(sc, run);
  Json& events = j["events"] = Json::array();
  for (const RunEvent& e : r.events)
    events.push_back(Json::object({{"t_s", seconds(e.t_us)}, {"what", e.what}}));
  Json& procs = j["processes"] = Json::array();
  procs.push_back(process_json(run.plant));
  if (!run.external) procs.push_back(process_json(run.controller));
  if (run.external) j["external_controller"] = external_json(*run.external);
  // Whole doubles as integers ("%g"); the accounting and the links have figures of fixed decimals.
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "accounting" && it.key() != "bus") json::integral_numbers(it.value());
  for (auto it = j["bus"].begin(); it != j["bus"].end(); ++it)
    if (it.key() != "links") json::integral_numbers(it.value());
  // The processes' own reports (their counters by reason), embedded as they wrote them.
  Json& reports = j["reports"] = Json::object();
  for (const auto* p : {&run.plant, &run.controller}) {
    if (p == &run.controller && run.external) continue;  // an external controller writes no report here
    reports[p->name] = json_report_or_null(p->report_path);
  }
  write_file_atomically(path, json::text(j));
}

void write_junit_xml(const Report& r, const std::string& path) {
  const Scenario& sc = *r.scenario;
  std::size_t failures = 0, errors = 0, tests = 0;
  std::string cases;
  // A failed run check that is an error of the run (a crash) is an <error>; a verdict is a <failure>.
  auto add = [&](const std::string& name, bool pass, bool error, const std::string& detail, double time_s) {
    ++tests;
    char t[32];
    std::snprintf(t, sizeof t, "%.3f", std::max(0.0, time_s));
    cases += "    <testcase classname=\"hil." + xml_escape(sc.name) + "\" name=\"" + xml_escape(name) +
             "\" time=\"" + t + "\">\n";
    if (!pass) {
      const char* tag = error ? "error" : "failure";
      ++(error ? errors : failures);
      cases += std::string("      <") + tag + " message=\"" + xml_escape(detail) + "\">" +
               xml_escape(detail) + "</" + tag + ">\n";
    } else {
      cases += "      <system-out>" + xml_escape(detail) + "</system-out>\n";
    }
    cases += "    </testcase>\n";
  };
  for (const auto& c : r.checks) add(c.name, c.pass, c.error, c.detail, c.time_s);
  // Expectations are judged from the record after the run: no wall time of their own.
  for (const auto& v : r.judgement->verdicts) add(v.expectation->name, v.pass, false, v.detail, 0.0);
  char head[512];
  std::snprintf(
      head, sizeof head,
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"hil\" tests=\"%zu\" failures=\"%zu\" "
      "errors=\"%zu\" time=\"%.3f\">\n  <testsuite name=\"%s\" tests=\"%zu\" failures=\"%zu\" errors=\"%zu\" "
      "time=\"%.3f\">\n",
      tests, failures, errors, r.run->wall_s, xml_escape(sc.name).c_str(), tests, failures, errors,
      r.run->wall_s);
  write_file_atomically(path, std::string(head) + cases + "  </testsuite>\n</testsuites>\n");
}

void write_telemetry_csv(const SeriesTable& truth, const SeriesTable& decoded, const std::string& path) {
  const auto t_it = truth.find("p_x_m");
  const Series* time_base =
      t_it != truth.end() ? &t_it->second : (truth.empty() ? nullptr : &truth.begin()->second);
  std::string out = "t_s";
  std::vector<const Series*> tcols, dcols;
  std::vector<std::string> names;
  for (const auto& [n, s] : truth) {
    names.push_back(n);
    tcols.push_back(&s);
  }
  std::vector<std::string> dnames;
  for (const auto& [n, s] : decoded) {
    dnames.push_back(n);
    dcols.push_back(&s);
  }
  for (const auto& n : names) out += "," + n;
  for (const auto& n : dnames) out += "," + n;
  out += "\n";
  if (time_base != nullptr) {
    std::vector<std::size_t> cursor(dcols.size(), 0);
    char b[48];
    // Each value in the shortest text that identifies it, cheapest first: an integer (modes,
    // flags, ESC commands, zero forces) as digits; a value that is a float (what the bus carries:
    // every decoded series) as the shortest text that reads back to that float; anything else with
    // 9 significant digits (printf's %.9g; the exact values are in truth.csv). std::to_chars: no
    // locale, several times faster than printf.
    auto number = [&](double v) {
      b[0] = ',';
      char* end;
      if (v == std::trunc(v) && std::fabs(v) < 1e9 && !(v == 0.0 && std::signbit(v)))
        end = std::to_chars(b + 1, b + sizeof b, static_cast<int64_t>(v)).ptr;
      else if (std::isfinite(v) && static_cast<double>(static_cast<float>(v)) == v)
        end = std::to_chars(b + 1, b + sizeof b, static_cast<float>(v)).ptr;
      else
        end = std::to_chars(b + 1, b + sizeof b, v, std::chars_format::general, 9).ptr;
      out.append(b, static_cast<std::size_t>(end - b));
    };
    out.reserve(out.size() + time_base->t_us.size() * (tcols.size() + dcols.size() + 1) * 12);
    for (std::size_t i = 0; i < time_base->t_us.size(); ++i) {
      const int64_t t = time_base->t_us[i];
      std::snprintf(b, sizeof b, "%.6f", static_cast<double>(t) / 1e6);
      out += b;
      for (const Series* s : tcols) number(i < s->v.size() ? s->v[i] : 0.0);
      for (std::size_t k = 0; k < dcols.size(); ++k) {
        const Series* s = dcols[k];
        while (cursor[k] < s->t_us.size() && s->t_us[cursor[k]] <= t) ++cursor[k];
        if (cursor[k] == 0)
          out += ",";
        else
          number(s->v[cursor[k] - 1]);
      }
      out += "\n";
    }
  }
  write_file_atomically(path, out);
}

std::vector<double> telemetry_records(const SeriesTable& truth, const SeriesTable& decoded,
                                      const std::vector<std::string>& columns) {
  const auto t_it = truth.find("p_x_m");
  const Series* time_base =
      t_it != truth.end() ? &t_it->second : (truth.empty() ? nullptr : &truth.begin()->second);
  std::vector<double> data;
  if (time_base == nullptr) return data;
  struct Source {
    const Series* s = nullptr;  // null: the time, or a column that does not exist (NaN)
    bool held = false;          // a decoded series: sample and hold
    bool time = false;
  };
  std::vector<Source> src;
  for (const std::string& n : columns) {
    if (n == "t_s")
      src.push_back({nullptr, false, true});
    else if (const auto it = truth.find(n); it != truth.end())
      src.push_back({&it->second, false, false});
    else if (const auto it2 = decoded.find(n); it2 != decoded.end())
      src.push_back({&it2->second, true, false});
    else
      src.push_back({});
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t rows = time_base->t_us.size();
  data.reserve(rows * src.size());
  std::vector<std::size_t> cursor(src.size(), 0);
  for (std::size_t i = 0; i < rows; ++i) {
    const int64_t t = time_base->t_us[i];
    for (std::size_t k = 0; k < src.size(); ++k) {
      const Source& w = src[k];
      if (w.time) {
        data.push_back(static_cast<double>(t) / 1e6);
      } else if (w.s == nullptr) {
        data.push_back(nan);
      } else if (!w.held) {
        data.push_back(i < w.s->v.size() ? w.s->v[i] : 0.0);
      } else {
        std::size_t& c = cursor[k];
        while (c < w.s->t_us.size() && w.s->t_us[c] <= t) ++c;
        data.push_back(c == 0 ? nan : w.s->v[c - 1]);
      }
    }
  }
  return data;
}

PendingPlots start_plots(const Report& r, const SeriesTable& truth, const SeriesTable& decoded,
                         const std::string& dir) {
  PendingPlots out;
  // The plotted columns come from the table telemetry.csv holds (telemetry_records).
  auto col = [&](const std::string& n) { return truth.count(n) > 0 || decoded.count(n) > 0; };
  // gnuplot reads the plotted columns from a binary file of doubles: parsing text once per series
  // cost ~0.3 s of gnuplot CPU per 25 s run.
  const std::string data_path = dir + "/.plot-data.bin";
  std::vector<std::string> wanted{"t_s"};  // record column k + 1 = wanted[k]
  auto series = [&](const std::string& n, const std::string& title, bool dashed, int color,
                    double scale = 1.0) {
    plot::Series s;
    s.csv_path = data_path;
    s.x_column = 1;
    auto it = std::find(wanted.begin(), wanted.end(), n);
    if (it == wanted.end()) it = wanted.insert(wanted.end(), n);
    s.y_column = static_cast<int>(it - wanted.begin()) + 1;
    s.title = title;
    s.dashed = dashed;
    s.color = color;
    s.y_scale = scale;
    return s;
  };
  const Scenario& sc = *r.scenario;
  const std::pair<double, double> x_range{0.0, static_cast<double>(sc.duration_us()) / 1e6};
  // Plot columns computed here (closed forms), not taken from the telemetry: name, value at time t.
  std::vector<std::pair<std::string, std::function<double(int64_t)>>> computed;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // The closed-form rest position after the push, per axis, from the push's end on.
  std::optional<plant::Vec3> rest_offset;
  int64_t rest_from_us = 0;
  plant::Vec3 before_push = plant::Vec3::Zero();
  if (!sc.world.pushes.empty()) {
    const auto& push = sc.world.pushes.front();
    rest_from_us = push.profile == plant::PushProfile::kSamples && !push.samples.empty()
                       ? push.start_us + push.samples.back().t_us
                       : push.start_us + push.duration_us;
    const bool ends = push.profile == plant::PushProfile::kSamples || push.duration_us > 0;
    const int64_t b0 = std::max<int64_t>(0, push.start_us - 500000);
    bool have_before = true;
    for (int i = 0; i < 3; ++i) {
      const auto it = truth.find(std::string("p_") + "xyz"[i] + "_m");
      const auto m =
          it == truth.end() ? std::nullopt : window_stat(it->second, Stat::kMean, b0, push.start_us);
      if (m)
        before_push[i] = *m;
      else
        have_before = false;
    }
    if (ends && have_before) rest_offset = predicted_rest_offset(sc, truth);
  }
  // The controller's state is drawn only while it is armed (before that its virtual mass sits at the
  // origin and its force estimate at zero, which are not states of the vehicle).
  const bool have_armed = col("ctl_armed");
  auto controller_series = [&](const std::string& n, const std::string& title, bool dashed, int color) {
    plot::Series s = series(n, title, dashed, color);
    if (have_armed) s.mask_column = series("ctl_armed", "", false, 0).y_column;
    return s;
  };
  // Positions: vehicle (solid) and virtual mass (dashed) per axis, as in the paper's Figures 8 and 9.
  plot::Figure pos;
  pos.png_path = dir + "/positions.png";
  pos.title = sc.name + ": vehicle (solid) and virtual mass (dashed), world NED";
  pos.x_range = x_range;
  const char* ax[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    plot::Panel p;
    p.title = ax[i];
    p.x_label = "t [s]";
    p.y_label = std::string(ax[i]) + " [m]";
    p.key = pos.panels.empty();  // the same two lines in every panel: one key, on the top panel
    if (col(std::string("p_") + ax[i] + "_m"))
      p.series.push_back(series(std::string("p_") + ax[i] + "_m", "vehicle", false, 1));
    if (col(std::string("ctl_vm_") + ax[i] + "_m"))
      p.series.push_back(controller_series(std::string("ctl_vm_") + ax[i] + "_m", "virtual mass", true, 2));
    if (rest_offset && (*rest_offset)[i] != 0.0 && !p.series.empty()) {
      const std::string n = std::string("closed_form_rest_") + ax[i] + "_m";
      const double rest = before_push[i] + (*rest_offset)[i];
      computed.emplace_back(n,
                            [rest, rest_from_us, nan](int64_t t) { return t >= rest_from_us ? rest : nan; });
      p.series.push_back(series(n, "closed form: rest after the push", false, 0));
      p.series.back().reference = true;
      p.key = true;
    }
    if (!p.series.empty()) pos.panels.push_back(p);
  }
  // Forces: wall F/T and truth, the controller's estimate along the wall normal, the hand tool; where
  // the scenario has a closed form for the steady contact force, a second panel zooms onto it (the
  // impact spike is several times the steady force) with the closed form drawn as a reference.
  plot::Figure frc;
  frc.png_path = dir + "/forces.png";
  frc.title = sc.name + ": interaction forces";
  frc.x_range = x_range;
  plot::Panel fp;
  fp.title = "whole run";
  fp.x_label = "t [s]";
  fp.y_label = "force [N]";
  if (col("ft0_fz_N")) fp.series.push_back(series("ft0_fz_N", "wall F/T (normal)", false, 1));
  for (std::size_t i = 0; i < sc.world.walls.size(); ++i) {
    if (!sc.world.walls[i].ft_sensor) continue;  // the pressed wall: the first with an F/T sensor
    const std::string n = "wall" + std::to_string(i) + "_fn_N";
    if (col(n)) fp.series.push_back(series(n, "wall contact (truth)", true, 3));
    break;
  }
  if (col("ctl_fext_normal_N"))
    fp.series.push_back(controller_series("ctl_fext_normal_N", "controller estimate (eq. 19)", false, 2));
  for (int i = 0; i < 3; ++i) {
    const std::string n = std::string("hand_f") + ax[i] + "_N";
    if (col(n) && !sc.world.pushes.empty())
      fp.series.push_back(series(n, std::string("hand F/T ") + ax[i], false, 4 + i));
  }
  // The closed form over the run (NaN where there is none), sampled on the steps of the ground
  // station's script; its largest value sets the zoom.
  double reference_max = 0.0;
  std::vector<std::pair<int64_t, double>> reference;
  if (!fp.series.empty()) {
    std::vector<int64_t> times{0};
    for (const auto& cmd : sc.world.ground_station) times.push_back(cmd.t_us);
    std::sort(times.begin(), times.end());
    for (const int64_t t : times) {
      const auto f = predicted_contact_force(sc, t);
      reference.emplace_back(t, f ? *f : std::numeric_limits<double>::quiet_NaN());
      if (f && *f > reference_max) reference_max = *f;
    }
  }
  if (!fp.series.empty()) frc.panels.push_back(fp);
  if (reference_max > 0.0) {
    computed.emplace_back(kReferenceColumn, [reference, nan](int64_t t) {
      if (reference.empty() || t < reference.front().first) return nan;
      const auto it =
          std::upper_bound(reference.begin(), reference.end(), t,
                           [](int64_t x, const std::pair<int64_t, double>& e) { return x < e.first; });
      return std::prev(it)->second;
    });
    plot::Panel zoom = fp;
    zoom.title = "steady contact force (zoom)";
    zoom.key = false;
    zoom.y_range = std::make_pair(-0.1 * reference_max, 1.6 * reference_max);
    zoom.series.push_back(
        series(kReferenceColumn, "closed form, steady state: (K_p^r/K_p^v)|f_v|", false, 0));
    zoom.series.back().reference = true;
    fp.series.push_back(zoom.series.back());
    frc.panels.front() = fp;
    frc.panels.push_back(zoom);
  } else {
    frc.height_px = 600;
  }
  std::vector<plot::Figure> figs;
  for (plot::Figure* f : {&pos, &frc})
    if (!f->panels.empty()) figs.push_back(*f);
  if (figs.empty()) return out;
  // The records, thinned to one min/max pair per pixel column of the widest figure.
  std::size_t buckets = 0;
  for (const auto& f : figs) buckets = std::max(buckets, static_cast<std::size_t>(f.width_px));
  std::vector<double> records = telemetry_records(truth, decoded, wanted);
  for (const auto& [name, value] : computed) {
    // A computed column: its value at each row's time (column 0).
    const auto it = std::find(wanted.begin(), wanted.end(), name);
    if (it == wanted.end()) continue;
    const std::size_t w = wanted.size(), c = static_cast<std::size_t>(it - wanted.begin());
    for (std::size_t row = 0; row * w < records.size(); ++row)
      records[row * w + c] = value(static_cast<int64_t>(std::llround(records[row * w] * 1e6)));
  }
  const std::vector<double> data = plot::min_max_decimate(records, wanted.size(), buckets);
  {
    std::ofstream o(data_path, std::ios::binary | std::ios::trunc);
    o.write(reinterpret_cast<const char*>(data.data()),
            static_cast<std::streamsize>(data.size() * sizeof(double)));
    if (!o) {
      out.note = "cannot write " + data_path;
      return out;
    }
  }
  for (auto& f : figs) {
    out.png_paths.push_back(f.png_path);
    for (auto& p : f.panels)
      for (auto& s : p.series) s.binary_doubles = static_cast<int>(wanted.size());
  }
  out.data_path = data_path;
  out.rendering = plot::Rendering::start(std::move(figs));
  return out;
}

std::vector<std::string> finish_plots(PendingPlots& p, std::string& note) {
  std::vector<std::string> written;
  note = p.note;
  const std::vector<plot::Result> res = p.rendering.finish();
  if (!p.data_path.empty()) {
    std::error_code ec;
    fs::remove(p.data_path, ec);
  }
  if (!res.empty() && !res.front().ok && res.front().error.rfind("cannot start gnuplot", 0) == 0) {
    note = "gnuplot is not installed: no plots";
    return written;
  }
  for (std::size_t i = 0; i < res.size() && i < p.png_paths.size(); ++i) {
    if (res[i].ok)
      written.push_back(p.png_paths[i]);
    else
      note += (note.empty() ? "" : "; ") + fs::path(p.png_paths[i]).filename().string() + ": " + res[i].error;
  }
  return written;
}

std::string summary_text(const Report& r, const std::string& out_dir) {
  const Scenario& sc = *r.scenario;
  const RunOutcome& run = *r.run;
  std::string s;
  char b[512];
  std::snprintf(b, sizeof b, "%s  %s  seed %llu  %.2f s simulated in %.2f s wall (%.1fx real time)\n",
                r.pass() ? "PASS" : "FAIL", sc.name.c_str(), static_cast<unsigned long long>(sc.world.seed),
                static_cast<double>(std::max<int64_t>(run.sim_time_reached_us, 0)) / 1e6, run.wall_s,
                run.wall_s > 0
                    ? static_cast<double>(std::max<int64_t>(run.sim_time_reached_us, 0)) / 1e6 / run.wall_s
                    : 0.0);
  s += b;
  if (run.external) {
    const ExternalReport& e = *run.external;
    if (e.name.empty())
      std::snprintf(b, sizeof b, "  controller: external, node %u on %s: not identified", e.node,
                    e.bus.c_str());
    else
      std::snprintf(b, sizeof b,
                    "  controller: external, node %u on %s: %s %s, session %u; %zu parameter%s set", e.node,
                    e.bus.c_str(), e.name.c_str(), e.version.c_str(), e.session, e.params_set.size(),
                    e.params_set.size() == 1 ? "" : "s");
    s += b;
    for (std::size_t i = 0; i < e.params_set.size() && i < 4; ++i) s += (i ? ", " : " (") + e.params_set[i];
    if (!e.params_set.empty()) s += e.params_set.size() > 4 ? ", ...)" : ")";
    if (e.clock_s >= 0) {
      std::snprintf(b, sizeof b, "; first step %.3f s after start (%zu GetSet, median round trip %.0f us)",
                    e.clock_s, e.getset_rtt_us.size(), median_of(e.getset_rtt_us));
      s += b;
    }
    s += "\n";
    if (e.commit_differs)
      s += "  note: the controller was built from another commit than this hil (" + e.version + " vs " +
           e.this_version + ")\n";
  }
  for (const auto& c : r.checks)
    s += std::string("  ") + (c.pass ? "ok  " : "FAIL") + "  " + c.name + ": " + c.detail + "\n";
  if (run.before_clock)
    s += "  (" + std::to_string(r.judgement->verdicts.size()) +
         " expectations not judged: the run ended before the plant's clock started)\n";
  else
    for (const auto& v : r.judgement->verdicts)
      s += std::string("  ") + (v.pass ? "ok  " : "FAIL") + "  " + v.expectation->name + ": " + v.detail +
           "\n";
  for (const RunEvent& e : r.events) {
    std::snprintf(b, sizeof b, "  event t=%.3f s: %s\n", static_cast<double>(e.t_us) / 1e6, e.what.c_str());
    s += b;
  }
  s += "  record: " + out_dir + "/ (bus.log, telemetry.csv, result.json, junit.xml, plots)\n";
  return s;
}

}  // namespace hil::harness
