#include "sweep/summary.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "hil/control/params.hpp"
#include "hil/input/input_file.hpp"
#include "hil/json/json.hpp"
#include "plot.hpp"
#include "text_file.hpp"
#include "yaml_reader.hpp"

namespace hil::harness::sweep {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxPlotRuns = 24;

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string csv(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos && (s.empty() || (s.front() != ' ' && s.back() != ' ')))
    return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c;
  }
  return o + "\"";
}

using json::Json;

// n[key], null when n is not an object or has no such key.
const Json& member(const Json& n, const char* key) {
  static const Json none;
  if (!n.is_object()) return none;
  const auto it = n.find(key);
  return it == n.end() ? none : *it;
}

std::optional<double> number_or_null(const Json& n) {
  if (n.is_null()) return std::nullopt;
  return n.get<double>();  // throws for what is not a number
}

std::string scalar_or(const Json& n, const std::string& def) {
  if (n.is_string()) return n.get<std::string>();
  return n.is_number() || n.is_boolean() ? n.dump() : def;
}

// The elements of a list (nothing for a missing one).
const Json& list(const Json& n) {
  static const Json none = Json::array();
  if (n.is_null()) return none;
  if (!n.is_array()) throw std::invalid_argument(n.type_name() + std::string(" where a list belongs"));
  return n;
}

/// Appends " #2", " #3", ... to names that repeat within one run, so each column is one value.
template <class T>
std::vector<std::string> unique_names(const std::vector<T>& items) {
  std::map<std::string, int> seen;
  std::vector<std::string> out;
  for (const auto& it : items) {
    const int k = ++seen[it.name];
    out.push_back(k == 1 ? it.name : it.name + " #" + std::to_string(k));
  }
  return out;
}

std::string group_of(const RunRecord& r) {
  if (!r.sweep.empty()) return r.sweep;
  return r.scenario.empty() ? std::string("runs") : r.scenario;
}

/// 1-based column numbers of a CSV header by name.
std::map<std::string, int> csv_columns(const std::string& path) {
  std::map<std::string, int> cols;
  // Only a regular file is plotted (a FIFO there would block gnuplot and this read alike), and
  // only its first line is read, up to 64 KiB.
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return cols;
  std::ifstream in(path);
  std::string header;
  char c = 0;
  while (header.size() < (64u << 10) && in.get(c) && c != '\n') header += c;
  if (header.empty()) return cols;
  std::size_t p = 0;
  int k = 1;
  while (p <= header.size()) {
    const auto c = header.find(',', p);
    cols[header.substr(p, c == std::string::npos ? std::string::npos : c - p)] = k++;
    if (c == std::string::npos) break;
    p = c + 1;
  }
  return cols;
}

void write_text(const std::string& path, const std::string& text, Summary& s) {
  write_file_atomically(path, text);
  s.files.push_back(path);
}

std::optional<double> lookup(const RunRecord& r, const std::string& metric, std::string& note) {
  if (!r.has_result) {
    note = "no result.json";
    return std::nullopt;
  }
  for (const auto& e : r.expectations)
    if (e.name == metric) {
      if (!e.value) note = "the expectation has no value: " + e.detail;
      return e.value;
    }
  for (const auto& m : r.metrics)
    if (m.name == metric) {
      if (!m.value) note = "the metric has no value: " + m.detail;
      return m.value;
    }
  note = "no expectation or metric named '" + metric + "' in result.json";
  return std::nullopt;
}

