#include "sweep/metadata.hpp"

#include <filesystem>
#include <fstream>

#include "hil/input/input_file.hpp"
#include "hil/json/json.hpp"
#include "yaml_reader.hpp"

namespace hil::harness::sweep {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSweepFormat = "hil-sweep 1";
constexpr const char* kRunFormat = "hil-sweep-run 1";

using json::Json;

Json load_json(const std::string& path, std::string_view what) {
  std::string text;
  try {
    text = input::read_input_file(path, input::kReportFileMaxBytes, what);
  } catch (const input::InputFileError& e) {
    throw InputError(e.what());
  }
  try {
    return json::parse(text, path);
  } catch (const json::JsonError& e) {
    throw InputError(e.what());
  }
}

std::string str(const Json& n, const char* key, const std::string& path) {
  const auto it = n.is_object() ? n.find(key) : n.end();
  if (it == n.end() || !it->is_string()) throw InputError(path + ": " + key + ": missing or not a string");
  return it->get<std::string>();
}

template <class T>
T integer(const Json& n, const char* key, const std::string& path) {
  const auto it = n.find(key);
  if (it == n.end() || !it->is_number_integer())
    throw InputError(path + ": " + key + ": missing or not an integer");
  try {
    const auto v = it->get<T>();
    if (Json(v) != *it) throw std::out_of_range("");
    return v;
  } catch (const std::exception&) {
    throw InputError(path + ": " + key + ": " + it->dump() + " is out of range");
  }
}

// A list; a missing one is empty.
const Json& array(const Json& n, const char* key, const std::string& path) {
  static const Json empty = Json::array();
  const auto it = n.find(key);
  if (it == n.end()) return empty;
  if (!it->is_array()) throw InputError(path + ": " + key + ": not a list");
  return *it;
}

// A JSON value as the YAML node the sweep file's readers take (the checks are read back with the
// sweep file's own parser).
YAML::Node yaml_of(const Json& j) {
  if (j.is_object()) {
    YAML::Node n(YAML::NodeType::Map);
    for (auto it = j.begin(); it != j.end(); ++it) n[it.key()] = yaml_of(it.value());
    return n;
  }
  if (j.is_array()) {
    YAML::Node n(YAML::NodeType::Sequence);
    for (const Json& v : j) n.push_back(yaml_of(v));
    return n;
  }
  if (j.is_string()) return YAML::Node(j.get<std::string>());
  if (j.is_null()) return YAML::Node(YAML::NodeType::Null);
  return YAML::Node(j.dump());  // a number or a boolean: its JSON text is its YAML text
}

}  // namespace

std::string sweep_json(const SweepSpec& spec, const Expansion& ex) {
  Json j = Json::object();
  j["format"] = kSweepFormat;
  j["sweep"] = spec.name;
  j["description"] = spec.description;
  j["base"] = spec.base;
  j["fingerprint"] = ex.fingerprint;
  j["combine"] = spec.combine == Combine::kGrid ? "grid" : "zip";
  Json& params = j["parameters"] = Json::array();
  for (const ParamSpec* p : spec.parameters())
    params.push_back(Json::object({{"label", p->label}, {"key", p->key.text}}));
  j["runs"] = ex.runs.size();
  j["checks"] = checks_json(spec.checks);
  j["plot"] = Json::object({{"axis", spec.plot.axis}, {"force", spec.plot.force}});
  Json& ids = j["run_ids"] = Json::array();
  for (const auto& r : ex.runs) ids.push_back(r.id);
  return json::text(j);
}

std::string run_json(const SweepSpec& spec, const Expansion& ex, const SweepRun& run,
                     std::optional<int> exit) {
  Json j = Json::object();
  j["format"] = kRunFormat;
  j["sweep"] = spec.name;
  j["fingerprint"] = ex.fingerprint;
  j["index"] = run.index;
  j["id"] = run.id;
  j["seed"] = run.seed;
  j["repeat_index"] = run.repeat_index;
  Json& params = j["parameters"] = Json::array();
  for (const auto& v : run.values)
    params.push_back(Json::object(
        {{"label", v.param->label}, {"key", v.param->key.text}, {"value", value_text(v.value())}}));
  j["hil_run_exit"] = exit ? Json(*exit) : Json();
  return json::text(j);
}

SweepInfo read_sweep_json(const std::string& path) {
  const Json n = load_json(path, "sweep.json");
  if (!n.is_object() || str(n, "format", path) != kSweepFormat)
    throw InputError(path + ": not a sweep.json of this version (format " + std::string(kSweepFormat) + ")");
  SweepInfo s;
  s.path = path;
  s.name = str(n, "sweep", path);
  s.fingerprint = str(n, "fingerprint", path);
  std::vector<std::string> labels;
  for (const Json& p : array(n, "parameters", path)) {
    s.parameters.emplace_back(str(p, "label", path), str(p, "key", path));
    labels.push_back(s.parameters.back().first);
  }
  for (const Json& id : array(n, "run_ids", path)) {
    if (!id.is_string()) throw InputError(path + ": run_ids: " + id.dump() + " is not a string");
    s.run_ids.push_back(id.get<std::string>());
  }
  s.checks = parse_checks(yaml_of(array(n, "checks", path)), path, "checks", labels);
  const auto plot = n.find("plot");
  if (plot == n.end() || !plot->is_object()) throw InputError(path + ": plot: missing or not an object");
  s.plot.axis = str(*plot, "axis", path);
  s.plot.force = str(*plot, "force", path);
  return s;
}

RunInfo read_run_json(const std::string& path) {
  const Json n = load_json(path, "sweep_run.json");
  if (!n.is_object() || str(n, "format", path) != kRunFormat)
    throw InputError(path + ": not a sweep_run.json of this version (format " + std::string(kRunFormat) +
                     ")");
  RunInfo r;
  r.sweep = str(n, "sweep", path);
  r.fingerprint = str(n, "fingerprint", path);
  r.id = str(n, "id", path);
  r.index = integer<std::size_t>(n, "index", path);
  r.seed = integer<uint64_t>(n, "seed", path);
  for (const Json& p : array(n, "parameters", path))
    r.values.emplace_back(str(p, "label", path), str(p, "value", path));
  if (const auto e = n.find("hil_run_exit"); e != n.end() && !e->is_null())
    r.exit = integer<int>(n, "hil_run_exit", path);
  return r;
}

}  // namespace hil::harness::sweep
