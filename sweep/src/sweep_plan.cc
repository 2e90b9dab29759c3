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

}  // namespace

std::vector<SweepItem> PlanSweep(const SweepSpec& spec) {
  std::vector<SweepItem> plan;
  const SweepCollisions& c = spec.collisions;
  std::vector<ChainDynamics> arm_dynamics;  // for the obstacle cases' onset draws
  for (const SweepArm& arm : spec.arms) arm_dynamics.emplace_back(arm.arm);
  for (int a = 0; a < static_cast<int>(spec.arms.size()); ++a) {
    for (int e = 0; e < static_cast<int>(spec.model_errors.size()); ++e) {
      for (int m = 0; m < static_cast<int>(spec.motions.size()); ++m) {
        for (SweepProfile profile : c.profiles) {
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
              it.magnitude = c.magnitude_min * std::pow(c.magnitude_max / c.magnitude_min, u(rng));
              it.point_fraction = c.point_min + (c.point_max - c.point_min) * u(rng);
              it.direction_deg = c.direction_min_deg + (c.direction_max_deg - c.direction_min_deg) * u(rng);
              it.onset = c.onset_min + (c.onset_max - c.onset_min) * u(rng);
              if (!spec.arms[static_cast<std::size_t>(a)].arm.is_planar()) it.azimuth_deg = 360.0 * u(rng);
              if (profile == SweepProfile::kObstacle) {
                bool usable = false;
                for (int tries = 0; tries < 100 && !usable; ++tries) {
                  usable = ContactAt(spec, it, it.onset, arm_dynamics[static_cast<std::size_t>(a)]).usable;
                  if (!usable) it.onset = c.onset_min + (c.onset_max - c.onset_min) * u(rng);
                }
                if (!usable) continue;  // e.g. holding still: nothing runs into it
              }
              it.duration = std::round((it.onset + c.window) * 1e3) / 1e3;
              it.index = plan.size();
              it.seed = RunSeed(spec, it.index);
              plan.push_back(it);
            }
          }
        }
      }
    }
  }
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
  if (it.profile == SweepProfile::kObstacle) {
    ChainDynamics dynamics(ItemArm(spec, it));
    const ObstacleContact contact = ContactAt(spec, it, it.onset, dynamics);
    const Eigen::Vector3d ahead = contact.velocity.normalized();
    sc.has_obstacle = true;
    ObstacleSpec& o = sc.obstacle;
    o.link = it.link;
    o.sphere_center = contact.center_in_link;
    o.sphere_radius = contact.radius;
    if (ItemArm(spec, it).is_planar()) {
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
    case SweepProfile::kObstacle:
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
