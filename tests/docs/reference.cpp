// docs_reference SOURCE_DIR [--write]: the generated reference tables of docs/reference.md, from the
// code itself: every controller parameter (the parameter table, params.hpp), the failsafe reasons and
// actions (failsafe_codes.hpp), the scenario and world keys (scenario_keys.cpp, world_keys.cpp), every
// metric of the harness's registry (harness/src/metrics.hpp) and every message and service of the
// project's DSDL (bus/dsdl/, parsed by the project's DSDL parser: identifiers, signatures, sizes,
// fields). Without --write it compares the file with what it would write and exits 1 naming the first
// differing line (ctest
// docs.reference: the docs drifted from the code); with --write it rewrites the file.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include "hil/control/params.hpp"
#include "hil/dronecan/dsdl.hpp"
#include "hil/dronecan/failsafe_codes.hpp"
#include "hil/plant/world_keys.hpp"
#include "metrics.hpp"
#include "scenario_keys.hpp"

namespace {

namespace dsdl = hil::dronecan::dsdl;
namespace control = hil::control;

std::string cell(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else
      out += c;
  }
  return out;
}

std::string params_table() {
  std::string s =
      "| key | unit | default | min | max | meaning |\n"
      "|---|---|---|---|---|---|\n";
  for (const auto& p : control::param_table()) {
    const bool choice = p.kind == control::ParamKind::kChoice;
    std::string meaning(p.meaning);
    if (choice) meaning += " (one of: " + std::string(p.unit) + ")";
    s += "| `" + std::string(p.key) + "` | " + (choice ? std::string("choice") : cell(p.unit)) + " | " +
         cell(control::format_value(p, p.default_value)) + " | " + cell(control::format_value(p, p.min)) +
         " | " + cell(control::format_value(p, p.max)) + " | " + cell(meaning) + " |\n";
  }
  return s;
}

std::string failsafe_table() {
  namespace dc = hil::dronecan;
  std::string s =
      "| code | reason | action | raised when |\n"
      "|---|---|---|---|\n";
  for (const auto& r : dc::kFailsafeReasons) {
    const dc::FailsafeActionInfo* a = dc::failsafe_action_info(static_cast<unsigned>(r.action));
    s += "| " + std::to_string(static_cast<int>(r.reason)) + " | `" + std::string(r.name) + "` | `" +
         std::string(a->name) + "` | " + cell(r.condition) + " |\n";
  }
  s += "\n| code | action | what the controller does |\n|---|---|---|\n";
  for (const auto& a : dc::kFailsafeActions)
    s += "| " + std::to_string(static_cast<int>(a.action)) + " | `" + std::string(a.name) + "` | " +
         cell(a.meaning) + " |\n";
  return s;
}

// Markdown table text with <, > shown as such (not taken as HTML: "ft<i>_fz_N").
std::string text_cell(std::string_view s) {
  std::string out;
  for (char c : cell(s)) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else
      out += c;
  }
  return out;
}

// One row of a key table: key, type, unit, range, default, meaning.
std::string key_row(std::string_view key, std::string_view type, std::string_view unit,
                    const std::string& range, const std::string& def, std::string_view meaning) {
  return "| `" + std::string(key) + "` | " + std::string(type) + " | " +
         (unit.empty() ? "-" : text_cell(unit)) + " | " + text_cell(range) + " | " + text_cell(def) + " | " +
         text_cell(meaning) + " |\n";
}

constexpr const char* kKeyHeader =
    "| key | type | unit | range | default | meaning |\n"
    "|---|---|---|---|---|---|\n";

std::string scenario_keys_table() {
  namespace h = hil::harness;
  std::string s = kKeyHeader;
  for (const h::ScenarioKey& k : h::scenario_keys())
    s += key_row(k.key, k.type, k.unit, h::scenario_key_range(k), h::scenario_key_default(k), k.description);
  return s;
}