std::vector<SweepVerdict> judge_sweeps(const Collection& c, const SummaryOptions& opt, std::size_t& failed) {
  std::set<std::string> names;
  for (const auto& r : c.runs)
    if (!r.sweep.empty()) names.insert(r.sweep);
  for (const auto& s : c.sweeps) names.insert(s.name);
  std::vector<SweepVerdict> out;
  for (const auto& name : names) {
    SweepVerdict v;
    v.sweep = name;
    const SweepInfo* info = nullptr;
    for (const auto& s : c.sweeps)
      if (s.name == name) info = &s;
    std::vector<const RunRecord*> runs;
    std::set<std::string> ids;
    for (const auto& r : c.runs)
      if (r.sweep == name) {
        runs.push_back(&r);
        ids.insert(r.id);
      }
    v.present = runs.size();
    if (info != nullptr) {
      v.expected = info->run_ids.size();
      for (const auto& id : info->run_ids)
        if (!ids.count(id)) v.missing.push_back(id);
    }
    v.judged = info != nullptr && v.missing.empty();
    if (info != nullptr) {
      for (const auto& k : info->checks) {
        CheckResult res;
        if (v.judged) {
          std::vector<CheckRun> cr;
          for (const RunRecord* r : runs) {
            CheckRun x;
            x.id = r->id;
            for (const auto& [l, t] : r->params) {
              double d = 0;
              if (parse_double(t, d)) x.params[l] = d;
            }
            x.value = lookup(*r, k.metric, x.note);
            cr.push_back(std::move(x));
          }
          res = evaluate_check(k, cr);
        } else {
          res.name = k.name;
          res.judged = false;
          res.detail = "not judged: " + std::to_string(v.present) + " of " + std::to_string(v.expected) +
                       " runs present (judge it with hil report over every shard's folder)";
        }
        if (!res.pass && (res.judged || !opt.partial)) ++failed;
        v.checks.push_back(std::move(res));
      }
      if (!v.missing.empty() && !opt.partial) ++failed;  // "every run present" fails
    }
    out.push_back(std::move(v));
  }
  return out;
}

std::string runs_csv(const Collection& c) {
  std::vector<std::string> labels, metrics, expects;
  auto add = [](std::vector<std::string>& v, const std::string& s) {
    if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
  };
  for (const auto& r : c.runs) {
    for (const auto& [l, _] : r.params) add(labels, l);
    for (const auto& n : unique_names(r.metrics)) add(metrics, n);
    for (const auto& n : unique_names(r.expectations)) add(expects, n);
  }
  std::string out = "run_id,sweep,scenario,seed";
  for (const auto& l : labels) out.append(1, ',').append(csv(l));
  out += ",pass,end,failed";
  for (const auto& m : metrics) out.append(1, ',').append(csv("metric:" + m));
  for (const auto& e : expects) out.append(1, ',').append(csv("expect:" + e));
  out += "\n";
  for (const auto& r : c.runs) {
    out += csv(r.id) + "," + csv(r.sweep) + "," + csv(r.scenario) + "," +
           (r.seed ? std::to_string(*r.seed) : "");
    for (const auto& l : labels) {
      std::string v;
      for (const auto& [k, t] : r.params)
        if (k == l) v = t;
      out.append(1, ',').append(csv(v));
    }
    std::string failed;
    for (const auto& f : r.failures()) failed += (failed.empty() ? "" : "; ") + f;
    out += std::string(",") + (r.pass ? "true" : "false") + "," + csv(r.end) + "," + csv(failed);
    auto values = [&](const std::vector<RunItem>& items, const std::vector<std::string>& cols) {
      const auto names = unique_names(items);
      for (const auto& col : cols) {
        std::string v;
        for (std::size_t i = 0; i < items.size(); ++i)
          if (names[i] == col && items[i].value) v = shortest(*items[i].value);
        out.append(1, ',').append(v);
      }
    };
    values(r.metrics, metrics);
    values(r.expectations, expects);
    out += "\n";
  }
  return out;
}

std::string classname(const std::string& sweep, const std::string& id) {
  auto dots = [](std::string s) {
    std::replace(s.begin(), s.end(), '.', '_');
    std::replace(s.begin(), s.end(), '/', '.');
    return s;
  };
  return "hil." + (sweep.empty() ? dots(id) : dots(sweep) + "." + dots(id));
}

