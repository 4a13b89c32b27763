#include "verbs.hpp"

namespace hil::harness {

int verb_decode(int /*argc*/, char** /*argv*/) { return not_built_yet("decode", "the DroneCAN decoder is not implemented yet"); }

}  // namespace hil::harness
