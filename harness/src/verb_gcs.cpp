#include "verbs.hpp"

namespace hil::harness {

int verb_gcs(int /*argc*/, char** /*argv*/) { return not_built_yet("gcs", "the ground station is not implemented yet"); }

}  // namespace hil::harness
