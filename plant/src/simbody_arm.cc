#include "cdi/plant/simbody_arm.h"

#include <Simbody.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cdi/model/arm_dynamics.h"
#include "simbody_integration.h"

namespace cdi::plant {

using model::ArmModel;
using model::CoriolisMatrix;
using model::GravityTorque;
using model::JointFlexibility;
using model::JointFrictionTorque;
using model::JointMatrix;
using model::JointVector;
using model::LinkParameters;
using model::PlanarJacobian;
namespace {

using SimTK::MobilizedBody;
using SimTK::Vec3;

Vec3 ToVec3(const Eigen::Vector2d& v) { return Vec3(v.x(), v.y(), 0.0); }
Vec3 ToVec3(const Eigen::Vector3d& v) { return Vec3(v.x(), v.y(), v.z()); }

// Forces that depend on the state: joint and motor friction, the elastic
// transmission, and the scenario's prescribed point forces.
class ArmForces : public SimTK::Force::Custom::Implementation {
 public:
  ArmForces(const ArmModel& arm, const std::vector<MobilizedBody>& links, const std::vector<MobilizedBody>& rotors,
            const std::vector<ForceSpec>& forces)
      : arm_(arm), links_(links), rotors_(rotors), forces_(forces) {}

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces, SimTK::Vector_<Vec3>&,
                 SimTK::Vector& mobility_forces) const override {
    const double vs = arm_.coulomb_smoothing_velocity;
    for (std::size_t i = 0; i < links_.size(); ++i) {
      const LinkParameters& p = arm_.links[i];
      const double qd = links_[i].getOneU(s, 0);
      links_[i].applyOneMobilityForce(s, 0, -(p.viscous_friction * qd + p.coulomb_friction * std::tanh(qd / vs)),
                                      mobility_forces);
      if (arm_.flexible) {
        const JointFlexibility& f = arm_.flexibility[i];
        const double q = links_[i].getOneQ(s, 0);
        const double th = rotors_[i].getOneQ(s, 0);
        const double thd = rotors_[i].getOneU(s, 0);
        const double transmission = f.stiffness * (th - q) + f.damping * (thd - qd);
        links_[i].applyOneMobilityForce(s, 0, transmission, mobility_forces);
        rotors_[i].applyOneMobilityForce(
            s, 0, -transmission - (f.motor_viscous_friction * thd + f.motor_coulomb_friction * std::tanh(thd / vs)),
            mobility_forces);
      }
    }
    ApplyPrescribedForces(s, body_forces);
  }

  // Adds the scenario's forces at time s.getTime() into body_forces.
  void ApplyPrescribedForces(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces) const {
    for (const ForceSpec& f : forces_) {
      const double a = f.Magnitude(s.getTime());
      if (a == 0.0) continue;
      const MobilizedBody& body = links_[static_cast<std::size_t>(f.link)];
      Vec3 force = ToVec3(Eigen::Vector3d(a * f.vector));
      if (f.body_fixed_direction) force = body.getBodyRotation(s) * force;
      body.applyForceToBodyPoint(s, ToVec3(f.point), force, body_forces);
    }
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override {
    double e = 0.0;
    if (!arm_.flexible) return e;
    for (std::size_t i = 0; i < links_.size(); ++i) {
      const double dq = rotors_[i].getOneQ(s, 0) - links_[i].getOneQ(s, 0);
      e += 0.5 * arm_.flexibility[i].stiffness * dq * dq;
    }
    return e;
  }

 private:
  const ArmModel& arm_;
  const std::vector<MobilizedBody>& links_;
  const std::vector<MobilizedBody>& rotors_;
  const std::vector<ForceSpec>& forces_;
};

SimTK::Inertia CentralInertia(double izz) {
  // Planar lamina: only I_zz matters for rotation about z; I_xx + I_yy = I_zz
  // keeps the 3-D inertia physically valid.
  return SimTK::Inertia(Vec3(0.5 * izz, 0.5 * izz, izz));
}

}  // namespace

struct SimbodyArmPlant::Impl {
  ArmModel arm;
  PlantOptions options;
  std::vector<ForceSpec> forces;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem force_subsystem{system};
  std::unique_ptr<SimTK::Force::Gravity> gravity;
  std::unique_ptr<SimTK::Force::DiscreteForces> motor;
  ArmForces* arm_forces = nullptr;  // owned by the Force::Custom handle
  std::vector<MobilizedBody> links;
  std::vector<MobilizedBody> rotors;
  std::vector<MobilizedBody> driven;  // where the motor torque acts
  std::unique_ptr<SimTK::Integrator> integrator;
  std::vector<double> breakpoints;  // profile switch times, sorted
  // Scratch for ground truth, sized once so the control loop does not allocate.
  mutable SimTK::Vector_<SimTK::SpatialVec> scratch_body_forces;
  mutable SimTK::Vector scratch_mobility_forces;

