#include "cdi/sweep/sweep_plan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "cdi/model/chain_dynamics.h"
#include "cdi/observer/collision_detector.h"
#include "cdi/sweep/statistical_limit.h"

namespace cdi::sweep {

using model::Arm;
using model::ChainDynamics;
using model::CollisionSphere;
using model::JointMatrix;
using model::JointVector;
using model::Trajectory;
using observer::DistalPoint;
using observer::ObserverConfig;
using plant::ForceProfile;
using plant::ForceSpec;
using plant::ObstacleShape;
using plant::ObstacleSpec;
using plant::Scenario;
namespace {

std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t RunSeed(const SweepSpec& spec, std::size_t index) {
  std::uint64_t s = SplitMix(spec.seed * 1000003ULL + index) % 4000000000ULL;
  for (std::uint64_t c : spec.calibration.seeds) {
    if (s == c) ++s;  // never a calibration seed
  }
  return s;
}

const Arm& ItemArm(const SweepSpec& spec, const SweepItem& it) {
  return spec.arms[static_cast<std::size_t>(it.arm)].arm;
}

const Trajectory& ItemTrajectory(const SweepSpec& spec, const SweepItem& it) {
  return spec.motions[static_cast<std::size_t>(it.motion)].per_arm[static_cast<std::size_t>(it.arm)];
}

// The force's point on its link, in the link frame [m].
Eigen::Vector3d ForcePoint(const SweepSpec& spec, const SweepItem& it) {
  return it.point_fraction * DistalPoint(ItemArm(spec, it).chain, it.link);
}

// The obstacle's contact at the onset, on the reference trajectory: the
// sphere on the link (a planar arm: the sweep's sphere at the force point,
// which meets a wall; a spatial arm: the link's own collision sphere nearest
// that point, which meets a ball of collisions.obstacle_ball_radius), its
// centre and velocity in the world, and whether the obstacle can appear
// there: the sphere moves at ≥ kMinObstacleSpeed and, on a spatial arm, the
// ball touching it ahead clears every other sphere of the arm.
struct ObstacleContact {
  Eigen::Vector3d center_in_link = Eigen::Vector3d::Zero();
  double radius = 0.0;
  Eigen::Vector3d center = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d ball_center = Eigen::Vector3d::Zero();  // spatial arms
  bool usable = false;
};

constexpr double kMinObstacleSpeed = 0.02;   // [m/s]
constexpr double kObstacleClearance = 0.01;  // [m] between the ball and every other sphere at the onset
// [s] a clamp run lasts this much past its window: its contact starts when
// the arm reaches the obstacle, which stands at the reference's sphere at
// the onset; at creep speed the arm's tracking error (Coulomb friction
// compensated on a noisy velocity) makes that up to 0.2 s later (the
// low-cost encoder), and the window counts from the contact.
constexpr double kClampStartMargin = 0.25;

// `dynamics`: the item's arm's (built once per arm by the caller).
ObstacleContact ContactAt(const SweepSpec& spec, const SweepItem& it, double t, ChainDynamics& dynamics) {
  const Arm& arm = ItemArm(spec, it);
  JointVector q, qd, qdd;
  ItemTrajectory(spec, it).Evaluate(t, &q, &qd, &qdd);
  ObstacleContact c;
  c.center_in_link = ForcePoint(spec, it);
  c.radius = spec.collisions.obstacle_radius;
  if (!arm.is_planar()) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const CollisionSphere& sphere : arm.chain.joints[static_cast<std::size_t>(it.link)].collision) {
      const double d = (sphere.center - ForcePoint(spec, it)).norm();
      if (d < nearest) {
        nearest = d;
        c.center_in_link = sphere.center;
        c.radius = sphere.radius;
      }
    }
  }
  c.center = dynamics.PointPosition(q, it.link, c.center_in_link);
  c.velocity = dynamics.PointJacobian(q, it.link, c.center_in_link) * qd;
  c.usable = c.velocity.norm() >= kMinObstacleSpeed;
  if (!c.usable || arm.is_planar()) return c;
  const double ball = spec.collisions.obstacle_ball_radius;
  c.ball_center = c.center + (c.radius + ball) * c.velocity.normalized();
  for (int link = 0; link < arm.num_joints() && c.usable; ++link) {
    for (const CollisionSphere& sphere : arm.chain.joints[static_cast<std::size_t>(link)].collision) {
      if (link == it.link && sphere.center == c.center_in_link) continue;
      const double gap = (dynamics.PointPosition(q, link, sphere.center) - c.ball_center).norm() - sphere.radius - ball;
      if (gap < kObstacleClearance) c.usable = false;
    }
  }
  return c;
}

