// hil: the harness CLI. Dispatches `hil VERB ARGS...` to the verb's own parser.
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string_view>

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
  std::fprintf(stderr, "hil: unknown verb '%s'\n\n", argv[1]);
  print_usage(stderr);
  return 2;
}
