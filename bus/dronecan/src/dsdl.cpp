#include "hil/dronecan/dsdl.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <fstream>
#include <sstream>

#include "hil/dronecan/crc.hpp"

namespace hil::dronecan::dsdl {

namespace {

[[noreturn]] void fail(std::string_view source, int line, const std::string& what) {
  throw DsdlError(std::string(source) + ":" + std::to_string(line) + ": " + what);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    const std::size_t b = i;
    while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

bool parse_uint(std::string_view s, unsigned& out) {
  if (s.empty() || s.size() > 9) return false;
  unsigned v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<unsigned>(c - '0');
  }
  out = v;
  return true;
}

bool is_identifier(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

bool is_type_name(std::string_view s) {
  if (s.empty()) return false;
  std::size_t b = 0;
  while (b <= s.size()) {
    const std::size_t e = std::min(s.find('.', b), s.size());
    if (!is_identifier(s.substr(b, e - b))) return false;
    b = e + 1;
  }
  return true;
}

// Fills the type part of f from a token without the array suffix. Returns false if unknown shape.
void parse_type(std::string_view tok, Field& f, std::string_view ns, std::string_view source, int line) {
  auto with_bits = [&](std::string_view prefix, Category c, unsigned lo, unsigned hi) {
    if (tok.substr(0, prefix.size()) != prefix) return false;
    unsigned bits = 0;
    if (!parse_uint(tok.substr(prefix.size()), bits)) return false;
    if (bits < lo || bits > hi) fail(source, line, "bit length of '" + std::string(tok) + "' out of range");
    f.category = c;
    f.bits = bits;
    return true;
  };
  if (tok == "bool") {
    f.category = Category::kBool;
    f.bits = 1;
    return;
  }
  if (with_bits("uint", Category::kUint, 2, 64) || with_bits("int", Category::kInt, 2, 64) ||
      with_bits("void", Category::kVoid, 1, 64))
    return;
  if (with_bits("float", Category::kFloat, 16, 64)) {
    if (f.bits != 16 && f.bits != 32 && f.bits != 64) fail(source, line, "float must be float16/32/64");
    return;
  }
  if (!is_type_name(tok)) fail(source, line, "bad type name '" + std::string(tok) + "'");
  f.category = Category::kCompound;
  f.compound =
      tok.find('.') == std::string_view::npos ? std::string(ns) + "." + std::string(tok) : std::string(tok);
}

std::string prim_name(const Field& f) {
  switch (f.category) {
    case Category::kBool: return "bool";
    case Category::kUint: return "uint" + std::to_string(f.bits);
    case Category::kInt: return "int" + std::to_string(f.bits);
    case Category::kFloat: return "float" + std::to_string(f.bits);
    case Category::kVoid: return "void" + std::to_string(f.bits);
    case Category::kCompound: return f.compound;
  }
  return "?";
}

std::size_t bit_length(std::size_t v) {
  return static_cast<std::size_t>(std::bit_width(v));
}

}  // namespace

Definition parse(std::string_view text, std::string_view full_name, std::optional<uint16_t> default_dtid,
                 std::string_view source) {
  Definition def;
  def.full_name = std::string(full_name);
  def.default_dtid = default_dtid;
  def.source = std::string(source);
  if (!is_type_name(full_name) || full_name.find('.') == std::string_view::npos)
    fail(source, 0, "bad full type name '" + std::string(full_name) + "'");
  const std::string_view ns = full_name.substr(0, full_name.rfind('.'));
  bool in_response = false;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    if (line == "---") {
      if (def.service) fail(source, line_no, "second '---'");
      def.service = true;
      in_response = true;
      continue;
    }
    if (line == "@union") {
      (in_response ? def.response_union : def.request_union) = true;
      continue;
    }
    const auto tokens = split_ws(line);
    if (tokens[0] == "OVERRIDE_SIGNATURE") {
      if (tokens.size() != 2) fail(source, line_no, "OVERRIDE_SIGNATURE needs one value");
      def.override_signature = std::stoull(std::string(tokens[1]), nullptr, 0);
      continue;
    }
    if (line[0] == '@') fail(source, line_no, "unsupported directive '" + std::string(tokens[0]) + "'");
    std::size_t t = 0;
    Field f;
    bool has_cast = false;
    if (tokens[0] == "saturated" || tokens[0] == "truncated") {
      f.truncated = tokens[0] == "truncated";
      has_cast = true;
      ++t;
    }
    if (t >= tokens.size()) fail(source, line_no, "missing type");
    std::string_view type_tok = tokens[t++];
    if (const std::size_t br = type_tok.find('['); br != std::string_view::npos) {
      if (type_tok.back() != ']')
        fail(source, line_no, "bad array declaration '" + std::string(type_tok) + "'");
      std::string_view spec = type_tok.substr(br + 1, type_tok.size() - br - 2);
      type_tok = type_tok.substr(0, br);
      unsigned n = 0;
      if (spec.substr(0, 2) == "<=") {
        f.array = ArrayMode::kDynamic;
        if (!parse_uint(spec.substr(2), n) || n == 0) fail(source, line_no, "bad array size");
      } else if (spec.substr(0, 1) == "<") {
        f.array = ArrayMode::kDynamic;
        if (!parse_uint(spec.substr(1), n) || n < 2) fail(source, line_no, "bad array size");
        n -= 1;
      } else {
        f.array = ArrayMode::kStatic;
        if (!parse_uint(spec, n) || n == 0) fail(source, line_no, "bad array size");
      }
      f.array_max = n;
    }
    parse_type(type_tok, f, ns, source, line_no);
    // A constant has an '=' outside the array brackets ("uint8 X = 1"; "T[<=N] x" is a field).
    bool is_constant = false;
    for (std::size_t i = 0, depth = 0; i < line.size(); ++i) {
      if (line[i] == '[') ++depth;
      if (line[i] == ']' && depth > 0) --depth;
      if (line[i] == '=' && depth == 0) is_constant = true;
    }
    if (is_constant) {
      // "[cast] type NAME = value": parsed for shape, dropped from the signature.
      if (f.category == Category::kCompound || f.category == Category::kVoid || f.array != ArrayMode::kNone)
        fail(source, line_no, "constants must be of a primitive non-array type");
      continue;
    }
    if (has_cast && (f.category == Category::kCompound || f.category == Category::kVoid))
      fail(source, line_no, "cast mode on a non-primitive type");
    if (f.category == Category::kVoid) {
      if (t != tokens.size()) fail(source, line_no, "void fields have no name");
      if (f.array != ArrayMode::kNone) fail(source, line_no, "void arrays are not allowed");
    } else {
      if (t + 1 != tokens.size() || !is_identifier(tokens[t]))
        fail(source, line_no, "expected one field name after the type");
      f.name = std::string(tokens[t]);
    }
    (in_response ? def.response : def.request).push_back(std::move(f));
  }
  return def;
}

std::string normalized_text(const Definition& def) {
  auto field_line = [](const Field& f) {
    std::string s;
    if (f.category == Category::kVoid) return prim_name(f);
    if (f.category != Category::kCompound) s = std::string(f.truncated ? "truncated " : "saturated ");
    s += prim_name(f);
    if (f.array != ArrayMode::kNone) {
      s.append(f.array == ArrayMode::kStatic ? "[" : "[<=");
      s.append(std::to_string(f.array_max));
      s.push_back(']');
    }
    s.push_back(' ');
    s.append(f.name);
    return s;
  };
  std::vector<std::string> lines{def.full_name};
  if (def.request_union) lines.emplace_back("@union");
  for (const auto& f : def.request) lines.push_back(field_line(f));
  if (def.service) {
    lines.emplace_back("---");
    if (def.response_union) lines.emplace_back("@union");
    for (const auto& f : def.response) lines.push_back(field_line(f));
  }
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i) out += '\n';
    out += lines[i];
  }
  return out;
}

