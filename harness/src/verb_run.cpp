#include "verbs.hpp"

namespace hil::harness {

int verb_run(int /*argc*/, char** /*argv*/) { return not_built_yet("run", "the harness is not implemented yet"); }

}  // namespace hil::harness
