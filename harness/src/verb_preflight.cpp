#include "verbs.hpp"

namespace hil::harness {

int verb_preflight(int /*argc*/, char** /*argv*/) { return not_built_yet("preflight", "preflight is not implemented yet"); }

}  // namespace hil::harness