// The joints' static compliance C_q of the servo at q [rad/(N·m)]: computed
// torque holds τ = M̂ Kp e at rest, so e = (M Kp)⁻¹ τ_ext; a flexible arm's
// motor PD in series with its joint spring, e = (1/kp_m + 1/K) τ_ext joint by
// joint.
JointMatrix ServoCompliance(const SweepArm& arm, const JointVector& q, ChainDynamics& dynamics) {
  const int n = arm.arm.num_joints();
  if (!arm.arm.flexible()) return (dynamics.MassMatrix(q) * arm.tracking.kp.asDiagonal()).inverse();
  JointMatrix cq = JointMatrix::Zero(n, n);
  for (int i = 0; i < n; ++i) cq(i, i) = 1.0 / arm.tracking.motor_kp[i] + 1.0 / arm.arm.flexibility(i).stiffness;
  return cq;
}

// The clamp's creep speed [m/s] of the sphere at `contact`: the way the
// reference must go into the obstacle for a static force F = magnitude, over
// clamp_rise_time. That way is the servo's deflection F·c (c: its compliance
// along the sphere's motion, from C_q through the sphere's Jacobian) plus the
// Hertz indentation of the contact, F = (4/3) E* √R d^{3/2} with E* = E/2
// (sphere and obstacle of one material) and R the sphere's radius (a planar
// arm's wall) or the sphere's and the ball's in series (a spatial arm's).
double ClampSpeed(const SweepSpec& spec, const SweepItem& it, const ObstacleContact& contact, ChainDynamics& dynamics) {
  const SweepCollisions& c = spec.collisions;
  JointVector q, qd, qdd;
  ItemTrajectory(spec, it).Evaluate(it.onset, &q, &qd, &qdd);
  const SweepArm& arm = spec.arms[static_cast<std::size_t>(it.arm)];
  const model::SpatialPointJacobian j = dynamics.PointJacobian(q, it.link, contact.center_in_link);
  const Eigen::Vector3d u = contact.velocity.normalized();
  const double compliance = u.dot(j * ServoCompliance(arm, q, dynamics) * j.transpose() * u);  // [m/N]
  const double radius =
      arm.arm.is_planar() ? contact.radius
                          : contact.radius * c.obstacle_ball_radius / (contact.radius + c.obstacle_ball_radius);  // [m]
  const double indentation =
      std::pow(3.0 * it.magnitude / (4.0 * 0.5 * c.obstacle_stiffness * std::sqrt(radius)), 2.0 / 3.0);  // [m]
  return (it.magnitude * compliance + indentation) / c.clamp_rise_time;
}

// The clamp's reference: a creep at constant joint velocity along the
// motion's at the onset, through the motion's configuration there, at
// ClampSpeed.
Trajectory ClampCreep(const SweepSpec& spec, const SweepItem& it, const ObstacleContact& contact,
                      ChainDynamics& dynamics) {
  JointVector q, qd, qdd;
  ItemTrajectory(spec, it).Evaluate(it.onset, &q, &qd, &qdd);
  Trajectory t;
  t.kind = Trajectory::Kind::kConstantVelocity;
  t.velocity = qd * (ClampSpeed(spec, it, contact, dynamics) / contact.velocity.norm());
  t.q0 = q - t.velocity * it.onset;
  return t;
}

// The unit direction of a force at `direction_deg` from the link's segment
// and `azimuth_deg` about it, in the link frame: cos α u + sin α (cos φ v +
// sin φ w), u along the segment, v the link frame's axis least aligned with
// u made normal to it (a planar link: u = x, v = y), w = u × v.
Eigen::Vector3d ForceDirection(const SweepSpec& spec, const SweepItem& it) {
  const Eigen::Vector3d u = DistalPoint(ItemArm(spec, it).chain, it.link).normalized();
  Eigen::Index axis = 0;
  u.cwiseAbs().minCoeff(&axis);
  Eigen::Vector3d v = Eigen::Vector3d::Unit(axis);
  v = (v - v.dot(u) * u).normalized();
  const Eigen::Vector3d w = u.cross(v);
  const double a = it.direction_deg * M_PI / 180.0, phi = it.azimuth_deg * M_PI / 180.0;
  if (phi == 0.0) return std::cos(a) * u + std::sin(a) * v;
  return std::cos(a) * u + std::sin(a) * (std::cos(phi) * v + std::sin(phi) * w);
}

