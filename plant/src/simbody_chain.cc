#include "cdi/plant/simbody_chain.h"

#include <Simbody.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "simbody_integration.h"

namespace cdi::plant {

using model::BodyPart;
using model::ChainJoint;
using model::CollisionSphere;
using model::JointFlexibility;
using model::JointKind;
using model::JointMatrix;
using model::JointVector;
using model::kMaxJoints;
using model::MassProperties;
using model::SerialChain;
using model::ValidateSerialChain;
namespace {

using SimTK::MobilizedBody;
using SimTK::Vec3;

Vec3 ToVec3(const Eigen::Vector3d& v) { return Vec3(v.x(), v.y(), v.z()); }

SimTK::Rotation ToRotation(const Eigen::Matrix3d& r) {
  SimTK::Mat33 m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = r(i, j);
  }
  return SimTK::Rotation(m,
                         true);  // a rotation already (ValidateSerialChain); identity stays exact
}

SimTK::Transform ToTransform(const Eigen::Isometry3d& pose) {
  return SimTK::Transform(ToRotation(pose.linear()), ToVec3(pose.translation()));
}

// Turns the mobilizer's own axis (`mobilizer_axis`) onto the joint axis; the
// identity where they already agree (so a planar chain keeps the link
// frames ToSerialChain gives it).
SimTK::Rotation AxisFrame(const Eigen::Vector3d& axis, SimTK::CoordinateAxis mobilizer_axis) {
  const Eigen::Vector3d own = mobilizer_axis == SimTK::XAxis ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  if (axis == own) return SimTK::Rotation();
  return SimTK::Rotation(SimTK::UnitVec3(ToVec3(axis)), mobilizer_axis);
}

SimTK::MassProperties ToMassProperties(const MassProperties& p) {
  const Eigen::Matrix3d& i = p.inertia_com;
  const SimTK::Inertia central(Vec3(i(0, 0), i(1, 1), i(2, 2)), Vec3(i(0, 1), i(0, 2), i(1, 2)));
  const Vec3 com = ToVec3(p.com);
  if (p.mass == 0.0) return SimTK::MassProperties(0.0, com, central);
  return SimTK::MassProperties(p.mass, com, central.shiftFromMassCenter(com, p.mass));
}

// Joint and motor friction, the elastic transmissions and the prescribed
// point forces.
class ChainForces : public SimTK::Force::Custom::Implementation {
 public:
  ChainForces(const SerialChain& chain, const std::vector<MobilizedBody>& links,
              const std::vector<MobilizedBody>& rotors, const std::vector<ChainForce>& forces)
      : chain_(chain), links_(links), rotors_(rotors), forces_(forces) {}

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces, SimTK::Vector_<Vec3>&,
                 SimTK::Vector& mobility_forces) const override {
    const double vs = chain_.coulomb_smoothing_velocity;
    for (std::size_t i = 0; i < links_.size(); ++i) {
      const ChainJoint& j = chain_.joints[i];
      const double qd = links_[i].getOneU(s, 0);
      links_[i].applyOneMobilityForce(s, 0, -(j.viscous_friction * qd + j.coulomb_friction * std::tanh(qd / vs)),
                                      mobility_forces);
      if (chain_.flexible) {
        const JointFlexibility& f = chain_.flexibility[i];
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

  void ApplyPrescribedForces(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces) const {
    for (const ChainForce& f : forces_) {
      const double a = f.Magnitude(s.getTime());
      if (a == 0.0) continue;
      const MobilizedBody& body = links_[static_cast<std::size_t>(f.link)];
      Vec3 force = ToVec3(a * f.vector);
      if (f.body_fixed_direction) force = body.getBodyRotation(s) * force;
      body.applyForceToBodyPoint(s, ToVec3(f.point), force, body_forces);
    }
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override {
    double e = 0.0;
    if (!chain_.flexible) return e;
    for (std::size_t i = 0; i < links_.size(); ++i) {
      const double dq = rotors_[i].getOneQ(s, 0) - links_[i].getOneQ(s, 0);
      e += 0.5 * chain_.flexibility[i].stiffness * dq * dq;
    }
    return e;
  }

 private:
  const SerialChain& chain_;
  const std::vector<MobilizedBody>& links_;
  const std::vector<MobilizedBody>& rotors_;
  const std::vector<ChainForce>& forces_;
};

}  // namespace

struct SimbodyChainPlant::Impl {
  SerialChain chain;
  PlantOptions options;
  std::vector<ChainForce> forces;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem force_subsystem{system};
  std::unique_ptr<SimTK::Force::Gravity> gravity;
  std::unique_ptr<SimTK::Force::DiscreteForces> motor;
  ChainForces* chain_forces = nullptr;  // owned by the Force::Custom handle
  std::vector<MobilizedBody> links;     // one per moving joint
  std::vector<MobilizedBody> rotors;
  std::vector<MobilizedBody> driven;  // where the motor torque acts
  std::vector<int> link_of_body;      // MobilizedBodyIndex → link (−1: not a link)
  std::unique_ptr<SimTK::Integrator> integrator;
  std::vector<double> breakpoints;
  mutable SimTK::Vector_<SimTK::SpatialVec> scratch_body_forces;
  mutable SimTK::Vector scratch_mobility_forces;

  std::unique_ptr<SimTK::ContactTrackerSubsystem> tracker;
  std::unique_ptr<SimTK::CompliantContactSubsystem> contact;
  std::optional<ChainObstacle> obstacle;
  std::unique_ptr<MobilizedBody> wall;
  bool wall_in_place = true;
  static constexpr double kWallAway = 1e3;  // [m]

  Impl(const SerialChain& c, std::vector<ChainForce> f, const std::optional<ChainObstacle>& o, const PlantOptions& opt)
      : chain(c), options(opt), forces(std::move(f)), obstacle(o) {
    ValidateSerialChain(chain);
    const int n = chain.num_joints();
    for (const ChainForce& force : forces) {
      if (force.link < 0 || force.link >= n || !force.point.allFinite() || !force.vector.allFinite()) {
        throw std::invalid_argument("SimbodyChainPlant: a force on link " + std::to_string(force.link + 1) + " of a " +
                                    std::to_string(n) + "-link chain, or not finite");
      }
    }
    if (obstacle) {
      if (obstacle->shape == ObstacleShape::kWall && !(std::abs(obstacle->wall_normal.norm() - 1.0) < 1e-9)) {
        throw std::invalid_argument("SimbodyChainPlant: the wall normal must be a unit vector");
      }
      if (obstacle->shape == ObstacleShape::kBall && !(obstacle->ball_radius > 0.0)) {
        throw std::invalid_argument("SimbodyChainPlant: the ball's radius must be > 0");
      }
      tracker = std::make_unique<SimTK::ContactTrackerSubsystem>(system);
      contact = std::make_unique<SimTK::CompliantContactSubsystem>(system, *tracker);
    }
    gravity = std::make_unique<SimTK::Force::Gravity>(force_subsystem, matter, ToVec3(chain.gravity));
    MobilizedBody parent = matter.Ground();
    // The arm's spheres touch the wall only: one contact clique (surfaces of
    // a clique never touch each other), for spheres of neighbouring links
    // overlap at the joints.
    const SimTK::ContactCliqueId arm_clique = SimTK::ContactSurface::createNewContactClique();
    for (int i = 0; i < n; ++i) {
      const ChainJoint& j = chain.joints[static_cast<std::size_t>(i)];
      const Eigen::Isometry3d placement = i == 0 ? chain.base * j.origin : j.origin;
      SimTK::Body::Rigid body(ToMassProperties(j.bodies.front().inertia));
      if (obstacle) {
        const SimTK::ContactMaterial material(obstacle->stiffness, obstacle->dissipation, 0.0, 0.0, 0.0);
        for (const CollisionSphere& sphere : j.collision) {
          body.addContactSurface(
              SimTK::Transform(ToVec3(sphere.center)),
              SimTK::ContactSurface(SimTK::ContactGeometry::Sphere(sphere.radius), material).joinClique(arm_clique));
        }
      }
      const SimTK::CoordinateAxis own =
          j.kind == JointKind::kRevolute ? SimTK::CoordinateAxis(SimTK::ZAxis) : SimTK::CoordinateAxis(SimTK::XAxis);
      const SimTK::Rotation turn = AxisFrame(j.axis, own);
      const SimTK::Transform inboard = ToTransform(placement) * SimTK::Transform(turn);
      const SimTK::Transform outboard{turn};
      MobilizedBody link = j.kind == JointKind::kRevolute
                               ? MobilizedBody(MobilizedBody::Pin(parent, inboard, body, outboard))
                               : MobilizedBody(MobilizedBody::Slider(parent, inboard, body, outboard));
      links.push_back(link);
      for (std::size_t k = 1; k < j.bodies.size(); ++k) {
        const BodyPart& part = j.bodies[k];
        MobilizedBody::Weld(link, ToTransform(part.pose), SimTK::Body::Rigid(ToMassProperties(part.inertia)),
                            SimTK::Transform());
      }
      parent = link;
    }
    if (chain.flexible) {
      for (int i = 0; i < n; ++i) {
        const double b = chain.flexibility[static_cast<std::size_t>(i)].rotor_inertia;
        // Unit mass on the pin: its weight does no work.
        SimTK::Body::Rigid rotor(SimTK::MassProperties(1.0, Vec3(0), SimTK::Inertia(Vec3(0.5 * b, 0.5 * b, b))));
        rotors.push_back(MobilizedBody::Pin(matter.Ground(), SimTK::Transform(), rotor, SimTK::Transform()));
      }
    }
    driven = chain.flexible ? rotors : links;
    if (obstacle) {
      // HalfSpace: solid for x > 0 of its frame (outward normal −x), so its x
      // axis points into the wall; before it appears it waits kWallAway
      // along that axis. A ball waits as far away along world x.
      const bool ball = obstacle->shape == ObstacleShape::kBall;
      const SimTK::ContactMaterial material(obstacle->stiffness, obstacle->dissipation, 0.0, 0.0, 0.0);
      const SimTK::ContactSurface surface =
          ball ? SimTK::ContactSurface(SimTK::ContactGeometry::Sphere(obstacle->ball_radius), material)
               : SimTK::ContactSurface(SimTK::ContactGeometry::HalfSpace(), material);
      SimTK::Transform place(ToVec3(obstacle->ball_center));
      if (!ball) {
        place = SimTK::Transform(AxisFrame(-obstacle->wall_normal, SimTK::XAxis), ToVec3(obstacle->wall_point));
      }
      if (obstacle->appear_time > 0.0) {
        SimTK::Body::Rigid body(SimTK::MassProperties(1.0, Vec3(0), SimTK::Inertia(1.0)));
        body.addContactSurface(SimTK::Transform(), surface);
        wall = std::make_unique<MobilizedBody>(MobilizedBody::Slider(matter.Ground(), place, body, SimTK::Transform()));
        breakpoints.push_back(obstacle->appear_time);
      } else {
        matter.Ground().updBody().addContactSurface(place, surface);
      }
    }
    chain_forces = new ChainForces(chain, links, rotors, forces);
    SimTK::Force::Custom(force_subsystem, chain_forces);  // takes ownership
    motor = std::make_unique<SimTK::Force::DiscreteForces>(force_subsystem, matter);
    system.realizeTopology();
    integrator = internal::MakeIntegrator(system, options);
    for (const ChainForce& fs : forces) {
      breakpoints.push_back(fs.onset);
      if (fs.profile == ForceProfile::kRamp) breakpoints.push_back(fs.onset + fs.rise_time);
      if (fs.profile == ForceProfile::kPulse || fs.profile == ForceProfile::kHalfSine) {
        breakpoints.push_back(fs.onset + fs.duration);
      }
    }
    std::sort(breakpoints.begin(), breakpoints.end());
    link_of_body.assign(static_cast<std::size_t>(matter.getNumBodies()), -1);
    for (int i = 0; i < n; ++i) {
      link_of_body[static_cast<std::size_t>(links[static_cast<std::size_t>(i)].getMobilizedBodyIndex())] = i;
    }
    scratch_body_forces.resize(matter.getNumBodies());
  }

  const SimTK::State& state() const { return integrator->getState(); }

  int FirstU(const SimTK::State& s, int link) const { return links[static_cast<std::size_t>(link)].getFirstUIndex(s); }

  // Link mobilities of a system-wide mobility vector.
  JointVector LinkEntries(const SimTK::State& s, const SimTK::Vector& v) const {
    JointVector out(chain.num_joints());
    for (int i = 0; i < chain.num_joints(); ++i) out[i] = v[FirstU(s, i)];
    return out;
  }

  // Visits each contact on a link: (link index, link body, contact point in
  // ground, force on the link in ground).
  template <typename F>
  void ForEachContact(const SimTK::State& s, F&& visit) const {
    if (!obstacle) return;
    system.realize(s, SimTK::Stage::Dynamics);
    for (int i = 0; i < contact->getNumContactForces(s); ++i) {
      const SimTK::ContactForce& cf = contact->getContactForce(s, i);
      const SimTK::Contact& c = tracker->getActiveContacts(s).getContactById(cf.getContactId());
      if (c.isEmpty()) continue;
      const int b1 =
          link_of_body[static_cast<std::size_t>(tracker->getMobilizedBody(c.getSurface1()).getMobilizedBodyIndex())];
      const int b2 =
          link_of_body[static_cast<std::size_t>(tracker->getMobilizedBody(c.getSurface2()).getMobilizedBodyIndex())];
      // One side is a link, the other the wall (links do not touch each other:
      // no link–link contact is modelled).
      if (b2 >= 0) visit(b2, links[static_cast<std::size_t>(b2)], cf.getContactPoint(), cf.getForceOnSurface2()[1]);
      if (b1 >= 0) {
        visit(b1, links[static_cast<std::size_t>(b1)], cf.getContactPoint(), Vec3(-cf.getForceOnSurface2()[1]));
      }
    }
  }
};

SimbodyChainPlant::SimbodyChainPlant(const SerialChain& chain, std::vector<ChainForce> forces,
                                     const std::optional<ChainObstacle>& obstacle, const PlantOptions& options)
    : impl_(std::make_unique<Impl>(chain, std::move(forces), obstacle, options)) {
  const JointVector zero = JointVector::Zero(chain.num_joints());
  Reset(zero, zero, zero, zero);
}

namespace {

// The arm's chain, with the scenario's own sphere on its link.
SerialChain ScenarioChain(const model::Arm& arm, const Scenario& scenario) {
  SerialChain chain = arm.chain;
  if (!scenario.has_obstacle || !scenario.obstacle.scenario_sphere) return chain;
  const ObstacleSpec& o = scenario.obstacle;
  if (o.link < 0 || o.link >= chain.num_joints()) {
    throw std::invalid_argument("scenario " + scenario.name + ": the obstacle's sphere is on link " +
                                std::to_string(o.link + 1) + " of arm " + arm.name() + ", which has " +
                                std::to_string(chain.num_joints()) + " links");
  }
  chain.joints[static_cast<std::size_t>(o.link)].collision.push_back({o.sphere_center, o.sphere_radius});
  return chain;
}

// The scenario's obstacle, if the arm or the scenario has a sphere to touch it.
std::optional<ChainObstacle> ScenarioObstacle(const model::Arm& arm, const Scenario& scenario) {
  if (!scenario.has_obstacle) return std::nullopt;
  bool spheres = scenario.obstacle.scenario_sphere;
  for (const ChainJoint& j : arm.chain.joints) spheres = spheres || !j.collision.empty();
  if (!spheres) {
    throw std::invalid_argument("scenario " + scenario.name + " has an obstacle, but arm " + arm.name() +
                                " has no collision spheres to touch it (links.<name>.collision_spheres)");
  }
  return scenario.obstacle;
}

}  // namespace

SimbodyChainPlant::SimbodyChainPlant(const model::Arm& arm, const Scenario& scenario, const PlantOptions& options)
    : SimbodyChainPlant(ScenarioChain(arm, scenario), scenario.forces, ScenarioObstacle(arm, scenario), options) {}

SimbodyChainPlant::~SimbodyChainPlant() = default;

const SerialChain& SimbodyChainPlant::chain() const { return impl_->chain; }
double SimbodyChainPlant::control_period() const { return impl_->options.control_period; }
long SimbodyChainPlant::integrator_steps() const { return impl_->integrator->getNumStepsTaken(); }
long SimbodyChainPlant::dynamics_evaluations() const {
  return impl_->system.getNumRealizationsOfThisStage(SimTK::Stage::Acceleration);
}

void SimbodyChainPlant::Reset(const JointVector& q, const JointVector& qd, const JointVector& theta,
                              const JointVector& thetad) {
  Impl& m = *impl_;
  const int n = m.chain.num_joints();
  if (q.size() != n || qd.size() != n || (m.chain.flexible && (theta.size() != n || thetad.size() != n))) {
    throw std::invalid_argument("SimbodyChainPlant::Reset: expected " + std::to_string(n) + " joints");
  }
  SimTK::State s = m.system.getDefaultState();
  for (std::size_t i = 0; i < m.links.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    m.links[i].setOneQ(s, 0, q[k]);
    m.links[i].setOneU(s, 0, qd[k]);
    if (m.chain.flexible) {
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
  applied_torque_ = JointVector::Zero(n);
  ReadState();
}

void SimbodyChainPlant::ResetOnTrajectory(const JointVector& q, const JointVector& qd) {
  const SerialChain& c = impl_->chain;
  JointVector theta = q;
  if (c.flexible) {
    Reset(q, qd, q, qd);  // to evaluate Simbody's terms at (q, q̇)
    JointVector spring = SimbodyCoriolisTimesVelocity() + SimbodyGravityTorque();
    const double vs = c.coulomb_smoothing_velocity;
    for (int i = 0; i < c.num_joints(); ++i) {
      const ChainJoint& j = c.joints[static_cast<std::size_t>(i)];
      spring[i] += j.viscous_friction * qd[i] + j.coulomb_friction * std::tanh(qd[i] / vs);
      theta[i] += spring[i] / c.flexibility[static_cast<std::size_t>(i)].stiffness;
    }
  }
  Reset(q, qd, theta, qd);
}

void SimbodyChainPlant::Step(const JointVector& motor_torque) {
  Impl& m = *impl_;
  if (motor_torque.size() != m.chain.num_joints() || !motor_torque.allFinite()) {
    throw std::invalid_argument("SimbodyChainPlant::Step: expected " + std::to_string(m.chain.num_joints()) +
                                " finite torques");
  }
  SimTK::State& s = m.integrator->updAdvancedState();
  for (std::size_t i = 0; i < m.driven.size(); ++i) {
    m.motor->setOneMobilityForce(s, m.driven[i], SimTK::MobilizerUIndex(0), motor_torque[static_cast<Eigen::Index>(i)]);
  }
  const double t0 = static_cast<double>(step_index_) * m.options.control_period;
  const double t1 = static_cast<double>(step_index_ + 1) * m.options.control_period;
  constexpr double kSnap = 1e-9;  // breakpoints this close to a boundary fall on it
  auto place_wall = [&m](SimTK::State& state) {
    m.system.realize(state, SimTK::Stage::Model);
    m.wall->lockAt(state, 0.0);
    m.wall_in_place = true;
    return SimTK::Stage::Model;
  };
  SimTK::Stage changed = SimTK::Stage::Dynamics;
  if (m.wall && !m.wall_in_place && m.obstacle->appear_time <= t0 + kSnap) changed = place_wall(s);
  m.integrator->reinitialize(changed, false);
  for (double b : m.breakpoints) {
    if (b > t0 + kSnap && b < t1 - kSnap) {
      internal::AdvanceTo(*m.integrator, b);
      changed = SimTK::Stage::Dynamics;
      if (m.wall && !m.wall_in_place && m.obstacle->appear_time <= b + kSnap) {
        changed = place_wall(m.integrator->updAdvancedState());
      }
      m.integrator->reinitialize(changed, false);
    }
  }
  internal::AdvanceTo(*m.integrator, t1);
  ++step_index_;
  applied_torque_ = motor_torque;
  ReadState();
}

void SimbodyChainPlant::ReadState() {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  const int n = m.chain.num_joints();
  state_.time = s.getTime();
  state_.q.resize(n);
  state_.qd.resize(n);
  for (int i = 0; i < n; ++i) {
    state_.q[i] = m.links[static_cast<std::size_t>(i)].getOneQ(s, 0);
    state_.qd[i] = m.links[static_cast<std::size_t>(i)].getOneU(s, 0);
  }
  if (m.chain.flexible) {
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

void SimbodyChainPlant::ActiveForces(std::vector<ChainAppliedForce>* out) const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  out->clear();
  m.ForEachContact(s, [&](int link, const MobilizedBody& body, const Vec3& point, const Vec3& force) {
    ChainAppliedForce af;
    af.link = link;
    af.from_obstacle = true;
    const Vec3 pb = body.findStationAtGroundPoint(s, point);
    af.point_in_link = {pb[0], pb[1], pb[2]};
    af.point_world = {point[0], point[1], point[2]};
    af.force_world = {force[0], force[1], force[2]};
    out->push_back(af);
  });
  for (const ChainForce& f : m.forces) {
    const double a = f.Magnitude(s.getTime());
    if (a == 0.0) continue;
    const MobilizedBody& body = m.links[static_cast<std::size_t>(f.link)];
    ChainAppliedForce af;
    af.link = f.link;
    af.point_in_link = f.point;
    const Vec3 pw = body.findStationLocationInGround(s, ToVec3(f.point));
    af.point_world = {pw[0], pw[1], pw[2]};
    Vec3 force = ToVec3(a * f.vector);
    if (f.body_fixed_direction) force = body.getBodyRotation(s) * force;
    af.force_world = {force[0], force[1], force[2]};
    out->push_back(af);
  }
}

JointVector SimbodyChainPlant::ExternalJointTorque() const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  m.scratch_body_forces.setToZero();
  m.chain_forces->ApplyPrescribedForces(s, m.scratch_body_forces);
  m.ForEachContact(s, [&](int, const MobilizedBody& body, const Vec3& point, const Vec3& force) {
    body.applyForceToBodyPoint(s, body.findStationAtGroundPoint(s, point), force, m.scratch_body_forces);
  });
  m.matter.multiplyBySystemJacobianTranspose(s, m.scratch_body_forces, m.scratch_mobility_forces);
  return m.LinkEntries(s, m.scratch_mobility_forces);
}

double SimbodyChainPlant::Energy() const {
  const Impl& m = *impl_;
  m.system.realize(m.state(), SimTK::Stage::Dynamics);
  return m.system.calcEnergy(m.state());
}

JointMatrix SimbodyChainPlant::SimbodyMassMatrix() const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  SimTK::Matrix mm;
  m.matter.calcM(s, mm);
  const int n = m.chain.num_joints();
  JointMatrix out(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) out(i, j) = mm(m.FirstU(s, i), m.FirstU(s, j));
  }
  return out;
}

JointVector SimbodyChainPlant::SimbodyCoriolisTimesVelocity() const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Velocity);
  SimTK::Vector zero_u(s.getNU(), 0.0), residual;
  SimTK::Vector_<SimTK::SpatialVec> no_forces(m.matter.getNumBodies(), SimTK::SpatialVec(Vec3(0), Vec3(0)));
  m.matter.calcResidualForceIgnoringConstraints(s, zero_u, no_forces, zero_u, residual);
  return m.LinkEntries(s, residual);
}

JointVector SimbodyChainPlant::SimbodyGravityTorque() const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Dynamics);
  SimTK::Vector f;
  m.matter.multiplyBySystemJacobianTranspose(s, m.gravity->getBodyForces(s), f);
  return -m.LinkEntries(s, f);
}

Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints> SimbodyChainPlant::SimbodyPointJacobian(
    int link, const Eigen::Vector3d& point_in_link) const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  SimTK::Matrix js;
  m.matter.calcStationJacobian(s, m.links.at(static_cast<std::size_t>(link)).getMobilizedBodyIndex(),
                               ToVec3(point_in_link), js);
  const int n = m.chain.num_joints();
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints> out(3, n);
  for (int j = 0; j < n; ++j) {
    for (int r = 0; r < 3; ++r) out(r, j) = js(r, m.FirstU(s, j));
  }
  return out;
}

Eigen::Vector3d SimbodyChainPlant::SimbodyPointPosition(int link, const Eigen::Vector3d& point_in_link) const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  const Vec3 p = m.links.at(static_cast<std::size_t>(link)).findStationLocationInGround(s, ToVec3(point_in_link));
  return {p[0], p[1], p[2]};
}

JointVector SimbodyChainPlant::SimbodyJacobianTransposeForce(int link, const Eigen::Vector3d& point_in_link,
                                                             const Eigen::Vector3d& force_world) const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  SimTK::Vector_<SimTK::SpatialVec> body_forces(m.matter.getNumBodies(), SimTK::SpatialVec(Vec3(0), Vec3(0)));
  m.links.at(static_cast<std::size_t>(link))
      .applyForceToBodyPoint(s, ToVec3(point_in_link), ToVec3(force_world), body_forces);
  SimTK::Vector f;
  m.matter.multiplyBySystemJacobianTranspose(s, body_forces, f);
  return m.LinkEntries(s, f);
}

}  // namespace cdi::plant
