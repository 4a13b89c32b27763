#include "hil/control/impedance.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hil::control {

ImpedanceAxis::ImpedanceAxis(const ImpedanceAxisParams& p, ImpedanceDamping damping, const char* prefix)
    : p_(p), damping_(damping) {
  if (!(std::isfinite(p.kp_N_m) && p.kp_N_m >= 0.0))
    throw std::invalid_argument(std::string(prefix) + "kp_N_m must be finite and >= 0");
  if (!(std::isfinite(p.kd_Ns_m) && p.kd_Ns_m >= 0.0))
    throw std::invalid_argument(std::string(prefix) + "kd_Ns_m must be finite and >= 0");
  if (damping != ImpedanceDamping::kAbsolute && damping != ImpedanceDamping::kRelative)
    throw std::invalid_argument(std::string(prefix) + "damping must be absolute or relative");
}

PositionImpedance::PositionImpedance(const std::array<ImpedanceAxisParams, 3>& axes, ImpedanceDamping damping)
    : ax_{ImpedanceAxis(axes[0], damping, "imp.x."), ImpedanceAxis(axes[1], damping, "imp.y."),
          ImpedanceAxis(axes[2], damping, "imp.z.")} {}

}  // namespace hil::control
