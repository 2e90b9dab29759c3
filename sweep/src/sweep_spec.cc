#include "cdi/sweep/sweep_spec.h"

#include <cmath>
#include <set>

#include "cdi/common/config.h"

namespace cdi {
namespace {

std::string Resolve(const std::string& root, const std::string& file) {
  if (file.empty() || file[0] == '/' || root.empty()) return file;
  return root + "/" + file;
}

// A [min, max] pair of numbers within [lo, hi], min ≤ max.
void ReadRange(const ConfigNode& n, const std::string& key, double lo, double hi, double* min,
               double* max) {
  const Eigen::VectorXd v = n.GetVector(key, 2, lo, hi);
  if (v[0] > v[1]) n.Fail(key, std::to_string(v[0]) + " > " + std::to_string(v[1]), "[min, max] with min <= max");
  *min = v[0];
  *max = v[1];
}

template <typename T>
void CheckUnique(const ConfigNode& n, const std::string& key, const std::vector<T>& items) {
  std::set<std::string> seen;
  for (const T& i : items) {
    if (!seen.insert(i.name).second) n.Fail(key, i.name, "unique names");
  }
}

}  // namespace

const char* SweepProfileName(SweepProfile p) {
  switch (p) {
    case SweepProfile::kStep: return "step";
    case SweepProfile::kRamp: return "ramp";
    case SweepProfile::kHalfSine: return "half_sine";
    case SweepProfile::kObstacle: return "obstacle";
  }
  return "?";
}

SweepSpec LoadSweepSpec(const std::string& path, const std::string& root) {
  const ConfigNode top = ConfigNode::LoadFile(path);
  SweepSpec s;
  s.file = path;
  s.name = top.GetString("name");
  s.seed = static_cast<std::uint64_t>(top.GetInt("seed", 0, 2147483647));

  const ConfigNode plant = top.GetChild("plant");
  s.plant.integrator = ParsePlantIntegrator(
      plant.GetString("integrator", {"rk-merson", "rk3", "rk2", "semi-explicit-euler2"}));
  s.plant.accuracy = plant.GetDouble("accuracy", 1e-12, 1e-2);
  s.plant.control_period = plant.GetDoubleOr("control_period", 1e-3, 1e-5, 0.1);
  plant.Finish();

  const std::string controller = Resolve(root, top.GetString("controller"));
  for (const ConfigNode& a : top.GetChildList("arms", 1)) {
    SweepArm arm;
    arm.name = a.GetString("name");
    arm.file = a.GetString("file");
    a.Finish();
    arm.arm = LoadArmModel(Resolve(root, arm.file));
    if (arm.arm.num_joints() != 2) a.Fail("file", arm.file, "a two-link arm (the sweep's forces and motions are planar 2-DOF)");
    arm.tracking = LoadTrackingGains(controller, arm.arm);
    s.arms.push_back(arm);
  }
  CheckUnique(top, "arms", s.arms);

  for (const ConfigNode& m : top.GetChildList("model_errors", 1)) {
    SweepModelError e;
    e.name = m.GetString("name");
    e.mass_scale = m.GetDouble("mass_scale", 0.5, 2.0);
    e.friction_scale = m.GetDouble("friction_scale", 0.0, 10.0);
    m.Finish();
    s.model_errors.push_back(e);
  }
  CheckUnique(top, "model_errors", s.model_errors);

  for (const ConfigNode& m : top.GetChildList("motions", 1)) {
    SweepMotion motion;
    motion.name = m.GetString("name");
    const ConfigNode t = m.GetChild("trajectory");
    motion.trajectory = ReadTrajectory(t, 2);
    m.Finish();
    s.motions.push_back(motion);
  }
  CheckUnique(top, "motions", s.motions);

  for (const ConfigNode& m : top.GetChildList("sensors", 1)) {
    SweepSensor sensor;
    sensor.name = m.GetString("name");
    sensor.file = m.GetString("file");
    m.Finish();
    sensor.profile = LoadSensorProfile(Resolve(root, sensor.file));
    s.sensors.push_back(sensor);
  }
  CheckUnique(top, "sensors", s.sensors);

  const ConfigNode det = top.GetChild("detectors");
  for (const ConfigNode& d : det.GetChildList("observers", 1)) {
    const std::string file = d.GetString("file");
    d.Finish();
    s.detector_files.push_back(file);
    s.detectors.push_back(LoadObserverConfig(Resolve(root, file), 2));
  }
  CheckUnique(det, "observers", s.detectors);
  const Eigen::VectorXd scales = det.GetVector("threshold_scales", -1, 0.05, 100.0);
  if (scales.size() == 0) det.Fail("threshold_scales", "[]", "at least one scale");
  for (Eigen::Index i = 0; i < scales.size(); ++i) {
    if (i > 0 && !(scales[i] > scales[i - 1])) det.Fail("threshold_scales", std::to_string(scales[i]), "strictly increasing scales");
    s.threshold_scales.push_back(scales[i]);
  }
  det.Finish();

  const ConfigNode cal = top.GetChild("calibration");
  const Eigen::VectorXd speeds = cal.GetVector("speeds", -1, 0.0, 50.0);
  s.calibration.speeds.assign(speeds.data(), speeds.data() + speeds.size());
  const Eigen::VectorXd seeds = cal.GetVector("seeds", -1, 0.0, 2147483647.0);
  s.calibration.seeds.clear();
  for (Eigen::Index i = 0; i < seeds.size(); ++i) s.calibration.seeds.push_back(static_cast<std::uint64_t>(seeds[i]));
  if (s.calibration.speeds.empty() || s.calibration.seeds.empty()) cal.Fail("speeds", "[]", "at least one speed and one seed");
  s.calibration.duration = cal.GetDouble("duration", 1.0, 1e4);
  s.calibration.settle = cal.GetDouble("settle", 0.0, 100.0);
  s.calibration.margin = cal.GetDouble("margin", 0.0, 10.0);
  s.calibration.margin_abs = cal.GetDouble("margin_abs", 0.0, 100.0);
  if (cal.Has("target_rates_per_hour")) {
    if (cal.Has("target_rate_per_hour")) {
      cal.Fail("target_rate_per_hour", std::to_string(cal.GetDouble("target_rate_per_hour", 0.0, 1e6)),
               "either target_rate_per_hour or target_rates_per_hour, not both");
    }
    const Eigen::VectorXd targets = cal.GetVector("target_rates_per_hour", -1, 1e-6, 1e6);
    if (targets.size() == 0) cal.Fail("target_rates_per_hour", "[]", "at least one rate");
    for (Eigen::Index i = 0; i < targets.size(); ++i) {
      if (i > 0 && !(targets[i] > targets[i - 1])) {
        cal.Fail("target_rates_per_hour", std::to_string(targets[i]), "strictly increasing rates");
      }
      s.target_rates_per_hour.push_back(targets[i]);
    }
    s.calibration.target_rate_per_hour = s.target_rates_per_hour.front();
  } else {
    s.calibration.target_rate_per_hour = cal.GetDoubleOr("target_rate_per_hour", 0.0, 0.0, 1e6);
  }
  if (cal.Has("identify_model")) s.calibration.identify_model = cal.GetBool("identify_model");
  if (cal.Has("null_floor")) {
    s.calibration.null_floor =
        cal.GetString("null_floor", {"samples", "episodes"}) == "episodes" ? NullFloor::kEpisodes : NullFloor::kSamples;
  }
  if (cal.Has("reversal_motions")) {
    for (const ConfigNode& m : cal.GetChildList("reversal_motions", 1)) {
      s.calibration.reversal_motions.push_back(ReadTrajectory(m, 2));
      m.Finish();
    }
  }
  cal.Finish();

  const ConfigNode col = top.GetChild("collisions");
  SweepCollisions& c = s.collisions;
  const Eigen::VectorXd links = col.GetVector("links", -1, 1.0, 2.0);
  for (Eigen::Index i = 0; i < links.size(); ++i) {
    if (links[i] != std::round(links[i])) col.Fail("links", std::to_string(links[i]), "link numbers 1 or 2");
    c.links.push_back(static_cast<int>(links[i]) - 1);
  }
  if (c.links.empty()) col.Fail("links", "[]", "at least one link");
  for (const std::string& p : col.GetStringList("profiles", {"step", "ramp", "half_sine", "obstacle"})) {
    c.profiles.push_back(p == "step"        ? SweepProfile::kStep
                         : p == "ramp"      ? SweepProfile::kRamp
                         : p == "half_sine" ? SweepProfile::kHalfSine
                                            : SweepProfile::kObstacle);
  }
  c.draws = col.GetInt("draws", 0, 100000);  // 0: no collision runs (a false-alarm campaign)
  ReadRange(col, "magnitude", 1e-3, 1e4, &c.magnitude_min, &c.magnitude_max);
  ReadRange(col, "point", 0.0, 1.0, &c.point_min, &c.point_max);
  ReadRange(col, "direction_deg", -360.0, 360.0, &c.direction_min_deg, &c.direction_max_deg);
  ReadRange(col, "onset", 0.0, 1e4, &c.onset_min, &c.onset_max);
  if (c.onset_min <= s.calibration.settle) {
    col.Fail("onset", std::to_string(c.onset_min), "onsets after calibration.settle (" +
                                                      std::to_string(s.calibration.settle) + " s, no detection before)");
  }
  c.ramp_time = col.GetDouble("ramp_time", 1e-4, 10.0);
  c.impact_duration = col.GetDouble("impact_duration", 1e-4, 10.0);
  c.window = col.GetDouble("window", 1e-3, 100.0);
  c.settle_estimate = col.GetDouble("settle_estimate", 0.0, 100.0);
  if (c.settle_estimate >= c.window) col.Fail("settle_estimate", std::to_string(c.settle_estimate), "less than window");
  c.obstacle_stiffness = col.GetDoubleOr("obstacle_stiffness", c.obstacle_stiffness, 1.0, 1e12);
  c.obstacle_dissipation = col.GetDoubleOr("obstacle_dissipation", c.obstacle_dissipation, 0.0, 100.0);
  c.obstacle_radius = col.GetDoubleOr("obstacle_radius", c.obstacle_radius, 1e-3, 1.0);
  col.Finish();

  const ConfigNode fa = top.GetChild("false_alarms");
  s.false_alarms.hours_per_arm_sensor = fa.GetDouble("hours_per_arm_sensor", 0.0, 1e4);
  s.false_alarms.run_duration = fa.GetDouble("run_duration", 1.0, 1e5);
  if (s.false_alarms.run_duration <= s.calibration.settle) {
    fa.Fail("run_duration", std::to_string(s.false_alarms.run_duration), "longer than calibration.settle");
  }
  fa.Finish();

  const Eigen::VectorXd rates = top.GetVector("limit_rates_per_hour", -1, 1e-6, 1e7);
  for (Eigen::Index i = 0; i < rates.size(); ++i) {
    if (i > 0 && !(rates[i] < rates[i - 1])) top.Fail("limit_rates_per_hour", std::to_string(rates[i]), "strictly decreasing rates");
    s.limit_rates_per_hour.push_back(rates[i]);
  }
  if (s.limit_rates_per_hour.empty()) top.Fail("limit_rates_per_hour", "[]", "at least one rate");
  top.Finish();
  return s;
}

}  // namespace cdi
