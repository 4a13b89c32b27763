#include "verbs.hpp"

namespace hil::harness {

int verb_bench1d(int /*argc*/, char** /*argv*/) { return not_built_yet("bench1d", "the 1-D benchmark is not implemented yet"); }

}  // namespace hil::harness