std::string junit_xml(const Collection& c, const std::vector<SweepVerdict>& verdicts, bool partial) {
  std::string suites;
  std::size_t all_tests = 0, all_failures = 0, all_skipped = 0;
  struct Case {
    std::string name;
    bool pass;
    bool skipped;
    std::string detail;
  };
  auto suite = [&](const std::string& name, const std::string& cls, const std::vector<Case>& cases,
                   const std::vector<std::pair<std::string, std::string>>& props) {
    std::size_t failures = 0, skipped = 0;
    std::string body;
    for (const auto& k : cases) {
      body += "    <testcase classname=\"" + xml_escape(cls) + "\" name=\"" + xml_escape(k.name) + "\">\n";
      if (k.skipped) {
        ++skipped;
        body += "      <skipped message=\"" + xml_escape(k.detail) + "\"/>\n";
      } else if (!k.pass) {
        ++failures;
        body += "      <failure message=\"" + xml_escape(k.detail) + "\">" + xml_escape(k.detail) +
                "</failure>\n";
      } else {
        body += "      <system-out>" + xml_escape(k.detail) + "</system-out>\n";
      }
      body += "    </testcase>\n";
    }
    suites += "  <testsuite name=\"" + xml_escape(name) + "\" tests=\"" + std::to_string(cases.size()) +
              "\" failures=\"" + std::to_string(failures) + "\" errors=\"0\" skipped=\"" +
              std::to_string(skipped) + "\">\n";
    if (!props.empty()) {
      suites += "    <properties>\n";
      for (const auto& [k, v] : props)
        suites += "      <property name=\"" + xml_escape(k) + "\" value=\"" + xml_escape(v) + "\"/>\n";
      suites += "    </properties>\n";
    }
    suites += body + "  </testsuite>\n";
    all_tests += cases.size();
    all_failures += failures;
    all_skipped += skipped;
  };
  for (const auto& r : c.runs) {
    std::vector<Case> cases;
    if (!r.has_result) {
      cases.push_back(
          {"result.json present", false, false,
           "no result.json" + (r.hil_run_exit ? " (hil run exit " + std::to_string(*r.hil_run_exit) + ")"
                                              : std::string(" (the run did not end)"))});
    }
    for (const auto& k : r.checks) cases.push_back({k.name, k.pass, false, k.detail});
    for (const auto& e : r.expectations) cases.push_back({e.name, e.pass, false, e.detail});
    std::vector<std::pair<std::string, std::string>> props;
    if (!r.scenario.empty()) props.emplace_back("scenario", r.scenario);
    if (r.seed) props.emplace_back("seed", std::to_string(*r.seed));
    for (const auto& p : r.params) props.push_back(p);
    suite(r.full_id(), classname(r.sweep, r.id), cases, props);
  }
  for (const auto& v : verdicts) {
    if (v.expected == 0 && v.checks.empty()) continue;  // no sweep.json: nothing to judge
    std::vector<Case> cases;
    std::string missing;
    for (std::size_t i = 0; i < v.missing.size() && i < 20; ++i) missing += (i ? ", " : "") + v.missing[i];
    if (v.missing.size() > 20) missing += ", ...";
    const bool all = v.missing.empty();
    cases.push_back({"all " + std::to_string(v.expected) + " runs present", all, !all && partial,
                     std::to_string(v.present) + " of " + std::to_string(v.expected) + " runs present" +
                         (all ? std::string() : "; missing: " + missing)});
    for (const auto& k : v.checks) cases.push_back({k.name, k.pass, !k.judged && partial, k.detail});
    suite(v.sweep + " (sweep)", "hil." + v.sweep + ".sweep", cases, {});
  }
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"hil report\" tests=\"" +
         std::to_string(all_tests) + "\" failures=\"" + std::to_string(all_failures) +
         "\" errors=\"0\" skipped=\"" + std::to_string(all_skipped) + "\">\n" + suites + "</testsuites>\n";
}

