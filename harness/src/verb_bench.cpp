#include "verbs.hpp"

namespace hil::harness {

int verb_bench(int /*argc*/, char** /*argv*/) { return not_built_yet("bench", "the stack benchmark is not implemented yet"); }

}  // namespace hil::harness
