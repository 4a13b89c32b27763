#include "hil/control/node_check.hpp"

namespace hil::control {

std::string_view problem_name(NodeProblem p) noexcept {
  switch (p) {
    case NodeProblem::kNone: return "ok";
    case NodeProblem::kNeverSeen: return "missing";
    case NodeProblem::kSilent: return "silent";
    case NodeProblem::kUnhealthy: return "unhealthy";
    case NodeProblem::kNotOperational: return "not operational";
  }
  return "?";
}

std::array<RequiredNode, kRequiredNodeCount> required_nodes(uint8_t ground_station, uint8_t imu,
                                                            uint8_t mocap, uint8_t esc_base) noexcept {
  auto esc = [&](int i) { return static_cast<uint8_t>(esc_base + i); };
  return {{{"ground_station", ground_station},
           {"imu", imu},
           {"mocap", mocap},
           {"esc0", esc(0)},
           {"esc1", esc(1)},
           {"esc2", esc(2)},
           {"esc3", esc(3)}}};
}

std::string_view health_name(uint8_t health) noexcept {
  switch (health) {
    case 0: return "OK";
    case 1: return "WARNING";
    case 2: return "ERROR";
    case 3: return "CRITICAL";
    default: return "?";
  }
}

std::string_view node_mode_name(uint8_t mode) noexcept {
  switch (mode) {
    case 0: return "OPERATIONAL";
    case 1: return "INITIALIZATION";
    case 2: return "MAINTENANCE";
    case 3: return "SOFTWARE_UPDATE";
    case 7: return "OFFLINE";
    default: return "RESERVED";
  }
}

}  // namespace hil::control