std::string world_keys_table() {
  namespace p = hil::plant;
  std::string s = kKeyHeader;
  for (const p::WorldKey& k : p::world_keys())
    s += key_row(k.key, k.type, k.unit, p::world_key_range(k), p::world_key_default(k), k.description);
  return s;
}

std::string metrics_table() {
  namespace h = hil::harness;
  std::string s =
      "| metric | unit | needs | window | reads | messages | meaning |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const h::MetricDef& m : h::metric_registry()) {
    const std::string window = m.fault_relative ? "from fault `fault`"
                               : m.windowed     ? "window_s"
                                                : "whole run";
    s += "| `" + std::string(m.name) + "` | " + cell(m.unit) + " | " + std::string(h::to_string(m.needs)) +
         " | " + window + " | " + text_cell(m.signals) + " | " +
         (m.messages.empty() ? std::string("-") : cell(m.messages)) + " | " + text_cell(m.description) +
         " |\n";
  }
  return s;
}

std::string field_text(const dsdl::Field& f) {
  std::string t;
  switch (f.category) {
    case dsdl::Category::kBool: t = "bool"; break;
    case dsdl::Category::kUint: t = "uint" + std::to_string(f.bits); break;
    case dsdl::Category::kInt: t = "int" + std::to_string(f.bits); break;
    case dsdl::Category::kFloat: t = "float" + std::to_string(f.bits); break;
    case dsdl::Category::kVoid: t = "void" + std::to_string(f.bits); break;
    case dsdl::Category::kCompound: t = f.compound; break;
  }
  if (f.truncated) t.insert(0, "truncated ");
  if (f.array != dsdl::ArrayMode::kNone)
    t.append(f.array == dsdl::ArrayMode::kStatic ? "[" : "[<=")
        .append(std::to_string(f.array_max))
        .append("]");
  if (!f.name.empty()) t.append(" ").append(f.name);
  return t;
}

std::string fields_text(const std::vector<dsdl::Field>& fields) {
  std::string s;
  for (const auto& f : fields) {
    if (f.category == dsdl::Category::kVoid) continue;  // padding
    s += (s.empty() ? "" : "<br>") + std::string("`") + field_text(f) + "`";
  }
  return s.empty() ? "(none)" : s;
}

std::string dsdl_table(const std::filesystem::path& root) {
  dsdl::Registry reg;
  reg.add_directory(root);
  std::string s =
      "| type | id | kind | signature | max bytes (classic / FD) | fields |\n"
      "|---|---|---|---|---|---|\n";
  for (const auto& name : reg.names()) {
    const dsdl::Definition& d = reg.get(name);
    char sig[32];
    std::snprintf(sig, sizeof sig, "0x%016llX",
                  static_cast<unsigned long long>(reg.data_type_signature(name)));
    std::string bytes =
        std::to_string(reg.max_bytes(name, false)) + " / " + std::to_string(reg.max_bytes(name, true));
    std::string fields = fields_text(d.request);
    if (d.service) {
      bytes = "request " + bytes + "; response " + std::to_string(reg.max_bytes(name, false, true)) + " / " +
              std::to_string(reg.max_bytes(name, true, true));
      fields = "request: " + fields + "<br>response: " + fields_text(d.response);
    }
    s += "| `" + name + "` | " + (d.default_dtid ? std::to_string(*d.default_dtid) : std::string("-")) +
         " | " + (d.service ? "service" : "message") + " | `" + sig + "` | " + bytes + " | " + fields +
         " |\n";
  }
  return s;
}

