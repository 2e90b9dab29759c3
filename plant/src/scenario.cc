#include "cdi/plant/scenario.h"

#include <cmath>

#include "cdi/common/config.h"

namespace cdi {

double ForceSpec::Magnitude(double t) const {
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

Scenario LoadScenario(const std::string& path, const ArmModel& arm) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  Scenario sc;
  sc.name = root.GetString("name");
  sc.duration = root.GetDouble("duration", 1e-3, 1e5);
  sc.trajectory = ReadTrajectory(root.GetChild("trajectory"), arm.num_joints());
  for (const ConfigNode& f : root.GetChildList("forces")) {
    ForceSpec spec;
    spec.link = f.GetInt("link", 1, arm.num_joints()) - 1;
    spec.point = f.GetVector("point", 2, -10.0, 10.0).head<2>();
    spec.body_fixed_direction = f.GetString("frame", {"body", "world"}) == "body";
    spec.vector = f.GetVector("vector", 2, -1e5, 1e5).head<2>();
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
    ob.link = o.GetInt("link", 1, arm.num_joints()) - 1;
    ob.sphere_center = o.GetVector("sphere_center", 2, -10.0, 10.0).head<2>();
    ob.sphere_radius = o.GetDouble("sphere_radius", 1e-4, 1.0);
    ob.wall_point = o.GetVector("wall_point", 2, -10.0, 10.0).head<2>();
    const Eigen::Vector2d n = o.GetVector("wall_normal", 2, -1.0, 1.0).head<2>();
    if (n.norm() < 0.5) o.Fail("wall_normal", "norm " + std::to_string(n.norm()), "a unit vector");
    ob.wall_normal = n.normalized();
    ob.stiffness = o.GetDouble("stiffness", 1.0, 1e12);
    ob.dissipation = o.GetDouble("dissipation", 0.0, 100.0);
    o.Finish();
  }
  root.Finish();
  return sc;
}

}  // namespace cdi