std::string checks_csv(const std::vector<SweepVerdict>& verdicts) {
  std::string out = "sweep,check,judged,pass,value,detail\n";
  for (const auto& v : verdicts)
    for (const auto& k : v.checks)
      out += csv(v.sweep) + "," + csv(k.name) + "," + (k.judged ? "true" : "false") + "," +
             (k.pass ? "true" : "false") + "," + (k.value ? shortest(*k.value) : "") + "," + csv(k.detail) +
             "\n";
  return out;
}

std::string timing_csv(const Collection& c) {
  std::string out = "run_id,sweep,wall_time_s,real_time_factor\n";
  for (const auto& r : c.runs)
    out += csv(r.id) + "," + csv(r.sweep) + "," + (r.has_result ? fmt(r.wall_s) : "") + "," +
           (r.has_result ? fmt(r.real_time_factor) : "") + "\n";
  return out;
}

// A run's line in an overlay: its swept parameters as "name = value unit" (the controller's parameters
// with their unit from the parameter table), or its id when it has none.
std::string overlay_label(const RunRecord& r, const SweepInfo* info) {
  std::string out;
  for (const auto& [label, value] : r.params) {
    std::string key = label, unit;
    if (info != nullptr)
      for (const auto& [l, k] : info->parameters)
        if (l == label) key = k;
    constexpr std::string_view kController = "controller.";
    if (key.rfind(kController, 0) == 0) {
      key = key.substr(kController.size());
      if (const auto id = control::find_param(key);
          id && control::spec(*id).kind != control::ParamKind::kChoice)
        unit = std::string(control::spec(*id).unit);
    }
    if (unit == "-" || unit == "1") unit.clear();
    out += (out.empty() ? "" : ", ") + key + " = " + value + (unit.empty() ? "" : " " + unit);
  }
  return out.empty() ? r.id : out;
}

void write_plots(const Collection& c, const SummaryOptions& opt, Summary& s) {
  if (!plot::gnuplot_available()) {
    s.notes.push_back("gnuplot is not installed: no plots");
    return;
  }
  std::map<std::string, std::vector<const RunRecord*>> groups;
  for (const auto& r : c.runs)
    if (fs::exists(fs::path(r.folder) / "telemetry.csv")) groups[group_of(r)].push_back(&r);
  for (const auto& [g, runs] : groups) {
    PlotSpec ps;
    const SweepInfo* sweep_info = nullptr;
    for (const auto& info : c.sweeps)
      if (info.name == g) {
        ps = info.plot;
        sweep_info = &info;
      }
    plot::Figure pos, frc;
    pos.png_path = opt.out_dir + "/" + g + "_positions.png";
    pos.title = g + ": vehicle (solid) and virtual mass (dashed) along " + ps.axis + ", every run";
    pos.height_px = 600;
    pos.width_px = 1100;
    frc.png_path = opt.out_dir + "/" + g + "_forces.png";
    frc.title = g + ": " + ps.force + ", every run";
    frc.height_px = 600;
    frc.width_px = 1100;
    plot::Panel pp, fp;
    pp.title = ps.axis + " (world NED)";
    pp.x_label = fp.x_label = "t [s]";
    pp.y_label = ps.axis + " [m]";
    fp.title = ps.force == "ft0_fz_N" ? "wall F/T, normal force (ft0_fz_N)" : ps.force;
    fp.y_label = "force [N]";
    const std::size_t n = std::min(runs.size(), kMaxPlotRuns);
    if (runs.size() > kMaxPlotRuns)
      s.notes.push_back(g + ": the plots show the first " + std::to_string(kMaxPlotRuns) + " of " +
                        std::to_string(runs.size()) + " runs");
    for (std::size_t k = 0; k < n; ++k) {
      const std::string tel = (fs::path(runs[k]->folder) / "telemetry.csv").string();
      const auto cols = csv_columns(tel);
      const int color = static_cast<int>(k % 8) + 1;
      auto series = [&](int col, const std::string& title, bool dashed) {
        plot::Series x;
        x.csv_path = tel;
        x.x_column = 1;
        x.y_column = col;
        x.title = title;
        x.dashed = dashed;
        x.color = color;
        return x;
      };
      const auto p = cols.find("p_" + ps.axis + "_m");
      const auto v = cols.find("ctl_vm_" + ps.axis + "_m");
      const auto f = cols.find(ps.force);
      const std::string label = overlay_label(*runs[k], sweep_info);
      const auto armed = cols.find("ctl_armed");
      if (p != cols.end()) pp.series.push_back(series(p->second, label, false));
      if (v != cols.end()) {
        // The virtual mass in the run's colour, dashed, without a key entry of its own.
        pp.series.push_back(series(v->second, "", true));
        if (armed != cols.end()) pp.series.back().mask_column = armed->second;
      }
      if (f != cols.end()) fp.series.push_back(series(f->second, label, false));
    }
    if (!pp.series.empty()) pos.panels.push_back(pp);
    if (!fp.series.empty()) frc.panels.push_back(fp);
    for (plot::Figure* fig : {&pos, &frc}) {
      if (fig->panels.empty()) {
        s.notes.push_back(fs::path(fig->png_path).filename().string() + ": no run has the columns to plot");
        continue;
      }
      const plot::Result res = plot::render(*fig);
      if (res.ok)
        s.files.push_back(fig->png_path);
      else
        s.notes.push_back(fs::path(fig->png_path).filename().string() + ": " + res.error);
    }
  }
}

}  // namespace