// Appends the collision cases of the profiles that are slow (or not) to
// `plan`, in the order arm × model error × motion × profile × link × draw.
void AddCollisionCases(const SweepSpec& spec, bool slow, std::vector<ChainDynamics>& arm_dynamics,
                       std::vector<SweepItem>& plan) {
  const SweepCollisions& c = spec.collisions;
  for (int a = 0; a < static_cast<int>(spec.arms.size()); ++a) {
    for (int e = 0; e < static_cast<int>(spec.model_errors.size()); ++e) {
      for (int m = 0; m < static_cast<int>(spec.motions.size()); ++m) {
        for (SweepProfile profile : c.profiles) {
          if (IsSlowProfile(profile) != slow) continue;
          for (int link : spec.arms[static_cast<std::size_t>(a)].links) {
            for (int d = 0; d < c.draws; ++d) {
              SweepItem it;
              it.kind = SweepItem::Kind::kCollision;
              it.arm = a;
              it.model_error = e;
              it.motion = m;
              it.profile = profile;
              it.link = link;
              it.draw = d;
              // The draw's generator depends on the case, not on its place in the plan.
              std::mt19937_64 rng(SplitMix(
                  spec.seed ^
                  SplitMix((static_cast<std::uint64_t>(a) << 48) ^ (static_cast<std::uint64_t>(e) << 40) ^
                           (static_cast<std::uint64_t>(m) << 32) ^ (static_cast<std::uint64_t>(profile) << 24) ^
                           (static_cast<std::uint64_t>(link) << 20) ^ static_cast<std::uint64_t>(d))));
              std::uniform_real_distribution<double> u(0.0, 1.0);
              const double lo = slow ? c.push_magnitude_min : c.magnitude_min;
              const double hi = slow ? c.push_magnitude_max : c.magnitude_max;
              it.magnitude = lo * std::pow(hi / lo, u(rng));
              it.point_fraction = c.point_min + (c.point_max - c.point_min) * u(rng);
              it.direction_deg = c.direction_min_deg + (c.direction_max_deg - c.direction_min_deg) * u(rng);
              it.onset = c.onset_min + (c.onset_max - c.onset_min) * u(rng);
              if (!spec.arms[static_cast<std::size_t>(a)].arm.is_planar()) it.azimuth_deg = 360.0 * u(rng);
              if (profile == SweepProfile::kObstacle || profile == SweepProfile::kClamp) {
                bool usable = false;
                for (int tries = 0; tries < 100 && !usable; ++tries) {
                  usable = ContactAt(spec, it, it.onset, arm_dynamics[static_cast<std::size_t>(a)]).usable;
                  if (!usable) it.onset = c.onset_min + (c.onset_max - c.onset_min) * u(rng);
                }
                if (!usable) continue;  // e.g. holding still: nothing runs into it
              }
              const double margin = profile == SweepProfile::kClamp ? kClampStartMargin : 0.0;
              it.duration = std::round((it.onset + ProfileWindow(c, profile) + margin) * 1e3) / 1e3;
              it.index = plan.size();
              it.seed = RunSeed(spec, it.index);
              plan.push_back(it);
            }
          }
        }
      }
    }
  }
}

}  // namespace

double ClampCreepSpeed(const SweepSpec& spec, const SweepItem& item) {
  if (item.kind != SweepItem::Kind::kCollision || item.profile != SweepProfile::kClamp) return 0.0;
  ChainDynamics dynamics(ItemArm(spec, item));
  return ClampSpeed(spec, item, ContactAt(spec, item, item.onset, dynamics), dynamics);
}

std::vector<SweepItem> PlanSweep(const SweepSpec& spec) {
  std::vector<SweepItem> plan;
  std::vector<ChainDynamics> arm_dynamics;  // for the obstacle cases' onset draws
  for (const SweepArm& arm : spec.arms) arm_dynamics.emplace_back(arm.arm);
  AddCollisionCases(spec, false, arm_dynamics, plan);
  const double fa = spec.false_alarms.hours_per_arm_sensor * 3600.0;
  const int runs = static_cast<int>(std::ceil(fa / spec.false_alarms.run_duration - 1e-9));
  const int ne = static_cast<int>(spec.model_errors.size()), nm = static_cast<int>(spec.motions.size());
  for (int a = 0; a < static_cast<int>(spec.arms.size()); ++a) {
    for (int s = 0; s < static_cast<int>(spec.sensors.size()); ++s) {
      for (int j = 0; j < runs; ++j) {
        SweepItem it;
        it.kind = SweepItem::Kind::kFree;
        it.arm = a;
        it.sensor = s;
        it.model_error = j % ne;
        it.motion = (j / ne) % nm;
        it.draw = j;
        it.duration = spec.false_alarms.run_duration;
        it.index = plan.size();
        it.seed = RunSeed(spec, it.index);
        plan.push_back(it);
      }
    }
  }
  // The slow contacts last, so that every item before them, and its seed
  // (RunSeed: from the index), is the same whether the sweep has them or not.
  AddCollisionCases(spec, true, arm_dynamics, plan);
  return plan;
}

