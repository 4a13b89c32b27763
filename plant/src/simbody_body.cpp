// Built as C++17: Simbody 3.7's headers do not compile as C++20.
#include "simbody_body.hpp"

#include <Simbody.h>

namespace hil::plant::detail {

struct SimbodyFreeBody::Impl {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::MobilizedBody::Free body;
  SimTK::MobilizedBodyIndex index;
  SimTK::State state;

  Impl(double mass, const Eigen::Vector3d& inertia) {
    const SimTK::Body::Rigid rigid(
        SimTK::MassProperties(mass, SimTK::Vec3(0.0), SimTK::Inertia(inertia.x(), inertia.y(), inertia.z())));
    body = SimTK::MobilizedBody::Free(matter.Ground(), SimTK::Transform(), rigid, SimTK::Transform());
    index = body.getMobilizedBodyIndex();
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
  // Forward dynamics of the one body, which is the root of its tree: kinematics to Stage::Velocity,
  // then Simbody's articulated-body inertia P of the body (for a lone body its spatial inertia about
  // the body origin, in Ground) and its total centrifugal force C (the gyroscopic w x Jw term and
  // the mobilizer's velocity terms); A_GB = P^-1 (F_applied - C), a fixed-size 6x6 solve. For this
  // system that is exactly what realize(Stage::Acceleration) computes (equal to the last bit,
  // measured over 1000 random states), without the two nu-sized heap temporaries of its general
  // tree operator (SimbodyMatterSubsystemRep::calcTreeForwardDynamicsOperator): no allocation
  // after the first call (tests/plant/test_no_alloc).
  m.system.realize(m.state, SimTK::Stage::Velocity);
  m.matter.realizeArticulatedBodyInertias(m.state);
  const SimTK::SpatialMat P = m.matter.getArticulatedBodyInertia(m.state, m.index).toSpatialMat();
  const SimTK::SpatialVec& C = m.matter.getTotalCentrifugalForces(m.state, m.index);
  SimTK::Mat66 P66;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) P66(3 * r + i, 3 * c + j) = P(r, c)(i, j);
  SimTK::Vec6 rhs;
  for (int i = 0; i < 3; ++i) {
    rhs[i] = applied.torque_W[i] - C[0][i];
    rhs[3 + i] = applied.force_W[i] - C[1][i];
  }
  const SimTK::Vec6 udot = P66.invert() * rhs;
  RigidBodyAccel out;
  for (int i = 0; i < 3; ++i) {
    out.alpha_W[i] = udot[i];
    out.a_W[i] = udot[3 + i];
  }
  return out;
}

}  // namespace hil::plant::detail
