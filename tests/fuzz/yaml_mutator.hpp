// A structure-aware mutator for the YAML loaders' fuzz targets (scenario, world, parameters,
// faults). libFuzzer's byte mutations rarely turn a block mapping into flow style, add an anchor
// used under another key, or start a second document; these do, on top of them:
//
//   flow style    the input re-emitted by yaml-cpp with some mappings and sequences in flow style
//                 ({a: 1, b: [1, 2]}), or the whole document on one line
//   anchors       "key: value" -> "key: &aN value", a later "key2: v" -> "key2: *aN" (also "<<: *aN")
//   documents     "---" / "..." inserted, a second document appended, a byte-order mark prepended
//   lines         a line duplicated, deleted, moved, indented or outdented; a value emptied
//   numbers       a number replaced by one the loaders must refuse or read exactly (0x1p1, 1e999,
//                 .inf, -1, 18446744073709551616, 1_000, +1, -0, 1e-400, ...)
//
// Half of the calls are libFuzzer's own mutation (LLVMFuzzerMutate). Define the hook in one target
// with HIL_FUZZ_YAML_MUTATOR().
#pragma once

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);

namespace hil::fuzz {

inline std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (a <= s.size()) {
    const std::size_t b = s.find('\n', a);
    if (b == std::string::npos) {
      if (a < s.size()) out.push_back(s.substr(a));
      break;
    }
    out.push_back(s.substr(a, b - a));
    a = b + 1;
  }
  return out;
}

inline std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

inline void set_styles(YAML::Node n, std::mt19937& rng, int depth) {
  if (depth > 64) return;
  if (n.IsMap() || n.IsSequence()) {
    if (rng() % 3 == 0) n.SetStyle(YAML::EmitterStyle::Flow);
    if (n.IsMap())
      for (auto kv : n) set_styles(kv.second, rng, depth + 1);
    else
      for (auto e : n) set_styles(e, rng, depth + 1);
  }
}

// The position of the value of a "key: value" line (after ": "), or npos.
inline std::size_t value_at(const std::string& line) {
  const std::size_t c = line.find(": ");
  if (c == std::string::npos || line.find_first_not_of(" -") == c) return std::string::npos;
  return c + 2;
}

