#include "sweep/yaml_tree.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace hil::harness::sweep {
namespace {

bool key_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

[[noreturn]] void bad(const std::string& why) {
  throw std::invalid_argument(why);
}

/// One step of a read-only walk; undefined node when the step cannot be followed.
YAML::Node step_const(const YAML::Node& n, const PathStep& s) {
  switch (s.kind) {
    case PathStep::Kind::kKey:
      if (!n.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
      return n[s.key];
    case PathStep::Kind::kIndex:
      if (!n.IsSequence() || s.index >= n.size()) return YAML::Node(YAML::NodeType::Undefined);
      return n[s.index];
    case PathStep::Kind::kSelect: {
      if (!n.IsSequence()) return YAML::Node(YAML::NodeType::Undefined);
      YAML::Node found(YAML::NodeType::Undefined);
      int matches = 0;
      for (const auto& e : n) {
        if (!e.IsMap()) continue;
        const YAML::Node f = e[s.key];
        if (!f.IsDefined() || !f.IsScalar()) continue;  // a missing key is an invalid node: ask first
        double a = 0, b = 0;
        const bool same =
            f.Scalar() == s.value || (parse_double(f.Scalar(), a) && parse_double(s.value, b) && a == b);
        if (same) {
          ++matches;
          found.reset(e);
        }
      }
      return matches == 1 ? found : YAML::Node(YAML::NodeType::Undefined);
    }
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

const char* kind_name(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "empty";
    case YAML::NodeType::Scalar: return "a scalar";
    case YAML::NodeType::Sequence: return "a sequence";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Undefined: return "absent";
  }
  return "?";
}

void emit_node(YAML::Emitter& e, const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null: e << YAML::Null; return;
    case YAML::NodeType::Scalar:
      if (n.Tag() == "!")
        e << YAML::DoubleQuoted << n.Scalar();
      else
        e << n.Scalar();
      return;
    case YAML::NodeType::Sequence:
      if (n.Style() == YAML::EmitterStyle::Flow) e << YAML::Flow;
      e << YAML::BeginSeq;
      for (const auto& x : n) emit_node(e, x);
      e << YAML::EndSeq;
      return;
    case YAML::NodeType::Map:
      if (n.Style() == YAML::EmitterStyle::Flow) e << YAML::Flow;
      e << YAML::BeginMap;
      for (const auto& kv : n) {
        e << YAML::Key;
        emit_node(e, kv.first);
        e << YAML::Value;
        emit_node(e, kv.second);
      }
      e << YAML::EndMap;
      return;
  }
}

}  // namespace

std::string PathStep::text() const {
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a known false positive) on "[" + string.
  std::string s;
  switch (kind) {
    case Kind::kKey: return key;
    case Kind::kIndex: s.append(1, '[').append(std::to_string(index)).append(1, ']'); return s;
    case Kind::kSelect: s.append(1, '[').append(key).append(1, '=').append(value).append(1, ']'); return s;
  }
  return s;
}

std::string KeyPath::prefix(std::size_t n) const {
  std::string s;
  for (std::size_t i = 0; i < n && i < steps.size(); ++i) {
    if (i > 0 && steps[i].kind == PathStep::Kind::kKey) s += ".";
    s += steps[i].text();
  }
  return s;
}

KeyPath parse_key_path(std::string_view t) {
  KeyPath p;
  p.text = std::string(t);
  if (t.empty()) bad("empty key path");
  std::size_t i = 0;
  auto read_key = [&](const char* after) {
    const std::size_t b = i;
    while (i < t.size() && key_char(t[i])) ++i;
    if (i == b) {
      if (i < t.size()) bad(std::string("unexpected '") + t[i] + "' " + after + " (keys are [A-Za-z0-9_-])");
      bad(std::string("a key is missing ") + after);
    }
    return std::string(t.substr(b, i - b));
  };
  p.steps.push_back({PathStep::Kind::kKey, read_key("at the start"), 0, ""});
  while (i < t.size()) {
    if (t[i] == '.') {
      ++i;
      p.steps.push_back({PathStep::Kind::kKey, read_key("after '.'"), 0, ""});
    } else if (t[i] == '[') {
      const auto close = t.find(']', i);
      if (close == std::string_view::npos) bad("'[' without ']'");
      const std::string_view inner = t.substr(i + 1, close - i - 1);
      if (inner.empty()) bad("empty [] (use [index] or [field=value])");
      const auto eq = inner.find('=');
      if (eq == std::string_view::npos) {
        std::size_t idx = 0;
        const auto r = std::from_chars(inner.data(), inner.data() + inner.size(), idx);
        if (r.ec != std::errc() || r.ptr != inner.data() + inner.size())
          bad("[" + std::string(inner) + "]: an index is a non-negative integer (or use [field=value])");
        p.steps.push_back({PathStep::Kind::kIndex, "", idx, ""});
      } else {
        const std::string field(inner.substr(0, eq));
        const std::string value(inner.substr(eq + 1));
        if (field.empty() || value.empty()) bad("[" + std::string(inner) + "]: a selector is [field=value]");
        for (char c : field)
          if (!key_char(c))
            bad("[" + std::string(inner) + "]: the field of a selector is a key ([A-Za-z0-9_-])");
        p.steps.push_back({PathStep::Kind::kSelect, field, 0, value});
      }
      i = close + 1;
    } else {
      bad(std::string("unexpected '") + t[i] + "' (separate keys with '.', index with [i])");
    }
  }
  return p;
}