std::pair<std::string, std::optional<uint16_t>> name_from_path(const std::filesystem::path& rel) {
  std::string ns;
  for (auto it = rel.begin(); it != rel.end(); ++it) {
    if (std::next(it) == rel.end()) break;
    if (!ns.empty()) ns += '.';
    ns += it->string();
  }
  std::string stem = rel.filename().string();
  const std::string ext = ".uavcan";
  if (stem.size() <= ext.size() || stem.substr(stem.size() - ext.size()) != ext)
    throw DsdlError(rel.string() + ": not a .uavcan file");
  stem.resize(stem.size() - ext.size());
  std::optional<uint16_t> dtid;
  if (const std::size_t dot = stem.find('.'); dot != std::string::npos) {
    unsigned v = 0;
    if (!parse_uint(stem.substr(0, dot), v) || v > 65535)
      throw DsdlError(rel.string() + ": bad data type ID in the file name");
    dtid = static_cast<uint16_t>(v);
    stem = stem.substr(dot + 1);
  }
  if (ns.empty()) throw DsdlError(rel.string() + ": a type must be inside a namespace folder");
  return {ns + "." + stem, dtid};
}

void Registry::add(Definition def) {
  const std::string name = def.full_name;
  if (defs_.count(name)) throw DsdlError(def.source + ": type " + name + " defined twice");
  defs_.emplace(name, std::move(def));
}