  std::unique_ptr<SimTK::ContactTrackerSubsystem> tracker;
  std::unique_ptr<SimTK::CompliantContactSubsystem> contact;
  bool has_obstacle = false;
  ObstacleSpec obstacle;
  // appear_time > 0: the wall sits on a slider along its inward normal,
  // locked 1 km away until appear_time, then locked in place.
  std::unique_ptr<MobilizedBody> wall;
  bool wall_in_place = true;
  static constexpr double kWallAway = 1e3;  // [m]

  Impl(const ArmModel& a, std::vector<ForceSpec> f, const PlantOptions& o, const Scenario* sc)
      : arm(a), options(o), forces(std::move(f)) {
    if (sc != nullptr && sc->has_obstacle) {
      has_obstacle = true;
      obstacle = sc->obstacle;
      tracker = std::make_unique<SimTK::ContactTrackerSubsystem>(system);
      contact = std::make_unique<SimTK::CompliantContactSubsystem>(system, *tracker);
    }
    const int n = arm.num_joints();
    gravity = std::make_unique<SimTK::Force::Gravity>(force_subsystem, matter, ToVec3(arm.gravity));
    MobilizedBody parent = matter.Ground();
    double parent_length = 0.0;
    for (int i = 0; i < n; ++i) {
      const LinkParameters& p = arm.links[static_cast<std::size_t>(i)];
      const Vec3 com = ToVec3(p.com);
      SimTK::Body::Rigid body(
          SimTK::MassProperties(p.mass, com, CentralInertia(p.inertia_com).shiftFromMassCenter(com, p.mass)));
      if (has_obstacle && obstacle.link == i) {
        const SimTK::ContactMaterial material(obstacle.stiffness, obstacle.dissipation, 0.0, 0.0, 0.0);
        body.addContactSurface(SimTK::Transform(ToVec3(obstacle.sphere_center)),
                               SimTK::ContactSurface(SimTK::ContactGeometry::Sphere(obstacle.sphere_radius), material));
      }
      MobilizedBody::Pin link(parent, SimTK::Transform(Vec3(parent_length, 0, 0)), body, SimTK::Transform());
      links.push_back(link);
      parent = link;
      parent_length = p.length;
    }
    if (arm.flexible) {
      for (int i = 0; i < n; ++i) {
        const double b = arm.flexibility[static_cast<std::size_t>(i)].rotor_inertia;
        // Unit mass on the axis: its weight acts at the pin and does no work.
        SimTK::Body::Rigid rotor(SimTK::MassProperties(1.0, Vec3(0), CentralInertia(b)));
        rotors.push_back(MobilizedBody::Pin(matter.Ground(), SimTK::Transform(), rotor, SimTK::Transform()));
      }
    }
    driven = arm.flexible ? rotors : links;
    if (has_obstacle) {
      // HalfSpace: solid for x > 0 of its frame, outward normal −x; so its x
      // axis points into the wall, opposite to the wall's outward normal.
      const Eigen::Vector2d into = -obstacle.wall_normal.head<2>();
      const SimTK::Rotation rot(std::atan2(into.y(), into.x()), SimTK::ZAxis);
      const SimTK::ContactMaterial material(obstacle.stiffness, obstacle.dissipation, 0.0, 0.0, 0.0);
      const SimTK::ContactSurface surface(SimTK::ContactGeometry::HalfSpace(), material);
      if (obstacle.appear_time > 0.0) {
        // Slider x = the half-space's x (into the wall): q = kWallAway is out of reach.
        SimTK::Body::Rigid body(SimTK::MassProperties(1.0, Vec3(0), SimTK::Inertia(1.0)));
        body.addContactSurface(SimTK::Transform(), surface);
        wall = std::make_unique<MobilizedBody>(MobilizedBody::Slider(
            matter.Ground(), SimTK::Transform(rot, ToVec3(obstacle.wall_point)), body, SimTK::Transform()));
        breakpoints.push_back(obstacle.appear_time);
      } else {
        matter.Ground().updBody().addContactSurface(SimTK::Transform(rot, ToVec3(obstacle.wall_point)), surface);
      }
    }
    arm_forces = new ArmForces(arm, links, rotors, forces);
    SimTK::Force::Custom(force_subsystem, arm_forces);  // takes ownership
    motor = std::make_unique<SimTK::Force::DiscreteForces>(force_subsystem, matter);
    system.realizeTopology();
    integrator = internal::MakeIntegrator(system, options);
    for (const ForceSpec& fs : forces) {
      breakpoints.push_back(fs.onset);
      if (fs.profile == ForceProfile::kRamp) breakpoints.push_back(fs.onset + fs.rise_time);
      if (fs.profile == ForceProfile::kPulse || fs.profile == ForceProfile::kHalfSine) {
        breakpoints.push_back(fs.onset + fs.duration);
      }
    }
    std::sort(breakpoints.begin(), breakpoints.end());
    scratch_body_forces.resize(matter.getNumBodies());
  }

