#include "hil/control/params_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "hil/input/input_file.hpp"
#include "hil/input/numbers.hpp"
#include "hil/input/yaml_document.hpp"

namespace hil::control {

namespace {

std::string where(const std::string& file, int line, int col) {
  return file + ":" + std::to_string(line) + ":" + std::to_string(col);
}

bool is_prefix_of_some_key(const std::string& path) {
  const std::string p = path + ".";
  for (const auto& s : param_table())
    if (s.key.substr(0, p.size()) == p) return true;
  return false;
}

struct Loader {
  const std::string& file;
  ParamValues values;
  std::set<std::string> seen;
  std::map<std::string, std::pair<int, int>> marks;  // key → (line, column), 1-based

  [[noreturn]] void fail(const YAML::Mark& m, const std::string& key, const std::string& reason) const {
    throw ParamsError(file, m.line + 1, m.column + 1, key, reason);
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& reason) const {
    fail(n.Mark(), key, reason);
  }

  // Decimal numbers only (hil/input/numbers.hpp): no hexadecimal (0x1p1), no inf or nan.
  double parse_number(const YAML::Node& n, const YAML::Mark& at, const std::string& key) const {
    const std::string& s = n.Scalar();
    double v = 0.0;
    if (const input::NumberError e = input::parse_real(s, v); e != input::NumberError::kNone)
      fail(at, key,
           e == input::NumberError::kRange ? "'" + s + "' is out of range (not a finite number)"
                                           : "'" + s + "' is not a number (decimal numbers only)");
    return v;
  }

  void leaf(const YAML::Node& key_node, const YAML::Node& value, const std::string& key) {
    const auto id = find_param(key);
    if (!id) fail(key_node, key, "unknown key");
    const YAML::Mark at = input::value_mark(key_node, value);
    if (!value.IsScalar()) fail(at, key, "expected a scalar value");
    const ParamSpec& s = spec(*id);
    double v = 0;
    if (s.kind == ParamKind::kChoice) {
      if (const auto idx = choice_index(s, value.Scalar())) {
        v = *idx;
      } else {
        fail(at, key, "'" + value.Scalar() + "' is not one of " + std::string(s.unit));
      }
    } else if (s.kind == ParamKind::kBool && (value.Scalar() == "true" || value.Scalar() == "false")) {
      v = value.Scalar() == "true" ? 1.0 : 0.0;
    } else {
      v = parse_number(value, at, key);
    }
    const std::string why = check_value(s, v);
    if (!why.empty()) fail(at, key, why);
    values.set(*id, v);
    marks[key] = {key_node.Mark().line + 1, key_node.Mark().column + 1};
  }

  void map(const YAML::Node& node, const std::string& prefix) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      // Copies, not references: yaml-cpp's iterator yields a temporary pair.
      const YAML::Node k = it->first;
      const YAML::Node v = it->second;
      if (!k.IsScalar()) fail(k, prefix, "keys must be plain names");
      const std::string key = prefix.empty() ? k.Scalar() : prefix + "." + k.Scalar();
      if (!seen.insert(key).second) fail(k, key, "duplicate key");
      if (v.IsMap()) {
        if (!is_prefix_of_some_key(key)) fail(k, key, "unknown key");
        map(v, key);
      } else {
        leaf(k, v, key);
      }
    }
  }
};

}  // namespace

ParamsError::ParamsError(std::string file, int line, int column, std::string key, const std::string& reason)
    : std::runtime_error(where(file, line, column) + ": " + (key.empty() ? "" : "key '" + key + "': ") +
                         reason),
      file_(std::move(file)),
      line_(line),
      column_(column),
      key_(std::move(key)) {}

ParamValues load_params_text(std::string_view text, const std::string& name) {
  YAML::Node root;
  if (text.size() > input::kYamlFileMaxBytes)
    throw ParamsError(name, 1, 1, "", "more than the 1 MiB a parameter file may have");
  try {
    root = input::load_yaml_document(std::string(text), name);
  } catch (const input::YamlDocumentError& e) {
    throw ParamsError(name, e.line(), e.column(), "", e.message());
  }
  Loader l{name, ParamValues{}, {}, {}};
  if (root.IsNull()) return l.values;
  if (!root.IsMap()) l.fail(root, "", "the top level must be a map of parameter groups");
  l.map(root, "");
  try {
    (void)make_config(l.values);
  } catch (const std::invalid_argument& e) {
    // A cross-parameter rule: point at the first key it names that the file sets.
    const std::string msg = e.what();
    for (size_t a = msg.find('\''); a != std::string::npos; a = msg.find('\'', a + 1)) {
      const size_t b = msg.find('\'', a + 1);
      if (b == std::string::npos) break;
      const auto it = l.marks.find(msg.substr(a + 1, b - a - 1));
      if (it != l.marks.end()) throw ParamsError(name, it->second.first, it->second.second, it->first, msg);
      a = b;
    }
    throw ParamsError(name, 1, 1, "", msg);
  }
  return l.values;
}

std::string params_yaml_text(const ParamValues& values, std::string_view comment) {
  // Nest "a.b.c" keys into maps, in table order.
  YAML::Node root(YAML::NodeType::Map);
  for (const ParamSpec& s : param_table()) {
    std::string_view key = s.key;
    std::vector<std::string> parts;
    for (std::size_t p; (p = key.find('.')) != std::string_view::npos; key.remove_prefix(p + 1))
      parts.emplace_back(key.substr(0, p));
    parts.emplace_back(key);
    std::vector<YAML::Node> chain{root};
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      YAML::Node next = chain.back()[parts[i]];
      if (!next.IsMap()) next = YAML::Node(YAML::NodeType::Map);
      chain.back()[parts[i]] = next;
      chain.push_back(chain.back()[parts[i]]);
    }
    const double v = values.get(s.id);
    if (s.kind == ParamKind::kReal) {
      std::ostringstream o;
      o.precision(17);
      o << v;
      chain.back()[parts.back()] = o.str();
    } else {
      chain.back()[parts.back()] = format_value(s, v);
    }
  }
  YAML::Emitter out;
  out << root;
  return "# " + std::string(comment) + "\n" + out.c_str() + "\n";
}

ParamValues load_params_file(const std::string& path) {
  std::string text;
  try {
    text = input::read_input_file(path, input::kYamlFileMaxBytes, "parameter file");
  } catch (const input::InputFileError& e) {
    const std::string what = e.what();
    throw ParamsError(path, 0, 0, "", what.rfind(path + ": ", 0) == 0 ? what.substr(path.size() + 2) : what);
  }
  return load_params_text(text, path);
}

}  // namespace hil::control
