// Built as C++17: Simbody 3.7's headers do not compile as C++20.
#include "simbody_body.hpp"

#include <Simbody.h>

namespace hil::plant::detail {
namespace {

// The one force element of the model: it adds the wrench the plant computed analytically (rotors,
// drag, gravity, Hunt–Crossley contact, pushes) to the airframe. Computing it outside Simbody from the
// same q, u is cheaper than Simbody's general contact machinery and keeps Simbody out of the rest of
// the plant.
class AppliedWrench : public SimTK::Force::Custom::Implementation {
 public:
  explicit AppliedWrench(SimTK::MobilizedBodyIndex body) : body_(body) {}
  void set(const Wrench& w) {
    wrench_ = SimTK::SpatialVec(SimTK::Vec3(w.torque_W.x(), w.torque_W.y(), w.torque_W.z()),
                                SimTK::Vec3(w.force_W.x(), w.force_W.y(), w.force_W.z()));
  }
  void calcForce(const SimTK::State&, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const override {
    body_forces[body_] += wrench_;
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }

 private:
  SimTK::MobilizedBodyIndex body_;
  SimTK::SpatialVec wrench_{SimTK::Vec3(0.0), SimTK::Vec3(0.0)};
};

}  // namespace

struct SimbodyFreeBody::Impl {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Free body;
  AppliedWrench* wrench = nullptr;  // owned by the Force::Custom handle's system
  SimTK::State state;

  Impl(double mass, const Eigen::Vector3d& inertia) {
    const SimTK::Body::Rigid rigid(
        SimTK::MassProperties(mass, SimTK::Vec3(0.0), SimTK::Inertia(inertia.x(), inertia.y(), inertia.z())));
    body = SimTK::MobilizedBody::Free(matter.Ground(), SimTK::Transform(), rigid, SimTK::Transform());
    wrench = new AppliedWrench(body.getMobilizedBodyIndex());
    SimTK::Force::Custom(forces, wrench);  // the subsystem takes ownership
    state = system.realizeTopology();
    system.realizeModel(state);
  }
};

SimbodyFreeBody::SimbodyFreeBody(double mass_kg, const Eigen::Vector3d& inertia_diag_kg_m2)
    : impl_(std::make_unique<Impl>(mass_kg, inertia_diag_kg_m2)) {}

SimbodyFreeBody::~SimbodyFreeBody() = default;

RigidBodyAccel SimbodyFreeBody::accelerations(const RigidBodyState& x, const Wrench& applied) {
  Impl& m = *impl_;
  // Free mobilizer: q = (q0, q1, q2, q3, px, py, pz) with the quaternion scalar first;
  // u = (w_x, w_y, w_z, v_x, v_y, v_z) in Ground.
  SimTK::Vector& q = m.state.updQ();
  q[0] = x.q_WB.w();
  q[1] = x.q_WB.x();
  q[2] = x.q_WB.y();
  q[3] = x.q_WB.z();
  q[4] = x.p_WB_W.x();
  q[5] = x.p_WB_W.y();
  q[6] = x.p_WB_W.z();
  SimTK::Vector& u = m.state.updU();
  for (int i = 0; i < 3; ++i) {
    u[i] = x.w_WB_W[i];
    u[3 + i] = x.v_WB_W[i];
  }
  m.wrench->set(applied);
  m.system.realize(m.state, SimTK::Stage::Acceleration);
  const SimTK::Vector& udot = m.state.getUDot();
  RigidBodyAccel out;
  for (int i = 0; i < 3; ++i) {
    out.alpha_W[i] = udot[i];
    out.a_W[i] = udot[3 + i];
  }
  return out;
}

}  // namespace hil::plant::detail