std::string document(const std::filesystem::path& src) {
  return "# Reference tables\n\n"
         "Generated from the code by `docs_reference` (tests/docs/reference.cpp); the test `docs.reference`\n"
         "fails when this file and the code differ. Regenerate with\n"
         "`build/release/tests/docs/docs_reference . --write` after changing the parameter table or a DSDL "
         "file.\n\n"
         "## Controller parameters\n\n"
         "The parameter table of `hil-controller` (`controller/include/hil/control/params.hpp`), as the "
         "parameter\n"
         "file ([controller.md](controller.md#parameters)) and `hil-controller --print-params` use it.\n\n" +
         params_table() +
         "\n## Failsafe reasons and actions\n\n"
         "The codes of `hil.interaction.State.failsafe_reason` and `failsafe_action`, the action each "
         "reason\n"
         "demands and when `hil-controller` raises it (`bus/dronecan/codes/include/hil/dronecan/"
         "failsafe_codes.hpp`,\n"
         "checked against the DSDL's constants; [faults.md](faults.md)). Codes 6 and 7 are retired, "
         "11 to 63 free;\n"
         "a scenario's `reason:` and `action:` and result.json's events use these names.\n\n" +
         failsafe_table() +
         "\n## Scenario keys\n\n"
         "The harness's own keys of a scenario file (`harness/src/scenario_keys.cpp`, the table the "
         "scenario\n"
         "loader takes its ranges, defaults and allowed keys from; [scenarios.md](scenarios.md)). An element "
         "of\n"
         "a list is written `expect[].metric`. `hil check --explain KEY` prints one entry.\n\n" +
         scenario_keys_table() +
         "\n## World keys\n\n"
         "The world keys, in a scenario or a plant world file (`plant/src/world_keys.cpp`, the table the\n"
         "world loader takes its allowed keys from and whose intervals `validate_world` enforces; the\n"
         "defaults are read from a default-constructed world). A time `X_s` may be given as `X_us`\n"
         "(integer microseconds) instead, never both.\n\n" +
         world_keys_table() +
         "\n## Metrics\n\n"
         "The built-in metrics an expectation may name (`metric:`), from the metric registry\n"
         "(`harness/src/metrics.cpp`) that `hil check`, `hil run` and `hil judge` use. *needs*: what the\n"
         "value is computed from (bus signals only: `hil judge` can judge it from a vehicle's candump log);\n"
         "*reads*: the series ([signals.md](signals.md)); *messages*: the DroneCAN messages those come "
         "from.\n\n" +
         metrics_table() +
         "\n## Messages and services of the project's DSDL\n\n"
         "Every definition under `bus/dsdl/` ([dronecan.md](dronecan.md)): its default data type ID, data "
         "type\n"
         "signature, largest payload on classic CAN (tail array optimisation) and on CAN FD, and its fields\n"
         "(padding left out).\n\n" +
         dsdl_table(src / "bus" / "dsdl");
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 2 || argc > 3 || (argc == 3 && std::string_view(argv[2]) != "--write")) {
    std::fprintf(stderr, "usage: docs_reference SOURCE_DIR [--write]\n");
    return 2;
  }
  const std::filesystem::path src = argv[1];
  const std::filesystem::path file = src / "docs" / "reference.md";
  const std::string want = document(src);
  if (argc == 3) {
    const std::filesystem::path tmp = file.string() + ".tmp";
    std::ofstream(tmp, std::ios::binary) << want;
    std::filesystem::rename(tmp, file);
    std::printf("wrote %s\n", file.c_str());
    return 0;
  }
  std::ifstream in(file, std::ios::binary);
  std::stringstream have;
  have << in.rdbuf();
  if (have.str() == want) {
    std::printf("ok: %s matches the code\n", file.c_str());
    return 0;
  }
  std::istringstream a(have.str()), b(want);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ea = !std::getline(a, la), eb = !std::getline(b, lb);
    if (ea && eb) break;
    if (ea || eb || la != lb) {
      std::fprintf(
          stderr,
          "%s:%d: differs from the code\n  file: %s\n  code: %s\nregenerate: docs_reference %s --write\n",
          file.c_str(), line, ea ? "(end of file)" : la.c_str(), eb ? "(end)" : lb.c_str(), src.c_str());
      return 1;
    }
  }
  return 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "docs_reference: %s\n", e.what());
  return 2;
}
