// hil params: a running hil-controller's parameters over the bus, for people at the bench, with the
// standard services (uavcan.protocol.param.GetSet, ExecuteOpcode, RestartNode) through a
// ControllerLink (default node 126).
//
//   hil params --bus BUS --node ID [--client-node N] [--timeout S] [--fd] list
//   hil params ... get NAME
//   hil params ... set NAME VALUE
//   hil params ... save | erase | restart
//
// Exit 0 done; 1 the controller refused (a set left the value as it was, an unknown name, SAVE or ERASE
// not ok, a restart refused or not seen) or did not answer; 2 bad arguments or a bus that cannot be
// opened.
#include <spdlog/spdlog.h>
#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "external.hpp"
#include "hil/cli/conventions.hpp"
#include "hil/control/params.hpp"
#include "hil/input/cli_numbers.hpp"
#include "vehicle/controller_link.hpp"
#include "verbs.hpp"

namespace hil::harness {
namespace {

namespace dc = hil::dronecan;

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

std::string numeric_text(const dc::ParamNumericValue& v) {
  switch (v.tag) {
    case dc::ParamNumericValue::Tag::kEmpty: return "-";
    case dc::ParamNumericValue::Tag::kInteger: return std::to_string(v.integer_value);
    case dc::ParamNumericValue::Tag::kReal: return value_text(dc::ParamValue::real(v.real_value));
  }
  return "?";
}

const char* kind_text(const dc::ParamValue& v) {
  switch (v.tag) {
    case dc::ParamValue::Tag::kEmpty: return "empty";
    case dc::ParamValue::Tag::kInteger: return "integer";
    case dc::ParamValue::Tag::kReal: return "real";
    case dc::ParamValue::Tag::kBoolean: return "boolean";
    case dc::ParamValue::Tag::kString: return "string";
  }
  return "?";
}

// VALUE as the kind the controller reported for the parameter.
std::optional<dc::ParamValue> parse_value(const std::string& text, const dc::ParamValue& like) {
  const char* b = text.data();
  const char* e = b + text.size();
  switch (like.tag) {
    case dc::ParamValue::Tag::kReal: {
      float f = 0;
      const auto r = std::from_chars(b, e, f);
      if (text.empty() || r.ec != std::errc() || r.ptr != e || !std::isfinite(f)) return std::nullopt;
      return dc::ParamValue::real(f);
    }
    case dc::ParamValue::Tag::kInteger: {
      int64_t i = 0;
      const auto r = std::from_chars(b, e, i);
      if (text.empty() || r.ec != std::errc() || r.ptr != e) return std::nullopt;
      return dc::ParamValue::integer(i);
    }
    case dc::ParamValue::Tag::kBoolean:
      if (text == "true" || text == "1") return dc::ParamValue::boolean(true);
      if (text == "false" || text == "0") return dc::ParamValue::boolean(false);
      return std::nullopt;
    case dc::ParamValue::Tag::kString:
      if (text.size() > dc::ParamValue::kMaxString) return std::nullopt;
      return dc::ParamValue::string(text);
    case dc::ParamValue::Tag::kEmpty: return std::nullopt;
  }
  return std::nullopt;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// The link to the controller and how to say it did not answer.
struct ParamsSession {
  LinkOptions lo;
  std::unique_ptr<ControllerLink> link;
  std::string who;  ///< "node N on BUS"
  double timeout_s = 0.5;
  int silent(const char* what) const {
    spdlog::error("no answer from {} to {} within {:.2f} s (3 tries)", who.c_str(), what, timeout_s);
    return 1;
  }
};

int params_list(ParamsSession& p) {
  std::printf("%-28s %14s %14s %14s %14s  %s\n", "name", "value", "default", "min", "max", "kind");
  const int64_t t0 = monotonic_us();
  uint16_t i = 0;
  for (;; ++i) {
    const auto r = p.link->get_index(i);
    if (!r) return p.silent("GetSet (list)");
    if (r->name_len == 0) break;  // past the end: the standard's empty answer
    const auto id = control::find_param(r->name_view());
    const bool in_flight = id && control::spec(*id).safe_in_flight;
    std::printf("%-28.*s %14s %14s %14s %14s  %s%s\n", static_cast<int>(r->name_len), r->name.data(),
                value_text(r->value).c_str(), value_text(r->default_value).c_str(),
                numeric_text(r->min_value).c_str(), numeric_text(r->max_value).c_str(), kind_text(r->value),
                in_flight ? ", safe in flight" : "");
  }
  std::printf("%u parameters of %s in %.1f ms; GetSet round trip median %.0f us\n", i, p.who.c_str(),
              static_cast<double>(monotonic_us() - t0) / 1000.0, median(p.link->round_trips_us()));
  return 0;
}

// get NAME, set NAME VALUE.
int params_get_set(ParamsSession& p, const std::vector<std::string>& words) {
  const std::string& cmd = words[0];
  const std::string& name = words[1];
  const auto r = p.link->get(name);
  if (!r) return p.silent("GetSet");
  if (r->name_len == 0) {
    spdlog::error("{} has no parameter '{}'", p.who.c_str(), name.c_str());
    return 1;
  }
  if (cmd == "get") {
    std::printf("%s = %s (default %s, min %s, max %s, %s)\n", name.c_str(), value_text(r->value).c_str(),
                value_text(r->default_value).c_str(), numeric_text(r->min_value).c_str(),
                numeric_text(r->max_value).c_str(), kind_text(r->value));
    return 0;
  }
  const auto v = parse_value(words[2], r->value);
  if (!v) {
    spdlog::error("'{}' is not a {} value for {}", words[2].c_str(), kind_text(r->value), name.c_str());
    return 2;
  }
  const auto s = p.link->set(name, *v);
  if (!s) return p.silent("GetSet (set)");
  if (!(s->value == *v)) {
    std::printf("refused: %s stays %s (asked %s; see the controller's log for why)\n", name.c_str(),
                value_text(s->value).c_str(), value_text(*v).c_str());
    return 1;
  }
  std::printf("%s = %s (was %s; in force now, not saved until 'save')\n", name.c_str(),
              value_text(s->value).c_str(), value_text(r->value).c_str());
  return 0;
}

// save, erase.
int params_opcode(ParamsSession& p, const std::string& cmd) {
  const auto r = p.link->execute(cmd == "save" ? dc::ExecuteOpcodeRequest::kOpcodeSave
                                               : dc::ExecuteOpcodeRequest::kOpcodeErase);
  if (!r) return p.silent("ExecuteOpcode");
  std::printf("%s %s%s\n", cmd.c_str(), r->ok ? "done" : "FAILED",
              r->ok ? (cmd == "save" ? ": the parameters in force are in the controller's file"
                                     : ": every parameter at its default, in force and in the file")
                    : " (see the controller's log)");
  return r->ok ? 0 : 1;
}

// restart: one try (a second request would restart the new process), then its NodeStatus.
int params_restart(ParamsSession& p) {
  if (!p.link->wait_for_server(3'000'000)) {
    spdlog::error("no NodeStatus from {} within 3 s", p.who.c_str());
    return 1;
  }
  const uint32_t before = p.link->liveness().last.uptime_sec;
  LinkOptions once = p.lo;
  once.attempts = 1;
  p.link.reset();
  p.link = std::make_unique<ControllerLink>(once);
  (void)p.link->wait_for_server(3'000'000);
  const auto r = p.link->restart(dc::RestartNodeRequest::kMagicNumber);
  if (!r) return p.silent("RestartNode");
  if (!r->ok) {
    std::printf("restart refused (in flight?; see the controller's log)\n");
    return 1;
  }
  // Back = its uptime went back; or, when it was 0 already, any NodeStatus after the answer.
  const int64_t end = monotonic_us() + 10'000'000;
  bool back = false;
  while (monotonic_us() < end && !back)
    back = p.link->wait_for_server(end - monotonic_us()) && (p.link->liveness().went_back || before == 0);
  if (!back) {
    std::printf("restart accepted, but %s did not come back within 10 s (uptime was %u s)\n", p.who.c_str(),
                before);
    return 1;
  }
  std::printf("restarted: %s is back (uptime %u s -> %u s)\n", p.who.c_str(), before,
              p.link->liveness().last.uptime_sec);
  return 0;
}

}  // namespace

int verb_params(int argc, char** argv) {
  CLI::App app{
      "A running hil-controller's parameters over the bus (standard GetSet, ExecuteOpcode, RestartNode)",
      "hil params"};
  LinkOptions lo;
  lo.client = 126;
  int node = 10, client = 126;
  double timeout_s = 0.5;
  std::vector<std::string> words;
  app.add_option("--bus", lo.bus, "bus URI: simbus:NAME, vcan0, can0, socketcan:IF")->required();
  app.add_option("--node", node, "the controller's node ID")->check(CLI::Range(1, 127));
  app.add_option("--client-node", client, "this tool's node ID (126 and 127 are for tools)")
      ->check(CLI::Range(1, 127));
  app.add_option("--timeout", timeout_s, "seconds to wait for each answer (3 tries)")
      ->check(CLI::Range(0.01, 60.0));
  app.add_flag("--fd", lo.fd, "CAN FD frames");
  app.add_option("COMMAND", words, "list | get NAME | set NAME VALUE | save | erase | restart")->required();
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil params");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }
  lo.server = static_cast<uint8_t>(node);
  lo.client = static_cast<uint8_t>(client);
  lo.timeout_us = std::llround(timeout_s * 1e6);
  const std::string& cmd = words[0];
  const std::size_t want_args = cmd == "get" ? 2 : cmd == "set" ? 3 : 1;
  if ((cmd != "list" && cmd != "get" && cmd != "set" && cmd != "save" && cmd != "erase" &&
       cmd != "restart") ||
      words.size() != want_args) {
    spdlog::error("expected list, get NAME, set NAME VALUE, save, erase or restart (got '{}'{})", cmd.c_str(),
                  words.size() != want_args ? " with a wrong number of arguments" : "");
    return 2;
  }
  ParamsSession p;
  p.lo = lo;
  p.timeout_s = timeout_s;
  try {
    p.link = std::make_unique<ControllerLink>(lo);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  p.who = "node " + std::to_string(node) + " on " + lo.bus;
  if (cmd == "list") return params_list(p);
  if (cmd == "get" || cmd == "set") return params_get_set(p, words);
  if (cmd == "save" || cmd == "erase") return params_opcode(p, cmd);
  return params_restart(p);
}

}  // namespace hil::harness
