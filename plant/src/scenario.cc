#include "cdi/plant/scenario.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "cdi/common/atomic_file.h"
#include "cdi/common/config.h"

namespace cdi::plant {

using common::ConfigNode;
using common::WriteFileAtomically;
using model::Arm;
using model::ReadTrajectory;
using model::Trajectory;

double ProfileMagnitude(ForceProfile profile, double onset, double duration, double rise_time, double t) {
  if (t < onset) return 0.0;
  const double s = t - onset;
  switch (profile) {
    case ForceProfile::kStep:
      return 1.0;
    case ForceProfile::kRamp:
      return rise_time > 0.0 ? std::min(1.0, s / rise_time) : 1.0;
    case ForceProfile::kPulse:
      return s < duration ? 1.0 : 0.0;
    case ForceProfile::kHalfSine:
      return s < duration ? std::sin(M_PI * s / duration) : 0.0;
  }
  return 0.0;
}

double ForceSpec::Magnitude(double t) const { return ProfileMagnitude(profile, onset, duration, rise_time, t); }

namespace {
// A point or vector: (x, y) for a planar arm (z = 0), (x, y, z) otherwise.
Eigen::Vector3d GetPoint(const ConfigNode& node, const std::string& key, double lo, double hi, bool planar) {
  const Eigen::VectorXd v = node.GetVector(key, planar ? 2 : 3, lo, hi);
  return {v[0], v[1], planar ? 0.0 : v[2]};
}
}  // namespace

Scenario LoadScenario(const std::string& path, const Arm& arm) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  Scenario sc;
  const bool planar = arm.is_planar();
  sc.planar = planar;
  sc.name = root.GetString("name");
  sc.duration = root.GetDouble("duration", 1e-3, 1e5);
  sc.trajectory = ReadTrajectory(root.GetChild("trajectory"), arm.num_joints());
  for (const ConfigNode& f : root.GetChildList("forces")) {
    ForceSpec spec;
    spec.link = f.GetInt("link", 1, arm.num_joints()) - 1;
    spec.point = GetPoint(f, "point", -10.0, 10.0, planar);
    spec.body_fixed_direction = f.GetString("frame", {"body", "world"}) == "body";
    spec.vector = GetPoint(f, "vector", -1e5, 1e5, planar);
    const std::string profile = f.GetString("profile", {"step", "ramp", "pulse", "half_sine"});
    spec.onset = f.GetDouble("onset", 0.0, 1e5);
    if (profile == "step") {
      spec.profile = ForceProfile::kStep;
    } else if (profile == "ramp") {
      spec.profile = ForceProfile::kRamp;
      spec.rise_time = f.GetDouble("rise_time", 0.0, 1e5);
    } else {
      spec.profile = profile == "pulse" ? ForceProfile::kPulse : ForceProfile::kHalfSine;
      spec.duration = f.GetDouble("duration", 1e-6, 1e5);
    }
    f.Finish();
    sc.forces.push_back(spec);
  }
  if (root.Has("obstacle")) {
    const ConfigNode o = root.GetChild("obstacle");
    sc.has_obstacle = true;
    ObstacleSpec& ob = sc.obstacle;
    if (planar) {
      ob.link = o.GetInt("link", 1, arm.num_joints()) - 1;
      ob.sphere_center = GetPoint(o, "sphere_center", -10.0, 10.0, planar);
      ob.sphere_radius = o.GetDouble("sphere_radius", 1e-4, 1.0);
      ob.scenario_sphere = true;
    }
    // A planar arm's plant has a wall only.
    const std::string shape =
        !planar ? o.GetStringOr("shape", "wall", {"wall", "ball"}) : o.GetStringOr("shape", "wall", {"wall"});
    ob.shape = shape == "ball" ? ObstacleShape::kBall : ObstacleShape::kWall;
    if (ob.shape == ObstacleShape::kBall) {
      ob.ball_center = GetPoint(o, "ball_center", -10.0, 10.0, planar);
      ob.ball_radius = o.GetDouble("ball_radius", 1e-3, 10.0);
    } else {
      ob.wall_point = GetPoint(o, "wall_point", -10.0, 10.0, planar);
      const Eigen::Vector3d n = GetPoint(o, "wall_normal", -1.0, 1.0, planar);
      if (n.norm() < 0.5) o.Fail("wall_normal", "norm " + std::to_string(n.norm()), "a unit vector");
      // Already unit (to rounding): kept as written, so a saved scenario reloads bit for bit.
      ob.wall_normal = std::abs(n.norm() - 1.0) < 1e-12 ? n : Eigen::Vector3d(n.normalized());
    }
    ob.stiffness = o.GetDouble("stiffness", 1.0, 1e12);
    ob.dissipation = o.GetDouble("dissipation", 0.0, 100.0);
    ob.appear_time = o.GetDoubleOr("appear_time", 0.0, 0.0, 1e5);
    o.Finish();
  }
  root.Finish();
  return sc;
}