inline std::string mutate_yaml(const std::string& text, std::mt19937& rng) {
  static const char* const kNumbers[] = {"0x1p1",
                                         "0x10",
                                         "1e999",
                                         "-1e999",
                                         ".inf",
                                         "-.inf",
                                         ".nan",
                                         "nan",
                                         "inf",
                                         "-1",
                                         "18446744073709551616",
                                         "18446744073709551615",
                                         "9223372036854775808",
                                         "1_000",
                                         "+1",
                                         "-0",
                                         "1e-400",
                                         "0o17",
                                         "1.",
                                         ".5",
                                         "1e",
                                         "--1",
                                         "0b101",
                                         "1e308",
                                         "4.9e-324",
                                         "~",
                                         "null",
                                         "\"1\"",
                                         "!!str 1",
                                         "!!float 1",
                                         "[]",
                                         "{}"};
  std::vector<std::string> lines = split_lines(text);
  auto pick = [&](std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng() % n); };
  switch (rng() % 12) {
    case 0:
    case 1: {  // flow style, by yaml-cpp's emitter
      try {
        YAML::Node root = YAML::Load(text);
        set_styles(root, rng, 0);
        if (rng() % 4 == 0) root.SetStyle(YAML::EmitterStyle::Flow);
        YAML::Emitter out;
        out << root;
        if (out.good()) return std::string(out.c_str()) + "\n";
      } catch (const std::exception&) {
      }
      return text;
    }
    case 2: {  // an anchor and an alias of it under another key
      std::vector<std::size_t> with_value;
      for (std::size_t i = 0; i < lines.size(); ++i)
        if (value_at(lines[i]) != std::string::npos) with_value.push_back(i);
      if (with_value.size() < 2) return text;
      const std::size_t a = with_value[pick(with_value.size())];
      const std::size_t b = with_value[pick(with_value.size())];
      const std::string name = "a" + std::to_string(rng() % 4);
      lines[a].insert(value_at(lines[a]), "&" + name + " ");
      if (b != a) {
        const std::size_t v = value_at(lines[b]);
        lines[b] = lines[b].substr(0, v) + "*" + name;
      }
      return join_lines(lines);
    }
    case 3: {  // a merge key
      std::size_t at = pick(lines.size() + 1);
      const std::size_t indent = at < lines.size() ? lines[at].find_first_not_of(' ') : 0;
      lines.insert(
          lines.begin() + static_cast<std::ptrdiff_t>(at),
          std::string(indent == std::string::npos ? 0 : indent, ' ') + "<<: *a" + std::to_string(rng() % 4));
      return join_lines(lines);
    }
    case 4: {  // document markers
      static const char* const kMarks[] = {"---",      "...", "--- ", "--- !!map", "%YAML 1.2\n---",
                                           "---\n# c", "..."};
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(pick(lines.size() + 1)), kMarks[rng() % 7]);
      return join_lines(lines);
    }
    case 5:  // a second document
      return text + (rng() % 2 ? "---\n" : "...\n---\n") +
             (lines.empty() ? "" : lines[pick(lines.size())] + "\n");
    case 6:  // a byte-order mark
      return "\xEF\xBB\xBF" + text;
    case 7: {  // a line duplicated, deleted or moved
      if (lines.empty()) return text;
      const std::size_t a = pick(lines.size());
      const std::string l = lines[a];
      switch (rng() % 3) {
        case 0: lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(pick(lines.size() + 1)), l); break;
        case 1: lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(a)); break;
        default: {
          lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(a));
          lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(pick(lines.size() + 1)), l);
        }
      }
      return join_lines(lines);
    }
    case 8: {  // indentation
      if (lines.empty()) return text;
      std::string& l = lines[pick(lines.size())];
      if (rng() % 2 || l.rfind("  ", 0) != 0)
        l.insert(0, "  ");
      else
        l.erase(0, 2);
      return join_lines(lines);
    }
    case 9: {  // an empty value
      std::vector<std::size_t> with_value;
      for (std::size_t i = 0; i < lines.size(); ++i)
        if (value_at(lines[i]) != std::string::npos) with_value.push_back(i);
      if (with_value.empty()) return text;
      std::string& l = lines[with_value[pick(with_value.size())]];
      l.resize(value_at(l) - 1);
      return join_lines(lines);
    }
    default: {                                                // a number
      std::vector<std::pair<std::size_t, std::size_t>> nums;  // (line, column) of a digit run's start
      for (std::size_t i = 0; i < lines.size(); ++i)
        for (std::size_t c = 0; c < lines[i].size(); ++c)
          if (std::isdigit(static_cast<unsigned char>(lines[i][c])) &&
              (c == 0 || !std::isalnum(static_cast<unsigned char>(lines[i][c - 1])))) {
            nums.emplace_back(i, c);
            break;
          }
      if (nums.empty()) return text;
      const auto [i, c] = nums[pick(nums.size())];
      std::size_t e = c;
      while (e < lines[i].size() && std::string("0123456789.eE+-").find(lines[i][e]) != std::string::npos)
        ++e;
      lines[i] = lines[i].substr(0, c) + kNumbers[rng() % (sizeof kNumbers / sizeof kNumbers[0])] +
                 lines[i].substr(e);
      return join_lines(lines);
    }
  }
}

inline std::size_t custom_mutate(uint8_t* data, std::size_t size, std::size_t max_size, unsigned seed) {
  std::mt19937 rng(seed);
  if (rng() % 2 == 0) return LLVMFuzzerMutate(data, size, max_size);
  const std::string out = mutate_yaml(std::string(reinterpret_cast<const char*>(data), size), rng);
  if (out.size() > max_size || out.empty()) return LLVMFuzzerMutate(data, size, max_size);
  std::memcpy(data, out.data(), out.size());
  return out.size();
}

}  // namespace hil::fuzz

#define HIL_FUZZ_YAML_MUTATOR()                                                                           \
  extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size, unsigned seed) { \
    return hil::fuzz::custom_mutate(data, size, max_size, seed);                                          \
  }
