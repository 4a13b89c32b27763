// errno as text, for the messages of construction errors.
#pragma once

#include <string>

namespace hil::bus {

/// "No such device (ENODEV)"-style text for an errno value.
std::string errno_text(int err);

}  // namespace hil::bus