  const SimTK::State& state() const { return integrator->getState(); }
};

using internal::AdvanceTo;

namespace {
struct IntegratorName {
  PlantIntegrator integrator;
  const char* name;
};
constexpr IntegratorName kIntegratorNames[] = {{PlantIntegrator::kRungeKuttaMerson, "rk-merson"},
                                               {PlantIntegrator::kRungeKutta3, "rk3"},
                                               {PlantIntegrator::kRungeKutta2, "rk2"},
                                               {PlantIntegrator::kSemiExplicitEuler2, "semi-explicit-euler2"}};
}  // namespace

PlantIntegrator ParsePlantIntegrator(const std::string& name) {
  std::string expected;
  for (const IntegratorName& n : kIntegratorNames) {
    if (name == n.name) return n.integrator;
    expected += std::string(expected.empty() ? "" : ", ") + n.name;
  }
  throw std::invalid_argument("plant integrator '" + name + "' is unknown; expected one of " + expected);
}

const char* PlantIntegratorName(PlantIntegrator integrator) {
  for (const IntegratorName& n : kIntegratorNames) {
    if (n.integrator == integrator) return n.name;
  }
  return "?";
}

SimbodyArmPlant::SimbodyArmPlant(const ArmModel& arm, const Scenario& scenario, const PlantOptions& options)
    : impl_(std::make_unique<Impl>(arm, scenario.forces, options, &scenario)) {
  const int n = arm.num_joints();
  const JointVector zero = JointVector::Zero(n);
  Reset(zero, zero, zero, zero);
}

SimbodyArmPlant::SimbodyArmPlant(const ArmModel& arm, std::vector<ForceSpec> forces, const PlantOptions& options)
    : impl_(std::make_unique<Impl>(arm, std::move(forces), options, nullptr)) {
  const int n = arm.num_joints();
  const JointVector zero = JointVector::Zero(n);
  Reset(zero, zero, zero, zero);
}

SimbodyArmPlant::~SimbodyArmPlant() = default;

const ArmModel& SimbodyArmPlant::arm() const { return impl_->arm; }
double SimbodyArmPlant::control_period() const { return impl_->options.control_period; }
long SimbodyArmPlant::integrator_steps() const { return impl_->integrator->getNumStepsTaken(); }
long SimbodyArmPlant::dynamics_evaluations() const {
  return impl_->system.getNumRealizationsOfThisStage(SimTK::Stage::Acceleration);
}

void SimbodyArmPlant::Reset(const JointVector& q, const JointVector& qd, const JointVector& theta,
                            const JointVector& thetad) {
  Impl& m = *impl_;
  SimTK::State s = m.system.getDefaultState();
  for (std::size_t i = 0; i < m.links.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    m.links[i].setOneQ(s, 0, q[k]);
    m.links[i].setOneU(s, 0, qd[k]);
    if (m.arm.flexible) {
      m.rotors[i].setOneQ(s, 0, theta[k]);
      m.rotors[i].setOneU(s, 0, thetad[k]);
    }
  }
  s.setTime(0.0);
  m.motor->clearAllForces(s);
  if (m.wall) {
    m.system.realize(s, SimTK::Stage::Model);
    m.wall->lockAt(s, Impl::kWallAway);
    m.wall_in_place = false;
  }
  m.integrator->initialize(s);
  step_index_ = 0;
  applied_torque_ = JointVector::Zero(m.arm.num_joints());
  ReadState();
}

void SimbodyArmPlant::ResetOnTrajectory(const JointVector& q, const JointVector& qd) {
  const ArmModel& a = impl_->arm;
  JointVector theta = q;
  if (a.flexible) {
    const JointVector spring = CoriolisMatrix(a, q, qd) * qd + GravityTorque(a, q) + JointFrictionTorque(a, qd);
    for (int i = 0; i < a.num_joints(); ++i) {
      theta[i] += spring[i] / a.flexibility[static_cast<std::size_t>(i)].stiffness;
    }
  }
  Reset(q, qd, theta, qd);
}

void SimbodyArmPlant::Step(const JointVector& motor_torque) {
  Impl& m = *impl_;
  if (motor_torque.size() != m.arm.num_joints() || !motor_torque.allFinite()) {
    throw std::invalid_argument("SimbodyArmPlant::Step: expected " + std::to_string(m.arm.num_joints()) +
                                " finite torques");
  }
  SimTK::State& s = m.integrator->updAdvancedState();
  for (std::size_t i = 0; i < m.driven.size(); ++i) {
    m.motor->setOneMobilityForce(s, m.driven[i], SimTK::MobilizerUIndex(0), motor_torque[static_cast<Eigen::Index>(i)]);
  }
  const double t0 = static_cast<double>(step_index_) * m.options.control_period;
  const double t1 = static_cast<double>(step_index_ + 1) * m.options.control_period;
  constexpr double kSnap = 1e-9;  // breakpoints this close to a boundary fall on it
  // The wall steps in: an Instance-stage change (new lock), so the
  // integrator restarts from Stage::Model.
  auto place_wall = [&m](SimTK::State& state) {
    m.system.realize(state, SimTK::Stage::Model);
    m.wall->lockAt(state, 0.0);
    m.wall_in_place = true;
    return SimTK::Stage::Model;
  };
  SimTK::Stage changed = SimTK::Stage::Dynamics;
  if (m.wall && !m.wall_in_place && m.obstacle.appear_time <= t0 + kSnap) changed = place_wall(s);
  m.integrator->reinitialize(changed, false);
  for (double b : m.breakpoints) {
    if (b > t0 + kSnap && b < t1 - kSnap) {
      AdvanceTo(*m.integrator, b);
      changed = SimTK::Stage::Dynamics;
      if (m.wall && !m.wall_in_place && m.obstacle.appear_time <= b + kSnap) {
        changed = place_wall(m.integrator->updAdvancedState());
      }
      m.integrator->reinitialize(changed, false);
    }
  }
  AdvanceTo(*m.integrator, t1);
  ++step_index_;
  applied_torque_ = motor_torque;
  ReadState();
}

void SimbodyArmPlant::ReadState() {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  const int n = m.arm.num_joints();
  state_.time = s.getTime();
  state_.q.resize(n);
  state_.qd.resize(n);
  for (int i = 0; i < n; ++i) {
    state_.q[i] = m.links[static_cast<std::size_t>(i)].getOneQ(s, 0);
    state_.qd[i] = m.links[static_cast<std::size_t>(i)].getOneU(s, 0);
  }
  if (m.arm.flexible) {
    state_.theta.resize(n);
    state_.thetad.resize(n);
    for (int i = 0; i < n; ++i) {
      state_.theta[i] = m.rotors[static_cast<std::size_t>(i)].getOneQ(s, 0);
      state_.thetad[i] = m.rotors[static_cast<std::size_t>(i)].getOneU(s, 0);
    }
  } else {
    state_.theta = state_.q;
    state_.thetad = state_.qd;
  }
}

namespace {
// Visits each obstacle contact: (link body, contact point in ground, force on the link in ground).
template <typename F>
void ForEachContact(const SimbodyArmPlant::Impl& m, const SimTK::State& s, F&& visit) {
  if (!m.has_obstacle) return;
  m.system.realize(s, SimTK::Stage::Dynamics);
  const MobilizedBody& link = m.links[static_cast<std::size_t>(m.obstacle.link)];
  for (int i = 0; i < m.contact->getNumContactForces(s); ++i) {
    const SimTK::ContactForce& cf = m.contact->getContactForce(s, i);
    const SimTK::Contact& c = m.tracker->getActiveContacts(s).getContactById(cf.getContactId());
    if (c.isEmpty()) continue;
    const bool link_is_2 =
        m.tracker->getMobilizedBody(c.getSurface2()).getMobilizedBodyIndex() == link.getMobilizedBodyIndex();
    const Vec3 f = link_is_2 ? cf.getForceOnSurface2()[1] : Vec3(-cf.getForceOnSurface2()[1]);
    visit(link, cf.getContactPoint(), f);
  }
}
}  // namespace

void SimbodyArmPlant::ActiveForces(std::vector<AppliedForce>* out) const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  out->clear();
  ForEachContact(m, s, [&](const MobilizedBody& body, const Vec3& point, const Vec3& force) {
    AppliedForce af;
    af.link = m.obstacle.link;
    af.from_obstacle = true;
    const Vec3 pb = body.findStationAtGroundPoint(s, point);
    af.point_in_link = {pb[0], pb[1], pb[2]};
    af.point_world = {point[0], point[1], point[2]};
    af.force_world = {force[0], force[1], force[2]};
    out->push_back(af);
  });
  for (const ForceSpec& f : m.forces) {
    const double a = f.Magnitude(s.getTime());
    if (a == 0.0) continue;
    const MobilizedBody& body = m.links[static_cast<std::size_t>(f.link)];
    AppliedForce af;
    af.link = f.link;
    af.point_in_link = f.point;
    const Vec3 pw = body.findStationLocationInGround(s, ToVec3(f.point));
    af.point_world = {pw[0], pw[1], pw[2]};
    Vec3 force = ToVec3(Eigen::Vector3d(a * f.vector));
    if (f.body_fixed_direction) force = body.getBodyRotation(s) * force;
    af.force_world = {force[0], force[1], force[2]};
    out->push_back(af);
  }
}