bool overlaps(const KeyPath& a, const KeyPath& b) {
  const std::size_t n = std::min(a.steps.size(), b.steps.size());
  for (std::size_t i = 0; i < n; ++i) {
    const PathStep& x = a.steps[i];
    const PathStep& y = b.steps[i];
    if (x.kind != y.kind || x.key != y.key || x.index != y.index || x.value != y.value) return false;
  }
  return true;
}

YAML::Node find_node(const YAML::Node& root, const KeyPath& path) {
  YAML::Node cur = root;
  for (const auto& s : path.steps) {
    YAML::Node next = step_const(cur, s);
    if (!next.IsDefined()) return next;
    cur.reset(next);
  }
  return cur;
}

std::pair<YAML::Node, std::size_t> deepest_existing(const YAML::Node& root, const KeyPath& path) {
  YAML::Node cur = root;
  std::size_t k = 0;
  for (const auto& s : path.steps) {
    YAML::Node next = step_const(cur, s);
    if (!next.IsDefined()) break;
    cur.reset(next);
    ++k;
  }
  return {cur, k};
}

void set_node(YAML::Node& root, const KeyPath& path, const YAML::Node& value) {
  YAML::Node cur = root;
  for (std::size_t i = 0; i < path.steps.size(); ++i) {
    const PathStep& s = path.steps[i];
    const bool last = i + 1 == path.steps.size();
    const std::string here = path.prefix(i);  // the node we are in
    const std::string at = path.prefix(i + 1);
    if (s.kind == PathStep::Kind::kKey) {
      if (cur.IsNull()) cur = YAML::Node(YAML::NodeType::Map);  // "key:" with nothing below
      if (!cur.IsMap())
        bad(at + ": " + (here.empty() ? std::string("the scenario") : here) + " is " + kind_name(cur) +
            ", not a mapping" + (cur.IsSequence() ? " (select an entry: " + here + "[i])" : ""));
      const YAML::Node& ccur = cur;
      const YAML::Node existing = ccur[s.key];
      if (last) {
        cur[s.key] = YAML::Clone(value);
        return;
      }
      if (!existing.IsDefined()) {
        if (path.steps[i + 1].kind != PathStep::Kind::kKey)
          bad(at + ": the base scenario has no " + at + " to index into");
        cur[s.key] = YAML::Node(YAML::NodeType::Map);
      }
      YAML::Node next = cur[s.key];
      cur.reset(next);
      continue;
    }
    if (!cur.IsSequence()) bad(at + ": " + here + " is " + kind_name(cur) + ", not a sequence");
    std::size_t idx = 0;
    if (s.kind == PathStep::Kind::kIndex) {
      if (s.index >= cur.size())
        bad(at + ": " + here + " has " + std::to_string(cur.size()) + " entr" +
            (cur.size() == 1 ? "y" : "ies") + " in the base scenario");
      idx = s.index;
    } else {
      int matches = 0;
      for (std::size_t k = 0; k < cur.size(); ++k) {
        const YAML::Node& ccur = cur;
        const YAML::Node e = ccur[k];
        if (!e.IsMap()) continue;
        const YAML::Node f = e[s.key];
        double a = 0, b = 0;
        if (f.IsDefined() && f.IsScalar() &&
            (f.Scalar() == s.value || (parse_double(f.Scalar(), a) && parse_double(s.value, b) && a == b))) {
          ++matches;
          idx = k;
        }
      }
      if (matches != 1)
        bad(at + ": " + std::to_string(matches) + " entries of " + here + " have " + s.key + " = " + s.value +
            " (a selector must match exactly one)");
    }
    if (last) {
      cur[idx] = YAML::Clone(value);
      return;
    }
    YAML::Node next = cur[idx];
    cur.reset(next);
  }
}

std::string emit_yaml(const YAML::Node& root) {
  YAML::Emitter e;
  e.SetIndent(2);
  emit_node(e, root);
  std::string s = e.c_str();
  if (s.empty() || s.back() != '\n') s += "\n";
  return s;
}

std::string value_text(const YAML::Node& v) {
  switch (v.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Scalar: return v.Tag() == "!" ? "\"" + v.Scalar() + "\"" : v.Scalar();
    case YAML::NodeType::Sequence: {
      std::string s = "[";
      bool first = true;
      for (const auto& x : v) {
        s += (first ? "" : ", ") + value_text(x);
        first = false;
      }
      return s + "]";
    }
    case YAML::NodeType::Map: {
      std::string s = "{";
      bool first = true;
      for (const auto& kv : v) {
        s += (first ? "" : ", ") + value_text(kv.first) + ": " + value_text(kv.second);
        first = false;
      }
      return s + "}";
    }
  }
  return "";
}

bool parse_double(std::string_view s, double& out) {
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (*b == '+') ++b;
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(out);
}

bool scalar_number(const YAML::Node& v, double& out) {
  return v.IsScalar() && v.Tag() != "!" && parse_double(v.Scalar(), out);
}

std::string shortest(double v) {
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

double round_significant(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return std::strtod(b, nullptr);
}

}  // namespace hil::harness::sweep