std::vector<std::string> RunRecord::failures() const {
  std::vector<std::string> f;
  if (!has_result)
    f.push_back("no result.json" + (hil_run_exit ? " (hil run exit " + std::to_string(*hil_run_exit) + ")"
                                                 : std::string(" (did not end)")));
  for (const auto& c : checks)
    if (!c.pass) f.push_back(c.name);
  for (const auto& e : expectations)
    if (!e.pass) f.push_back(e.name);
  if (has_result && f.empty() && hil_run_exit && *hil_run_exit != 0)
    f.push_back("hil run exit " + std::to_string(*hil_run_exit));
  return f;
}

RunRecord read_run_folder(const std::string& folder, const std::string& plain_id) {
  RunRecord r;
  r.folder = folder;
  const fs::path run_json = fs::path(folder) / "sweep_run.json";
  const fs::path result = fs::path(folder) / "result.json";
  const bool sweep_run = fs::exists(run_json);
  r.has_result = fs::exists(result);
  if (!sweep_run && !r.has_result) throw InputError(folder + ": neither result.json nor sweep_run.json");
  if (sweep_run) {
    const RunInfo ri = read_run_json(run_json.string());
    r.sweep = ri.sweep;
    r.fingerprint = ri.fingerprint;
    r.id = ri.id;
    r.seed = ri.seed;
    r.params = ri.values;
    r.hil_run_exit = ri.exit;
  } else {
    r.id = plain_id;
  }
  if (!r.has_result) {
    r.end = "no result";
    return r;
  }
  const std::string path = result.string();
  std::string text;
  try {
    text = input::read_input_file(path, input::kReportFileMaxBytes, "result.json");
  } catch (const input::InputFileError& e) {
    throw InputError(e.what());
  }
  Json n;
  try {
    n = json::parse(text, path);
  } catch (const json::JsonError& e) {
    throw InputError(e.what());
  }
  if (!n.is_object() || !n.contains("outcome") || !n.contains("pass"))
    throw InputError(path + ": not a result.json of hil run");
  try {
    const Json& outcome = member(n, "outcome");
    r.scenario = scalar_or(member(n, "scenario"), "");
    if (!r.seed && n.contains("seed")) r.seed = n.at("seed").get<uint64_t>();
    r.pass = n.at("pass").get<bool>() && (!r.hil_run_exit || *r.hil_run_exit == 0);
    r.end = scalar_or(member(outcome, "end"), "?");
    if (const Json& w = member(outcome, "wall_time_s"); !w.is_null()) r.wall_s = w.get<double>();
    if (const Json& f = member(outcome, "real_time_factor"); !f.is_null())
      r.real_time_factor = f.get<double>();
    for (const Json& c : list(member(n, "checks")))
      r.checks.push_back({scalar_or(member(c, "name"), "?"), std::nullopt, member(c, "pass").get<bool>(),
                          scalar_or(member(c, "detail"), "")});
    for (const Json& e : list(member(n, "expectations")))
      r.expectations.push_back({scalar_or(member(e, "name"), "?"), number_or_null(member(e, "value")),
                                member(e, "pass").get<bool>(), scalar_or(member(e, "detail"), "")});
    for (const Json& m : list(member(n, "metrics")))
      r.metrics.push_back({scalar_or(member(m, "name"), "?"), number_or_null(member(m, "value")), true,
                           scalar_or(member(m, "note"), "")});
  } catch (const std::exception& e) {  // a value of the wrong type
    throw InputError(path + ": not readable as a result.json: " + e.what());
  }
  return r;
}