Scenario ItemScenario(const SweepSpec& spec, const SweepItem& it) {
  Scenario sc;
  sc.name = std::string(it.kind == SweepItem::Kind::kFree ? "sweep_free_" : "sweep_hit_") + std::to_string(it.index);
  sc.planar = ItemArm(spec, it).is_planar();
  sc.duration = it.duration;
  sc.trajectory = ItemTrajectory(spec, it);
  if (it.kind == SweepItem::Kind::kFree) return sc;
  const SweepCollisions& c = spec.collisions;
  const Eigen::Vector3d point = ForcePoint(spec, it);
  if (it.profile == SweepProfile::kObstacle || it.profile == SweepProfile::kClamp) {
    ChainDynamics dynamics(ItemArm(spec, it));
    const ObstacleContact contact = ContactAt(spec, it, it.onset, dynamics);
    if (it.profile == SweepProfile::kClamp) sc.trajectory = ClampCreep(spec, it, contact, dynamics);
    const Eigen::Vector3d ahead = contact.velocity.normalized();
    sc.has_obstacle = true;
    ObstacleSpec& o = sc.obstacle;
    o.link = it.link;
    o.sphere_center = contact.center_in_link;
    o.sphere_radius = contact.radius;
    if (ItemArm(spec, it).is_planar()) {
      o.scenario_sphere = true;                                // a planar arm file describes no collision sphere
      o.wall_point = contact.center + contact.radius * ahead;  // touching the sphere at onset
      o.wall_normal = -ahead;                                  // it runs head-on into the wall
    } else {
      o.shape = ObstacleShape::kBall;  // touching the link's sphere at onset, straight ahead of it
      o.ball_center = contact.ball_center;
      o.ball_radius = c.obstacle_ball_radius;
    }
    o.stiffness = c.obstacle_stiffness;
    o.dissipation = c.obstacle_dissipation;
    o.appear_time = it.onset;
    return sc;
  }
  ForceSpec f;
  f.link = it.link;
  f.point = point;
  f.body_fixed_direction = true;
  f.vector = it.magnitude * ForceDirection(spec, it);
  f.onset = it.onset;
  switch (it.profile) {
    case SweepProfile::kStep:
      f.profile = ForceProfile::kStep;
      break;
    case SweepProfile::kRamp:
      f.profile = ForceProfile::kRamp;
      f.rise_time = c.ramp_time;
      break;
    case SweepProfile::kHalfSine:
      f.profile = ForceProfile::kHalfSine;
      f.duration = c.impact_duration;
      break;
    case SweepProfile::kPush:
      f.profile = ForceProfile::kRamp;
      f.rise_time = c.push_rise_time;
      break;
    case SweepProfile::kObstacle:
    case SweepProfile::kClamp:
      break;
  }
  sc.forces.push_back(f);
  return sc;
}

std::vector<ObserverConfig> ItemDetectors(const SweepSpec& spec, int arm, int model_error, int sensor) {
  std::vector<ObserverConfig> out = spec.arms[static_cast<std::size_t>(arm)].detectors;
  const SweepModelError& e = spec.model_errors[static_cast<std::size_t>(model_error)];
  const SweepSensor& s = spec.sensors[static_cast<std::size_t>(sensor)];
  const double sigma = EncoderNoiseStd(s.profile);  // [rad]
  const double sigma_v = s.profile.velocity_by_difference ? std::sqrt(2.0) * sigma / spec.plant.control_period
                                                          : s.profile.velocity_noise_std;  // [rad/s]
  for (ObserverConfig& o : out) {
    o.model_mass_scale = e.mass_scale;
    o.model_friction_scale = e.friction_scale;
    if (s.detector_noise_from_profile) {
      o.glr.noise_std = sigma;
      o.kalman.velocity_noise_std = sigma_v;
    }
  }
  return out;
}

}  // namespace cdi::sweep
