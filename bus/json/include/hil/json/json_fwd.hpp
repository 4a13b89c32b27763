// The project's JSON type, declared for headers (the whole library: hil/json/json.hpp).
#pragma once

#include <nlohmann/json_fwd.hpp>

namespace hil::json {

using Json = nlohmann::ordered_json;  ///< keys kept in the order they are set

}  // namespace hil::json