Collection assemble(std::vector<RunRecord> runs, std::vector<SweepInfo> sweeps) {
  Collection c;
  std::sort(sweeps.begin(), sweeps.end(),
            [](const SweepInfo& a, const SweepInfo& b) { return a.name < b.name; });
  for (auto& s : sweeps) {
    if (!c.sweeps.empty() && c.sweeps.back().name == s.name) {
      if (c.sweeps.back().fingerprint != s.fingerprint)
        throw InputError(s.path + ": sweep " + s.name + " in another version than " + c.sweeps.back().path +
                         " (fingerprint " + s.fingerprint + " vs " + c.sweeps.back().fingerprint +
                         "): the folders hold results of different sweep files");
      continue;
    }
    c.sweeps.push_back(std::move(s));
  }
  std::sort(runs.begin(), runs.end(), [](const RunRecord& a, const RunRecord& b) {
    return a.sweep != b.sweep ? a.sweep < b.sweep : a.id < b.id;
  });
  for (std::size_t i = 1; i < runs.size(); ++i)
    if (runs[i].sweep == runs[i - 1].sweep && runs[i].id == runs[i - 1].id)
      throw InputError(runs[i].folder + ": run " + runs[i].full_id() + " is also in " + runs[i - 1].folder +
                       " (give each folder once)");
  for (const auto& r : runs)
    for (const auto& s : c.sweeps)
      if (s.name == r.sweep && s.fingerprint != r.fingerprint)
        throw InputError(r.folder + ": run " + r.full_id() + " belongs to another version of sweep " +
                         s.name + " than " + s.path + " (fingerprint " + r.fingerprint + " vs " +
                         s.fingerprint + ")");
  c.runs = std::move(runs);
  return c;
}

Collection collect(const std::vector<std::string>& dirs) {
  std::map<std::string, std::string> folders;  // canonical folder -> id for a plain run
  std::set<std::string> sweep_files;
  for (const auto& d : dirs) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) throw InputError(d + ": no such folder");
    const fs::path root = fs::canonical(d);
    const std::string root_name = root.filename().string();
    auto consider = [&](const fs::path& file) {
      const std::string name = file.filename().string();
      if (name == "sweep.json") sweep_files.insert(fs::canonical(file).string());
      if (name != "result.json" && name != "sweep_run.json") return;
      const fs::path folder = fs::canonical(file.parent_path());
      const fs::path rel = folder.lexically_relative(root);
      const std::string id = rel == "." ? root_name : root_name + "/" + rel.generic_string();
      folders.emplace(folder.string(), id);
    };
    for (const auto& e :
         fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec))
      if (e.is_regular_file()) consider(e.path());
  }
  // A sweep.json without any run is a report too (every run missing): the folder of a sweep whose
  // shards all failed before they ran (hil sweep --submit writes OUT/shards/sweep.json first).
  if (folders.empty() && sweep_files.empty()) {
    std::string list;
    for (const auto& d : dirs) list += (list.empty() ? "" : ", ") + d;
    throw InputError(list + ": no run found (no result.json or sweep_run.json below)");
  }
  std::vector<RunRecord> runs;
  for (const auto& [f, id] : folders) runs.push_back(read_run_folder(f, id));
  std::vector<SweepInfo> sweeps;
  for (const auto& f : sweep_files) sweeps.push_back(read_sweep_json(f));
  return assemble(std::move(runs), std::move(sweeps));
}

