#include "sweep/metadata.hpp"

#include <filesystem>
#include <fstream>

#include "hil/input/input_file.hpp"
#include "json_writer.hpp"
#include "yaml_reader.hpp"

namespace hil::harness::sweep {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSweepFormat = "hil-sweep 1";
constexpr const char* kRunFormat = "hil-sweep-run 1";

std::string q(std::string_view s) {
  return std::string(1, '"').append(JsonWriter::escape(s)).append(1, '"');
}

YAML::Node load_json(const std::string& path) {
  std::string text;
  try {
    text = input::read_input_file(path, input::kReportFileMaxBytes, "JSON report");
  } catch (const input::InputFileError& e) {
    throw InputError(e.what());
  }
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": not readable as JSON: " + e.what());
  }
}

std::string str(const YAML::Node& n, const char* key, const std::string& path) {
  const YAML::Node v = n[key];
  if (!v.IsDefined() || !v.IsScalar()) throw InputError(path + ": " + key + ": missing or not a string");
  return v.Scalar();
}

}  // namespace

std::string sweep_json(const SweepSpec& spec, const Expansion& ex) {
  std::string s = "{\n";
  s += "  \"format\": " + q(kSweepFormat) + ",\n";
  s += "  \"sweep\": " + q(spec.name) + ",\n";
  s += "  \"description\": " + q(spec.description) + ",\n";
  s += "  \"base\": " + q(spec.base) + ",\n";
  s += "  \"fingerprint\": " + q(ex.fingerprint) + ",\n";
  s += "  \"combine\": " + q(spec.combine == Combine::kGrid ? "grid" : "zip") + ",\n";
  s += "  \"parameters\": [";
  bool first = true;
  for (const ParamSpec* p : spec.parameters()) {
    s += std::string(first ? "" : ",") + "\n    {\"label\": " + q(p->label) + ", \"key\": " + q(p->key.text) +
         "}";
    first = false;
  }
  s += first ? "],\n" : "\n  ],\n";
  s += "  \"runs\": " + std::to_string(ex.runs.size()) + ",\n";
  s += "  \"checks\": " + checks_json(spec.checks, 2) + ",\n";
  s += "  \"plot\": {\"axis\": " + q(spec.plot.axis) + ", \"force\": " + q(spec.plot.force) + "},\n";
  s += "  \"run_ids\": [";
  first = true;
  for (const auto& r : ex.runs) {
    s += std::string(first ? "" : ",") + "\n    " + q(r.id);
    first = false;
  }
  s += first ? "]\n" : "\n  ]\n";
  return s + "}\n";
}

std::string run_json(const SweepSpec& spec, const Expansion& ex, const SweepRun& run,
                     std::optional<int> exit) {
  std::string s = "{\n";
  s += "  \"format\": " + q(kRunFormat) + ",\n";
  s += "  \"sweep\": " + q(spec.name) + ",\n";
  s += "  \"fingerprint\": " + q(ex.fingerprint) + ",\n";
  s += "  \"index\": " + std::to_string(run.index) + ",\n";
  s += "  \"id\": " + q(run.id) + ",\n";
  s += "  \"seed\": " + std::to_string(run.seed) + ",\n";
  s += "  \"repeat_index\": " + std::to_string(run.repeat_index) + ",\n";
  s += "  \"parameters\": [";
  bool first = true;
  for (const auto& v : run.values) {
    s += std::string(first ? "" : ",") + "\n    {\"label\": " + q(v.param->label) +
         ", \"key\": " + q(v.param->key.text) + ", \"value\": " + q(value_text(v.value())) + "}";
    first = false;
  }
  s += first ? "],\n" : "\n  ],\n";
  s += "  \"hil_run_exit\": " + (exit ? std::to_string(*exit) : std::string("null")) + "\n";
  return s + "}\n";
}

SweepInfo read_sweep_json(const std::string& path) {
  const YAML::Node n = load_json(path);
  if (!n.IsMap() || str(n, "format", path) != kSweepFormat)
    throw InputError(path + ": not a sweep.json of this version (format " + std::string(kSweepFormat) + ")");
  SweepInfo s;
  s.path = path;
  s.name = str(n, "sweep", path);
  s.fingerprint = str(n, "fingerprint", path);
  std::vector<std::string> labels;
  for (const auto& p : n["parameters"]) {
    s.parameters.emplace_back(str(p, "label", path), str(p, "key", path));
    labels.push_back(s.parameters.back().first);
  }
  for (const auto& id : n["run_ids"]) s.run_ids.push_back(id.Scalar());
  s.checks = parse_checks(n["checks"], path, "checks", labels);
  s.plot.axis = str(n["plot"], "axis", path);
  s.plot.force = str(n["plot"], "force", path);
  return s;
}

RunInfo read_run_json(const std::string& path) {
  const YAML::Node n = load_json(path);
  if (!n.IsMap() || str(n, "format", path) != kRunFormat)
    throw InputError(path + ": not a sweep_run.json of this version (format " + std::string(kRunFormat) +
                     ")");
  RunInfo r;
  r.sweep = str(n, "sweep", path);
  r.fingerprint = str(n, "fingerprint", path);
  r.id = str(n, "id", path);
  try {
    r.index = n["index"].as<std::size_t>();
    r.seed = n["seed"].as<uint64_t>();
    for (const auto& p : n["parameters"]) r.values.emplace_back(str(p, "label", path), str(p, "value", path));
    if (n["hil_run_exit"] && !n["hil_run_exit"].IsNull()) r.exit = n["hil_run_exit"].as<int>();
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": " + e.what());
  }
  return r;
}

}  // namespace hil::harness::sweep
