#include "verbs.hpp"

namespace hil::harness {

int verb_check(int /*argc*/, char** /*argv*/) { return not_built_yet("check", "the scenario loader is not implemented yet"); }

}  // namespace hil::harness