namespace {
std::string List(const Eigen::VectorXd& v) {
  std::ostringstream o;
  o << std::setprecision(17) << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
  o << "]";
  return o.str();
}
}  // namespace

void SaveScenario(const Scenario& sc, const std::string& path, const std::string& comment, const std::string& tool) {
  // A point or vector as the arm's scenario files hold it (scenario.h).
  const auto point = [&sc](const Eigen::Vector3d& v) { return sc.planar ? List(v.head<2>()) : List(v); };
  std::ostringstream f;
  f << std::setprecision(17);
  f << "# " << comment << "\n";
  f << "name: " << sc.name << "\nduration: " << sc.duration << "   # [s]\ntrajectory:\n";
  const Trajectory& t = sc.trajectory;
  f << "  q0: " << List(t.q0) << "   # [rad]\n";
  switch (t.kind) {
    case Trajectory::Kind::kConstantVelocity:
      f << "  type: constant_velocity\n  velocity: " << List(t.velocity) << "   # [rad/s]\n";
      break;
    case Trajectory::Kind::kSinusoid:
      f << "  type: sinusoid\n  amplitude: " << List(t.amplitude) << "   # [rad]\n  frequency: " << List(t.frequency)
        << "   # [Hz]\n";
      break;
    case Trajectory::Kind::kHold:
      f << "  type: hold\n";
      break;
    case Trajectory::Kind::kMinimumJerk:
      f << "  type: min_jerk\n  q1: " << List(t.q1) << "   # [rad]\n  move_time: " << t.move_time
        << "   # [s]\n  dwell: " << t.dwell << "   # [s]\n";
      break;
  }
  f << "forces:" << (sc.forces.empty() ? " []\n" : "\n");
  for (const ForceSpec& fs : sc.forces) {
    f << "  - link: " << fs.link + 1 << "\n    point: " << point(fs.point)
      << "   # [m]\n    frame: " << (fs.body_fixed_direction ? "body" : "world") << "\n    vector: " << point(fs.vector)
      << "   # [N]\n";
    const char* names[] = {"step", "ramp", "pulse", "half_sine"};
    f << "    profile: " << names[static_cast<int>(fs.profile)] << "\n    onset: " << fs.onset << "   # [s]\n";
    if (fs.profile == ForceProfile::kRamp) f << "    rise_time: " << fs.rise_time << "   # [s]\n";
    if (fs.profile == ForceProfile::kPulse || fs.profile == ForceProfile::kHalfSine) {
      f << "    duration: " << fs.duration << "   # [s]\n";
    }
  }
  if (sc.has_obstacle) {
    const ObstacleSpec& o = sc.obstacle;
    f << "obstacle:\n";
    if (sc.planar) {
      f << "  link: " << o.link + 1 << "\n  sphere_center: " << point(o.sphere_center)
        << "   # [m]\n  sphere_radius: " << o.sphere_radius << "   # [m]\n";
    }
    if (o.shape == ObstacleShape::kBall) {
      f << "  shape: ball\n  ball_center: " << point(o.ball_center) << "   # [m]\n  ball_radius: " << o.ball_radius
        << "   # [m]\n";
    } else {
      f << "  wall_point: " << point(o.wall_point) << "   # [m]\n  wall_normal: " << point(o.wall_normal) << "\n";
    }
    f << "  stiffness: " << o.stiffness << "   # [Pa]\n  dissipation: " << o.dissipation
      << "   # [s/m]\n  appear_time: " << o.appear_time << "   # [s]\n";
  }
  if (!f) throw std::runtime_error("failed writing scenario file " + path);
  WriteFileAtomically(path, f.str(), tool);
}

}  // namespace cdi::plant