JointVector SimbodyArmPlant::ExternalJointTorque() const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  m.scratch_body_forces.setToZero();
  m.arm_forces->ApplyPrescribedForces(s, m.scratch_body_forces);
  ForEachContact(m, s, [&](const MobilizedBody& body, const Vec3& point, const Vec3& force) {
    body.applyForceToBodyPoint(s, body.findStationAtGroundPoint(s, point), force, m.scratch_body_forces);
  });
  m.matter.multiplyBySystemJacobianTranspose(s, m.scratch_body_forces, m.scratch_mobility_forces);
  JointVector tau(m.arm.num_joints());
  for (int i = 0; i < m.arm.num_joints(); ++i) {
    tau[i] = m.scratch_mobility_forces[m.links[static_cast<std::size_t>(i)].getFirstUIndex(s)];
  }
  return tau;
}

double SimbodyArmPlant::Energy() const {
  const Impl& m = *impl_;
  m.system.realize(m.state(), SimTK::Stage::Dynamics);
  return m.system.calcEnergy(m.state());
}

JointMatrix SimbodyArmPlant::SimbodyMassMatrix() const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  SimTK::Matrix mm;
  m.matter.calcM(s, mm);
  const int n = m.arm.num_joints();
  JointMatrix out(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      out(i, j) = mm(m.links[static_cast<std::size_t>(i)].getFirstUIndex(s),
                     m.links[static_cast<std::size_t>(j)].getFirstUIndex(s));
    }
  }
  return out;
}

