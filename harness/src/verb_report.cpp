#include "verbs.hpp"

namespace hil::harness {

int verb_report(int /*argc*/, char** /*argv*/) { return not_built_yet("report", "reports are not implemented yet"); }

}  // namespace hil::harness