Summary write_summary(const Collection& c, const SummaryOptions& opt) {
  Summary s;
  {
    // A summary folder of an earlier summary (the marker) is rewritten; any other folder only if
    // none of the summary's files is there: a summary never overwrites a file it did not create.
    std::error_code ec;
    const fs::path d(opt.out_dir);
    constexpr const char* kMarker = ".hil-summary";
    if (fs::exists(d, ec) && !fs::exists(d / kMarker, ec))
      for (const char* n : {"runs.csv", "junit.xml", "checks.csv", "timing.csv"})
        if (fs::exists(d / n, ec))
          throw InputError("--out " + opt.out_dir + ": holds " + n + " but is not a summary folder (no " +
                           kMarker +
                           "); a summary does not overwrite files it did not create: give a new folder");
    fs::create_directories(d);
    write_file_atomically((d / kMarker).string(), "a summary folder of hil report / hil sweep\n");
  }
  s.runs = c.runs.size();
  for (const auto& r : c.runs)
    if (!r.pass) ++s.failed_runs;
  s.sweeps = judge_sweeps(c, opt, s.failed_checks);
  write_text(opt.out_dir + "/runs.csv", runs_csv(c), s);
  write_text(opt.out_dir + "/junit.xml", junit_xml(c, s.sweeps, opt.partial), s);
  write_text(opt.out_dir + "/checks.csv", checks_csv(s.sweeps), s);
  write_text(opt.out_dir + "/timing.csv", timing_csv(c), s);
  if (opt.plots) write_plots(c, opt, s);
  return s;
}

std::string summary_text(const Summary& s, const Collection& c) {
  std::string t;
  const bool list_all = c.runs.size() <= 40;
  for (const auto& r : c.runs) {
    if (r.pass && !list_all) continue;
    t += std::string("  ") + (r.pass ? "PASS  " : "FAIL  ") + r.full_id();
    if (!r.pass) {
      const auto f = r.failures();
      std::string what;
      for (std::size_t i = 0; i < f.size() && i < 3; ++i) what += (i ? "; " : "") + f[i];
      if (f.size() > 3) what += "; +" + std::to_string(f.size() - 3) + " more";
      t += ": " + what;
    }
    t += "\n";
  }
  for (const auto& v : s.sweeps) {
    if (v.expected == 0 && v.checks.empty()) continue;
    t += "  sweep " + v.sweep + ": " + std::to_string(v.present) + " of " + std::to_string(v.expected) +
         " runs";
    if (!v.missing.empty())
      t += " (" + std::to_string(v.missing.size()) + " missing: " + v.missing.front() +
           (v.missing.size() > 1 ? ", ..." : "") + ")";
    t += "\n";
    for (const auto& k : v.checks)
      t += std::string("    ") +
           (!k.judged ? "--  "
            : k.pass  ? "ok  "
                      : "FAIL") +
           "  " + k.name + ": " + k.detail + "\n";
  }
  char b[256];
  std::snprintf(b, sizeof b, "%s  %zu runs, %zu passed, %zu failed; sweep checks: %zu failed\n",
                s.pass() ? "PASS" : "FAIL", s.runs, s.runs - s.failed_runs, s.failed_runs, s.failed_checks);
  t += b;
  for (const auto& n : s.notes) t += "  note: " + n + "\n";
  return t;
}

}  // namespace hil::harness::sweep
