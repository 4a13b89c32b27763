// The verbs of the hil CLI. Each verb lives in its own verb_<name>.cpp, parses its own arguments
// (CLI11) and returns the process exit code: 0 pass/ok, 1 an expectation failed, 2 bad input or setup.
#pragma once

#include <span>
#include <string_view>

namespace hil::harness {

/// argv[0] is the verb's name; the rest are its arguments.
using VerbFn = int (*)(int argc, char** argv);

struct Verb {
  std::string_view name;
  std::string_view summary;
  VerbFn run;
};

int verb_run(int argc, char** argv);
int verb_check(int argc, char** argv);
int verb_sweep(int argc, char** argv);
int verb_report(int argc, char** argv);
int verb_bench1d(int argc, char** argv);
int verb_decode(int argc, char** argv);
int verb_bus_load(int argc, char** argv);
int verb_bench(int argc, char** argv);
int verb_gcs(int argc, char** argv);
int verb_preflight(int argc, char** argv);
int verb_params(int argc, char** argv);
int verb_judge(int argc, char** argv);

/// Every verb, in the order `hil --help` lists them.
std::span<const Verb> verbs();

/// Prints "hil VERB: not built yet (...)" and returns 2: the verb exists in the CLI but its
/// implementation has not landed.
int not_built_yet(std::string_view verb, std::string_view what);

}  // namespace hil::harness
