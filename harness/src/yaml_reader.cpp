#include "yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hil/input/input_file.hpp"
#include "hil/input/numbers.hpp"
#include "hil/input/yaml_document.hpp"
#include "hil/plant/world_keys.hpp"

namespace hil::harness {
namespace {

std::string fmt_number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string kind_of(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Scalar: return "a scalar";
    case YAML::NodeType::Sequence: return "a sequence";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Undefined: return "nothing";
  }
  return "something else";
}

[[noreturn]] void throw_at_mark(const std::string& file, const YAML::Mark& m, const std::string& path,
                                const std::string& message) {
  std::string s = where(file, m) + ": ";
  if (!path.empty()) s += path + ": ";
  throw InputError(s + message);
}

[[noreturn]] void throw_at(const std::string& file, const YAML::Node& at, const std::string& path,
                           const std::string& message) {
  throw_at_mark(file, at.IsDefined() ? at.Mark() : YAML::Mark::null_mark(), path, message);
}

// Where an error about `n` is reported: its own mark, or `context`'s when n is empty or an alias
// of a node anchored before `context` (yaml_document.hpp).
YAML::Mark mark_in(const YAML::Node& n, const YAML::Mark* context) {
  if (context == nullptr) return n.IsDefined() ? n.Mark() : YAML::Mark::null_mark();
  if (!n.IsDefined() || n.IsNull()) return *context;
  return input::element_mark(*context, n);
}

bool is_plain_scalar(const YAML::Node& n) {
  return n.IsScalar() && n.Tag() != "!";
}

}  // namespace

std::string where(const std::string& file, const YAML::Mark& m) {
  if (m.line < 0) return file;
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

std::string where(const std::string& file, const YAML::Node& node) {
  if (!node.IsDefined()) return file;
  return where(file, node.Mark());
}

YAML::Node load_yaml_text(const std::string& text, const std::string& file) {
  if (text.size() > input::kYamlFileMaxBytes)
    throw InputError(file + ": " + std::to_string(text.size()) + " bytes, more than the " +
                     std::to_string(input::kYamlFileMaxBytes >> 20) + " MiB a YAML input file may have");
  try {
    return input::load_yaml_document(text, file);
  } catch (const input::YamlDocumentError& e) {
    throw InputError(e.what());
  }
}

std::string read_input_text(const std::string& path, const std::string& what) {
  try {
    return input::read_input_file(path, input::kYamlFileMaxBytes, what);
  } catch (const input::InputFileError& e) {
    throw InputError(e.what());
  }
}

YAML::Node load_yaml_file(const std::string& path) {
  return load_yaml_text(read_input_text(path, "YAML file"), path);
}

double read_number(const YAML::Node& n, const std::string& file, const std::string& path, double lo,
                   double hi, const YAML::Mark* context) {
  const YAML::Mark at = mark_in(n, context);
  if (!is_plain_scalar(n)) throw_at_mark(file, at, path, "expected a number, got " + kind_of(n));
  const std::string& s = n.Scalar();
  double v = 0.0;
  if (const input::NumberError e = input::parse_real(s, v); e != input::NumberError::kNone)
    throw_at_mark(file, at, path,
                  e == input::NumberError::kRange ? "must be finite (got " + s + ")"
                                                  : input::number_error_text(e, s, "a number"));
  if (v < lo || v > hi)
    throw_at_mark(file, at, path,
                  "must be in [" + fmt_number(lo) + ", " + fmt_number(hi) + "] (got " + s + ")");
  return v;
}

std::vector<std::pair<YAML::Node, std::string>> read_sequence(const YAML::Node& n, const std::string& file,
                                                              const std::string& path,
                                                              const YAML::Mark* context) {
  if (!n.IsSequence())
    throw_at_mark(file, mark_in(n, context), path, "expected a sequence, got " + kind_of(n));
  std::vector<std::pair<YAML::Node, std::string>> out;
  std::size_t i = 0;
  for (const auto& e : n) out.emplace_back(e, path + "[" + std::to_string(i++) + "]");
  return out;
}

MapReader::MapReader(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
  if (!node_.IsMap()) throw_at(file_, node_, path_, "expected a mapping, got " + kind_of(node_));
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) throw_at(file_, kv.first, path_, "keys must be plain names");
  }
}

