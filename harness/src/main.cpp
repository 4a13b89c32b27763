// hil: the harness CLI. Dispatches `hil VERB ARGS...` to the verb's own parser.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string_view>
#include <vector>

#include "verbs.hpp"

namespace {

void print_usage(std::FILE* out) {
  std::fprintf(out, "usage: hil VERB [ARGS...]\n\nverbs:\n");
  for (const auto& v : hil::harness::verbs())
    std::fprintf(out, "  %-10.*s %.*s\n", static_cast<int>(v.name.size()), v.name.data(),
                 static_cast<int>(v.summary.size()), v.summary.data());
  std::fprintf(out,
               "\n`hil VERB --help` describes a verb. Exit codes: 0 pass, 1 an expectation failed, "
               "2 bad input or setup.\n");
}

// Levenshtein distance (insertions, deletions, substitutions), for "did you mean".
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(stderr);
    return 2;
  }
  const std::string_view verb = argv[1];
  if (verb == "-h" || verb == "--help" || verb == "help") {
    print_usage(stdout);
    return 0;
  }
  for (const auto& v : hil::harness::verbs()) {
    if (v.name != verb) continue;
    try {
      return v.run(argc - 1, argv + 1);
    } catch (const std::bad_alloc&) {
      // Every input has a size limit (docs/bad-input.md); this is a backstop, never an abort.
      std::fprintf(stderr, "hil %s: out of memory\n", argv[1]);
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "hil %s: %s\n", argv[1], e.what());
      return 2;
    }
  }
  // The nearest verb within two edits (or one the typed word starts), if any.
  std::string_view best;
  std::size_t best_d = 3;
  for (const auto& v : hil::harness::verbs()) {
    const std::size_t d = edit_distance(verb, v.name);
    if (d < best_d || (best.empty() && verb.size() >= 3 && v.name.rfind(verb, 0) == 0)) {
      best = v.name;
      best_d = std::min(d, best_d);
    }
  }
  if (!best.empty())
    std::fprintf(stderr, "hil: unknown verb '%s'; did you mean '%.*s'?\n\n", argv[1],
                 static_cast<int>(best.size()), best.data());
  else
    std::fprintf(stderr, "hil: unknown verb '%s'\n\n", argv[1]);
  print_usage(stderr);
  return 2;
}
