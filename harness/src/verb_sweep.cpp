#include "verbs.hpp"

namespace hil::harness {

int verb_sweep(int /*argc*/, char** /*argv*/) { return not_built_yet("sweep", "sweeps are not implemented yet"); }

}  // namespace hil::harness
