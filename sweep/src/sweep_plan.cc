#include "cdi/sweep/sweep_plan.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "cdi/model/arm_dynamics.h"

namespace cdi {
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

// Sphere centre on the link at the onset, on the reference trajectory, and its velocity.
void SpherePath(const SweepSpec& spec, const SweepItem& it, double t, Eigen::Vector2d* c, Eigen::Vector2d* v) {
  const ArmModel& arm = spec.arms[static_cast<std::size_t>(it.arm)].arm;
  JointVector q, qd, qdd;
  spec.motions[static_cast<std::size_t>(it.motion)].trajectory.Evaluate(t, &q, &qd, &qdd);
  const Eigen::Vector2d p{it.point_fraction * arm.links[static_cast<std::size_t>(it.link)].length, 0.0};
  *c = PointPosition(arm, q, it.link, p);
  *v = PointJacobian(arm, q, it.link, p) * qd;
}

constexpr double kMinObstacleSpeed = 0.02;  // [m/s]

}  // namespace

std::vector<SweepItem> PlanSweep(const SweepSpec& spec) {
  std::vector<SweepItem> plan;
  const SweepCollisions& c = spec.collisions;
  for (int a = 0; a < static_cast<int>(spec.arms.size()); ++a) {
    for (int e = 0; e < static_cast<int>(spec.model_errors.size()); ++e) {
      for (int m = 0; m < static_cast<int>(spec.motions.size()); ++m) {
        for (SweepProfile profile : c.profiles) {
          for (int link : c.links) {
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
              std::mt19937_64 rng(SplitMix(spec.seed ^ SplitMix((static_cast<std::uint64_t>(a) << 48) ^
                                                               (static_cast<std::uint64_t>(e) << 40) ^
                                                               (static_cast<std::uint64_t>(m) << 32) ^
                                                               (static_cast<std::uint64_t>(profile) << 24) ^
                                                               (static_cast<std::uint64_t>(link) << 20) ^
                                                               static_cast<std::uint64_t>(d))));
              std::uniform_real_distribution<double> u(0.0, 1.0);
              it.magnitude = c.magnitude_min * std::pow(c.magnitude_max / c.magnitude_min, u(rng));
              it.point_fraction = c.point_min + (c.point_max - c.point_min) * u(rng);
              it.direction_deg = c.direction_min_deg + (c.direction_max_deg - c.direction_min_deg) * u(rng);
              it.onset = c.onset_min + (c.onset_max - c.onset_min) * u(rng);
              if (profile == SweepProfile::kObstacle) {
                bool moving = false;
                for (int tries = 0; tries < 100 && !moving; ++tries) {
                  Eigen::Vector2d pos, vel;
                  SpherePath(spec, it, it.onset, &pos, &vel);
                  moving = vel.norm() >= kMinObstacleSpeed;
                  if (!moving) it.onset = c.onset_min + (c.onset_max - c.onset_min) * u(rng);
                }
                if (!moving) continue;  // e.g. holding still: nothing runs into it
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
  sc.name = std::string(it.kind == SweepItem::Kind::kFree ? "sweep_free_" : "sweep_hit_") +
            std::to_string(it.index);
  sc.duration = it.duration;
  sc.trajectory = spec.motions[static_cast<std::size_t>(it.motion)].trajectory;
  if (it.kind == SweepItem::Kind::kFree) return sc;
  const SweepCollisions& c = spec.collisions;
  const ArmModel& arm = spec.arms[static_cast<std::size_t>(it.arm)].arm;
  const Eigen::Vector2d point{it.point_fraction * arm.links[static_cast<std::size_t>(it.link)].length, 0.0};
  if (it.profile == SweepProfile::kObstacle) {
    Eigen::Vector2d pos, vel;
    SpherePath(spec, it, it.onset, &pos, &vel);
    const Eigen::Vector2d ahead = vel.normalized();
    sc.has_obstacle = true;
    ObstacleSpec& o = sc.obstacle;
    o.link = it.link;
    o.sphere_center = InPlane(point);
    o.sphere_radius = c.obstacle_radius;
    o.wall_point = InPlane(pos + c.obstacle_radius * ahead);  // touching the sphere at onset
    o.wall_normal = InPlane(-ahead);                          // it runs head-on into the wall
    o.stiffness = c.obstacle_stiffness;
    o.dissipation = c.obstacle_dissipation;
    o.appear_time = it.onset;
    return sc;
  }
  ForceSpec f;
  f.link = it.link;
  f.point = InPlane(point);
  f.body_fixed_direction = true;
  const double a = it.direction_deg * M_PI / 180.0;
  f.vector = InPlane(it.magnitude * Eigen::Vector2d(std::cos(a), std::sin(a)));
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

std::vector<ObserverConfig> ItemDetectors(const SweepSpec& spec, int model_error) {
  std::vector<ObserverConfig> out = spec.detectors;
  const SweepModelError& e = spec.model_errors[static_cast<std::size_t>(model_error)];
  for (ObserverConfig& o : out) {
    o.model_mass_scale = e.mass_scale;
    o.model_friction_scale = e.friction_scale;
  }
  return out;
}

}  // namespace cdi