JointVector SimbodyArmPlant::SimbodyCoriolisTimesVelocity() const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Velocity);
  const int nu = s.getNU();
  SimTK::Vector zero_u(nu, 0.0), residual;
  SimTK::Vector_<SimTK::SpatialVec> no_forces(m.matter.getNumBodies(), SimTK::SpatialVec(Vec3(0), Vec3(0)));
  m.matter.calcResidualForceIgnoringConstraints(s, zero_u, no_forces, zero_u, residual);
  JointVector out(m.arm.num_joints());
  for (int i = 0; i < m.arm.num_joints(); ++i) {
    out[i] = residual[m.links[static_cast<std::size_t>(i)].getFirstUIndex(s)];
  }
  return out;
}

JointVector SimbodyArmPlant::SimbodyGravityTorque() const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Dynamics);
  SimTK::Vector f;
  m.matter.multiplyBySystemJacobianTranspose(s, m.gravity->getBodyForces(s), f);
  JointVector out(m.arm.num_joints());
  for (int i = 0; i < m.arm.num_joints(); ++i) {
    out[i] = -f[m.links[static_cast<std::size_t>(i)].getFirstUIndex(s)];
  }
  return out;
}

PlanarJacobian SimbodyArmPlant::SimbodyPointJacobian(int link, const Eigen::Vector2d& point_in_link) const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  SimTK::Matrix js;
  m.matter.calcStationJacobian(s, m.links[static_cast<std::size_t>(link)].getMobilizedBodyIndex(),
                               ToVec3(point_in_link), js);
  const int n = m.arm.num_joints();
  PlanarJacobian out(2, n);
  for (int j = 0; j < n; ++j) {
    const int u = m.links[static_cast<std::size_t>(j)].getFirstUIndex(s);
    out(0, j) = js(0, u);
    out(1, j) = js(1, u);
  }
  return out;
}

JointVector SimbodyArmPlant::SimbodyJacobianTransposeForce(int link, const Eigen::Vector2d& point_in_link,
                                                           const Eigen::Vector2d& force_world) const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  SimTK::Vector_<SimTK::SpatialVec> body_forces(m.matter.getNumBodies(), SimTK::SpatialVec(Vec3(0), Vec3(0)));
  m.links[static_cast<std::size_t>(link)].applyForceToBodyPoint(s, ToVec3(point_in_link), ToVec3(force_world),
                                                                body_forces);
  SimTK::Vector f;
  m.matter.multiplyBySystemJacobianTranspose(s, body_forces, f);
  JointVector out(m.arm.num_joints());
  for (int i = 0; i < m.arm.num_joints(); ++i) {
    out[i] = f[m.links[static_cast<std::size_t>(i)].getFirstUIndex(s)];
  }
  return out;
}

}  // namespace cdi::plant
