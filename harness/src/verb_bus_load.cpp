#include "verbs.hpp"

namespace hil::harness {

int verb_bus_load(int /*argc*/, char** /*argv*/) { return not_built_yet("bus-load", "the bus-load model is not implemented yet"); }

}  // namespace hil::harness