std::string MapReader::path_of(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

YAML::Node MapReader::get(std::string_view key) const {
  known_.emplace(key);
  for (const auto& kv : node_) {
    if (kv.first.Scalar() == key) {
      read_.emplace(key);
      return kv.second;
    }
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

YAML::Mark MapReader::key_mark(std::string_view key) const {
  for (const auto& kv : node_)
    if (kv.first.Scalar() == key) return kv.first.Mark();
  return node_.Mark();
}

YAML::Mark MapReader::value_mark(std::string_view key) const {
  for (const auto& kv : node_)
    if (kv.first.Scalar() == key) return input::value_mark(kv.first, kv.second);
  return node_.Mark();
}

bool MapReader::has(std::string_view key) const {
  known_.emplace(key);
  for (const auto& kv : node_)
    if (kv.first.Scalar() == key) return true;
  return false;
}

YAML::Node MapReader::node(std::string_view key) {
  return get(key);
}

MapReader MapReader::map(std::string_view key) {
  YAML::Node n = get(key);
  if (!n.IsDefined()) fail("", "missing required key '" + std::string(key) + "'");
  return MapReader(n, file_, path_of(key));
}

void MapReader::fail(std::string_view key, const std::string& message) const {
  if (key.empty()) throw_at(file_, node_, path_, message);
  (void)get(key);
  throw_at_mark(file_, value_mark(key), path_of(key), message);
}

void MapReader::fail_at(const YAML::Node& at, const std::string& path, const std::string& message) const {
  throw_at(file_, at, path, message);
}

std::string MapReader::required_string(std::string_view key) {
  YAML::Node n = get(key);
  if (!n.IsDefined()) fail("", "missing required key '" + std::string(key) + "'");
  if (!n.IsScalar()) fail(key, "expected a string, got " + kind_of(n));
  return n.Scalar();
}

std::string MapReader::optional_string(std::string_view key, std::string def) {
  return has(key) ? required_string(key) : def;
}

std::string MapReader::required_enum(std::string_view key, std::initializer_list<std::string_view> choices) {
  const std::string v = required_string(key);
  std::string list;
  for (auto c : choices) {
    if (c == v) return v;
    list += (list.empty() ? "" : ", ") + std::string(c);
  }
  fail(key, "must be one of " + list + " (got '" + v + "')");
}

std::string MapReader::optional_enum(std::string_view key, std::string def,
                                     std::initializer_list<std::string_view> choices) {
  return has(key) ? required_enum(key, choices) : def;
}

double MapReader::to_number(const YAML::Node& n, const std::string& path, double lo, double hi,
                            const YAML::Mark& context) const {
  return read_number(n, file_, path, lo, hi, &context);
}

double MapReader::required_number(std::string_view key, double lo, double hi) {
  YAML::Node n = get(key);
  if (!n.IsDefined()) fail("", "missing required key '" + std::string(key) + "'");
  return to_number(n, path_of(key), lo, hi, key_mark(key));
}

double MapReader::optional_number(std::string_view key, double def, double lo, double hi) {
  return has(key) ? required_number(key, lo, hi) : def;
}

std::optional<double> MapReader::maybe_number(std::string_view key, double lo, double hi) {
  if (!has(key)) return std::nullopt;
  return required_number(key, lo, hi);
}

int64_t MapReader::required_int(std::string_view key, int64_t lo, int64_t hi) {
  YAML::Node n = get(key);
  if (!n.IsDefined()) fail("", "missing required key '" + std::string(key) + "'");
  if (!is_plain_scalar(n)) fail(key, "expected an integer, got " + kind_of(n));
  const std::string& s = n.Scalar();
  int64_t v = 0;
  if (const input::NumberError e = input::parse_int64(s, v); e != input::NumberError::kNone)
    fail(key, e == input::NumberError::kRange
                  ? "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " + s + ")"
                  : input::number_error_text(e, s, "an integer"));
  if (v < lo || v > hi)
    fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " + s + ")");
  return v;
}

int64_t MapReader::optional_int(std::string_view key, int64_t def, int64_t lo, int64_t hi) {
  return has(key) ? required_int(key, lo, hi) : def;
}

uint64_t MapReader::optional_uint64(std::string_view key, uint64_t def) {
  if (!has(key)) return def;
  YAML::Node n = get(key);
  if (!is_plain_scalar(n)) fail(key, "expected a non-negative integer, got " + kind_of(n));
  const std::string& s = n.Scalar();
  uint64_t v = 0;
  if (const input::NumberError e = input::parse_uint64(s, v); e != input::NumberError::kNone)
    fail(key, input::number_error_text(e, s, "a non-negative integer", "0 .. 18446744073709551615"));
  return v;
}

bool MapReader::optional_bool(std::string_view key, bool def) {
  if (!has(key)) return def;
  YAML::Node n = get(key);
  if (is_plain_scalar(n)) {
    const std::string& s = n.Scalar();
    if (s == "true") return true;
    if (s == "false") return false;
  }
  fail(key, "expected true or false");
}

std::array<double, 3> MapReader::required_vec3(std::string_view key, double lo, double hi) {
  YAML::Node n = get(key);
  if (!n.IsDefined()) fail("", "missing required key '" + std::string(key) + "'");
  if (!n.IsSequence() || n.size() != 3) fail(key, "expected a list of 3 numbers [x, y, z]");
  std::array<double, 3> v{};
  for (std::size_t i = 0; i < 3; ++i)
    v[i] = to_number(n[i], path_of(key) + "[" + std::to_string(i) + "]", lo, hi, value_mark(key));
  return v;
}

std::array<double, 3> MapReader::optional_vec3(std::string_view key, std::array<double, 3> def, double lo,
                                               double hi) {
  return has(key) ? required_vec3(key, lo, hi) : def;
}

namespace {

// "unknown key" with the closest allowed key, if one is close, and the keys allowed here.
std::string unknown_key_message(std::string_view key, const std::vector<std::string_view>& allowed) {
  std::string list;
  for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
  const std::string near = plant::closest_name(key, allowed);
  // "unknown key (did you mean 'x'?; known here: ...)", as the world loader says it.
  std::string inside;
  if (!near.empty()) inside = "did you mean '" + near + "'?";
  if (!list.empty()) inside += (inside.empty() ? "" : "; ") + std::string("known here: ") + list;
  std::string m = "unknown key";
  if (!inside.empty()) m += " (" + inside + ")";
  return m;
}

}  // namespace

void MapReader::only(std::initializer_list<std::string_view> allowed) const {
  only(std::vector<std::string_view>(allowed));
}

void MapReader::only(const std::vector<std::string_view>& allowed) const {
  for (auto a : allowed) known_.emplace(a);
  for (const auto& kv : node_) {
    const std::string& k = kv.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
      throw_at(file_, kv.first, path_of(k), unknown_key_message(k, allowed));
  }
}

void MapReader::finish() const {
  std::set<std::string, std::less<>> seen;
  for (const auto& kv : node_) {
    const std::string& k = kv.first.Scalar();
    if (!seen.insert(k).second) throw_at(file_, kv.first, path_of(k), "duplicate key");
    if (read_.count(k) == 0)
      throw_at(file_, kv.first, path_of(k),
               unknown_key_message(k, std::vector<std::string_view>(known_.begin(), known_.end())));
  }
}

}  // namespace hil::harness
