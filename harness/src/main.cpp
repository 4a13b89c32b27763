// hil: the harness CLI. Dispatches `hil VERB ARGS...` to the verb's own parser. Messages go through
// spdlog in the format of all three binaries (hil/cli/log.hpp), named after the verb ("hil run: ...").
#include <spdlog/spdlog.h>

#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <string_view>
#include <vector>

#include "hil/cli/conventions.hpp"
#include "hil/cli/log.hpp"
#include "verbs.hpp"

namespace {

void print_usage(std::FILE* out) {
  std::fprintf(out, "usage: hil VERB [ARGS...]\n       hil --version\n\nverbs:\n");
  for (const auto& v : hil::harness::verbs())
    std::fprintf(out, "  %-10.*s %.*s\n", static_cast<int>(v.name.size()), v.name.data(),
                 static_cast<int>(v.summary.size()), v.summary.data());
  std::fprintf(out,
               "\n`hil VERB --help` describes a verb. Every verb takes --version, -q (errors only) and -v "
               "(debug messages).\nExit codes: 0 pass, 1 an expectation failed, 2 bad usage, input or "
               "setup.\n");
}

}  // namespace

int main(int argc, char** argv) {
  hil::cli::setup_logging("hil");
  if (argc < 2) {
    print_usage(stderr);
    return hil::cli::kExitUsage;
  }
  const std::string_view verb = argv[1];
  if (verb == "-h" || verb == "--help" || verb == "help") {
    print_usage(stdout);
    return hil::cli::kExitOk;
  }
  if (verb == "--version") {
    std::printf("%s\n", hil::cli::version_text("hil").c_str());
    return hil::cli::kExitOk;
  }
  for (const auto& v : hil::harness::verbs()) {
    if (v.name != verb) continue;
    hil::cli::setup_logging("hil " + std::string(verb));
    try {
      return v.run(argc - 1, argv + 1);
    } catch (const std::bad_alloc&) {
      // Every input has a size limit (docs/bad-input.md); this is a backstop, never an abort.
      spdlog::error("out of memory");
      return hil::cli::kExitUsage;
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return hil::cli::kExitUsage;
    }
  }
  std::vector<std::string> names;
  for (const auto& v : hil::harness::verbs()) names.emplace_back(v.name);
  if (const std::string best = hil::cli::nearest(verb, names); !best.empty())
    spdlog::error("unknown verb '{}'; did you mean '{}'?", verb, best);
  else
    spdlog::error("unknown verb '{}'", verb);
  std::fputc('\n', stderr);
  print_usage(stderr);
  return hil::cli::kExitUsage;
}