std::string Registry::add_text(std::string_view text, std::string_view full_name,
                               std::optional<uint16_t> dtid) {
  add(parse(text, full_name, dtid, full_name));
  return std::string(full_name);
}

void Registry::add_directory(const std::filesystem::path& root) {
  std::error_code ec;
  if (!std::filesystem::is_directory(root, ec)) throw DsdlError(root.string() + ": not a directory");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().extension() == ".uavcan") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& p : files) {
    const auto rel = std::filesystem::relative(p, root);
    auto [name, dtid] = name_from_path(rel);
    std::ifstream in(p, std::ios::binary);
    if (!in) throw DsdlError(p.string() + ": cannot read");
    std::stringstream ss;
    ss << in.rdbuf();
    add(parse(ss.str(), name, dtid, p.string()));
  }
}

const Definition& Registry::get(std::string_view full_name) const {
  const auto it = defs_.find(full_name);
  if (it == defs_.end()) throw DsdlError("unknown DSDL type " + std::string(full_name));
  return it->second;
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : defs_) out.push_back(k);
  return out;
}

uint64_t Registry::dsdl_signature(std::string_view full_name) const {
  const Definition& d = get(full_name);
  if (d.override_signature) return *d.override_signature;
  Crc64We c;
  c.add(normalized_text(d));
  return c.value();
}

uint64_t Registry::data_type_signature(std::string_view full_name) const {
  const Definition& d = get(full_name);
  uint64_t sig = dsdl_signature(full_name);
  auto extend = [&](const std::vector<Field>& fields) {
    for (const auto& f : fields)
      if (f.category == Category::kCompound) sig = extend_signature(sig, data_type_signature(f.compound));
  };
  extend(d.request);
  extend(d.response);
  return sig;
}

std::size_t Registry::compound_min_bits(std::string_view name) const {
  const Definition& d = get(name);
  if (d.request_union) {
    std::size_t m = SIZE_MAX;
    for (const auto& f : d.request) m = std::min(m, type_min_bits(f));
    return (d.request.empty() ? 0 : m) + bit_length(std::max<std::size_t>(d.request.size() - 1, 1));
  }
  std::size_t sum = 0;
  for (const auto& f : d.request) sum += type_min_bits(f);
  return sum;
}

// Minimum bits of a field (for the TAO element rule and unions).
std::size_t Registry::type_min_bits(const Field& f) const {
  const std::size_t elem = f.category == Category::kCompound ? compound_min_bits(f.compound) : f.bits;
  switch (f.array) {
    case ArrayMode::kNone: return elem;
    case ArrayMode::kStatic: return elem * f.array_max;
    case ArrayMode::kDynamic: return bit_length(f.array_max);
  }
  return elem;
}

std::size_t Registry::field_max_bits(const Field& f, bool tao) const {
  auto elem_max = [&](bool elem_tao) -> std::size_t {
    if (f.category != Category::kCompound) return f.bits;
    const Definition& d = get(f.compound);
    return fields_max_bits(d.request, d.request_union, elem_tao);
  };
  switch (f.array) {
    case ArrayMode::kNone: return elem_max(tao);
    case ArrayMode::kStatic: return f.array_max * elem_max(false);
    case ArrayMode::kDynamic: {
      Field element = f;
      element.array = ArrayMode::kNone;
      const bool prefix_omitted = tao && type_min_bits(element) >= 8;
      return (prefix_omitted ? 0 : bit_length(f.array_max)) + f.array_max * elem_max(false);
    }
  }
  return 0;
}

std::size_t Registry::fields_max_bits(const std::vector<Field>& fields, bool is_union, bool tao_last) const {
  if (is_union) {
    std::size_t m = 0;
    for (const auto& f : fields) m = std::max(m, field_max_bits(f, false));
    return m + bit_length(std::max<std::size_t>(fields.size() - 1, 1));
  }
  std::size_t sum = 0;
  for (std::size_t i = 0; i < fields.size(); ++i)
    sum += field_max_bits(fields[i], tao_last && i + 1 == fields.size());
  return sum;
}

std::size_t Registry::max_bits(std::string_view full_name, bool fd, bool response) const {
  const Definition& d = get(full_name);
  if (response && !d.service) throw DsdlError(std::string(full_name) + " is not a service");
  return response ? fields_max_bits(d.response, d.response_union, !fd)
                  : fields_max_bits(d.request, d.request_union, !fd);
}

}  // namespace hil::dronecan::dsdl
