#include "cdi/sweep/sweep_spec.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>
#include <utility>

#include "cdi/common/config.h"
#include "cdi/model/chain_motions.h"
#include "cdi/observer/collision_detector.h"
#include "cdi/sweep/statistical_limit.h"

namespace cdi::sweep {

using common::ConfigNode;
using model::Arm;
using model::ChainData;
using model::ChainModel;
using model::kMaxJoints;
using model::LoadArm;
using model::RandomMinimumJerkMove;
using model::RandomReachableConfiguration;
using model::RandomSinusoid;
using model::ReachOptions;
using model::ReadTrajectory;
using model::Trajectory;
using observer::DistalPoint;
using observer::LoadObserverConfig;
using plant::LoadSensorProfile;
using plant::ParsePlantIntegrator;
using reaction::LoadTrackingGains;
using sim::CalibrationSinusoids;
using sim::CalibrationSpec;
using sim::NullFloor;
using sim::ReachableCalibrationMoves;
using sim::ReachableCalibrationSinusoids;
using sim::RequireCalibratableSensor;
namespace {

std::string Resolve(const std::string& root, const std::string& file) {
  if (file.empty() || file[0] == '/' || root.empty()) return file;
  return root + "/" + file;
}

// A [min, max] pair of numbers within [lo, hi], min ≤ max.
void ReadRange(const ConfigNode& n, const std::string& key, double lo, double hi, double* min, double* max) {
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

std::string ListOf(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// Shortest segment a hit link may have [m]: a force on a link whose distal
// point is at its joint turns nothing but the joint's own axis.
constexpr double kMinSegment = 0.01;

const std::vector<std::string> kFixedMotions{"constant_velocity", "sinusoid", "hold", "min_jerk"};
const std::vector<std::string> kDrawnMotions{"reachable_move", "reachable_hold", "reachable_sinusoid"};

// What a motion drawn for each arm is drawn from (motions[].trajectory).
struct DrawnMotionSpec {
  std::string type;  // reachable_move, reachable_hold or reachable_sinusoid
  std::uint64_t seed = 0;
  double speed_fraction = 0.3, min_move_time = 1.0, dwell = 0.25;             // reachable_move (speed: sinusoid too)
  double amplitude_fraction = 0.1, min_frequency = 0.0, max_frequency = 0.0;  // reachable_sinusoid
};

// The motion `d` draws for one spatial arm (model/chain_motions.h).
Trajectory DrawMotion(const DrawnMotionSpec& d, const Arm& arm) {
  const ChainModel model(arm.chain);
  ChainData data(model);
  std::mt19937_64 rng(d.seed);
  if (d.type == "reachable_move") {
    return RandomMinimumJerkMove(model, data, rng, ReachOptions{}, d.speed_fraction, d.min_move_time, d.dwell);
  }
  if (d.type == "reachable_sinusoid") {
    return RandomSinusoid(model, data, rng, ReachOptions{}, d.amplitude_fraction, d.min_frequency, d.max_frequency,
                          d.speed_fraction);
  }
  Trajectory hold;
  hold.kind = Trajectory::Kind::kHold;
  hold.q0 = RandomReachableConfiguration(model, data, rng, ReachOptions{});
  return hold;
}

}  // namespace

const char* SweepProfileName(SweepProfile p) {
  switch (p) {
    case SweepProfile::kStep:
      return "step";
    case SweepProfile::kRamp:
      return "ramp";
    case SweepProfile::kHalfSine:
      return "half_sine";
    case SweepProfile::kObstacle:
      return "obstacle";
    case SweepProfile::kPush:
      return "push";
    case SweepProfile::kClamp:
      return "clamp";
  }
  return "?";
}

bool IsSlowProfile(SweepProfile p) { return p == SweepProfile::kPush || p == SweepProfile::kClamp; }

double ProfileWindow(const SweepCollisions& c, SweepProfile p) {
  switch (p) {
    case SweepProfile::kPush:
      return c.push_rise_time + c.window;
    case SweepProfile::kClamp:
      return c.clamp_rise_time + c.window;
    default:
      return c.window;
  }
}

CalibrationSpec ArmCalibration(const SweepSpec& spec, int arm) {
  const SweepArm& a = spec.arms.at(static_cast<std::size_t>(arm));
  CalibrationSpec c = spec.calibration;
  if (a.arm.is_planar()) return c;
  c.speeds.clear();
  c.reversal_motions = a.calibration_moves;
  return c;
}

SweepSpec LoadSweepSpec(const std::string& path, const std::string& root) {
  const ConfigNode top = ConfigNode::LoadFile(path);
  SweepSpec s;
  s.file = path;
  auto read_file = [&s](const std::string& file) {
    const auto& files = s.input_files;
    if (std::find(files.begin(), files.end(), file) == files.end()) s.input_files.push_back(file);
    return file;
  };
  read_file(path);
  s.name = top.GetString("name");
  s.seed = static_cast<std::uint64_t>(top.GetInt("seed", 0, 2147483647));

  const ConfigNode plant = top.GetChild("plant");
  s.plant.integrator =
      ParsePlantIntegrator(plant.GetString("integrator", {"rk-merson", "rk3", "rk2", "semi-explicit-euler2"}));
  s.plant.accuracy = plant.GetDouble("accuracy", 1e-12, 1e-2);
  s.plant.control_period = plant.GetDoubleOr("control_period", 1e-3, 1e-5, 0.1);
  plant.Finish();

  const std::string controller = top.GetString("controller");
  std::vector<ConfigNode> arm_nodes;
  std::vector<std::vector<int>> own_links;
  for (const ConfigNode& a : top.GetChildList("arms", 1)) {
    const std::size_t i = arm_nodes.size();
    arm_nodes.push_back(a);
    own_links.emplace_back();
    SweepArm arm;
    arm.name = a.GetString("name");
    arm.file = a.GetString("file");
    const std::string arm_controller = a.GetStringOr("controller", controller);
    if (a.Has("links")) {
      const Eigen::VectorXd l = a.GetVector("links", -1, 1.0, kMaxJoints);
      for (Eigen::Index k = 0; k < l.size(); ++k) own_links[i].push_back(static_cast<int>(l[k]));
      if (own_links[i].empty()) a.Fail("links", "[]", "at least one link");
    }
    a.Finish();
    arm.arm = LoadArm(read_file(Resolve(root, arm.file)));
    arm.tracking = LoadTrackingGains(read_file(Resolve(root, arm_controller)), arm.arm);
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

  std::vector<std::pair<ConfigNode, std::uint64_t>> drawn_seeds;  // motions drawn from a seed
  for (const ConfigNode& m : top.GetChildList("motions", 1)) {
    SweepMotion motion;
    motion.name = m.GetString("name");
    const ConfigNode t = m.GetChild("trajectory");
    std::vector<std::string> types = kFixedMotions;
    types.insert(types.end(), kDrawnMotions.begin(), kDrawnMotions.end());
    const std::string type = t.GetString("type", types);
    const bool drawn = type.rfind("reachable_", 0) == 0;
    DrawnMotionSpec d;
    if (drawn) {
      d.type = type;
      d.seed = static_cast<std::uint64_t>(t.GetInt("seed", 0, 2147483647));
      d.speed_fraction = t.GetDoubleOr("speed_fraction", 0.3, 1e-3, 1.0);
      if (type == "reachable_move") {
        d.min_move_time = t.GetDoubleOr("min_move_time", 1.0, 1e-2, 1e3);
        d.dwell = t.GetDoubleOr("dwell", 0.25, 0.0, 1e3);
      } else if (type == "reachable_sinusoid") {
        d.amplitude_fraction = t.GetDoubleOr("amplitude_fraction", 0.1, 1e-3, 0.5);
        ReadRange(t, "frequency", 1e-3, 10.0, &d.min_frequency, &d.max_frequency);
      }
      drawn_seeds.emplace_back(t, d.seed);
    }
    for (const SweepArm& arm : s.arms) {
      if (drawn && arm.arm.is_planar()) {
        t.Fail("type", type,
               "a motion with joint values (" + ListOf(kFixedMotions) + ") for the planar arm '" + arm.name +
                   "' (it has no joint limits to draw in)");
      }
      if (!drawn && arm.arm.num_joints() != s.arms.front().arm.num_joints()) {
        t.Fail("type", type,
               "a motion drawn for each arm (" + ListOf(kDrawnMotions) + "): the arms '" + s.arms.front().name +
                   "' and '" + arm.name + "' have " + std::to_string(s.arms.front().arm.num_joints()) + " and " +
                   std::to_string(arm.arm.num_joints()) + " joints");
      }
      motion.per_arm.push_back(drawn ? DrawMotion(d, arm.arm) : ReadTrajectory(t, arm.arm.num_joints()));
    }
    t.Finish();
    motion.kind = motion.per_arm.front().kind;
    m.Finish();
    s.motions.push_back(motion);
  }
  CheckUnique(top, "motions", s.motions);

  for (const ConfigNode& m : top.GetChildList("sensors", 1)) {
    SweepSensor sensor;
    sensor.name = m.GetString("name");
    sensor.file = m.GetString("file");
    sensor.detector_noise_from_profile =
        m.GetStringOr("detector_noise", "detectors", {"detectors", "profile"}) == "profile";
    sensor.profile = LoadSensorProfile(read_file(Resolve(root, sensor.file)));
    if (sensor.detector_noise_from_profile && !(EncoderNoiseStd(sensor.profile) > 0.0)) {
      m.Fail("detector_noise", "profile",
             "'detectors' for a sensor without noise or quantization (" + Resolve(root, sensor.file) + ")");
    }
    m.Finish();
    // Every sweep calibrates a threshold per sensor: refused at plan time.
    RequireCalibratableSensor(sensor.profile,
                              Resolve(root, sensor.file) + " (sensor '" + sensor.name + "' of " + path + ")");
    s.sensors.push_back(sensor);
  }
  CheckUnique(top, "sensors", s.sensors);

  const ConfigNode det = top.GetChild("detectors");
  for (const ConfigNode& d : det.GetChildList("observers", 1)) {
    const std::string file = d.GetString("file");
    d.Finish();
    s.detector_files.push_back(file);
    read_file(Resolve(root, file));
    for (SweepArm& arm : s.arms) arm.detectors.push_back(LoadObserverConfig(Resolve(root, file), arm.arm.num_joints()));
  }
  s.detectors = s.arms.front().detectors;
  CheckUnique(det, "observers", s.detectors);
  const Eigen::VectorXd scales = det.GetVector("threshold_scales", -1, 0.05, 100.0);
  if (scales.size() == 0) det.Fail("threshold_scales", "[]", "at least one scale");
  for (Eigen::Index i = 0; i < scales.size(); ++i) {
    if (i > 0 && !(scales[i] > scales[i - 1]))
      det.Fail("threshold_scales", std::to_string(scales[i]), "strictly increasing scales");
    s.threshold_scales.push_back(scales[i]);
  }
  det.Finish();

  const ConfigNode cal = top.GetChild("calibration");
  bool planar = false, spatial = false;
  for (const SweepArm& arm : s.arms) (arm.arm.is_planar() ? planar : spatial) = true;
  s.calibration.speeds.clear();
  if (planar || cal.Has("speeds")) {
    const Eigen::VectorXd speeds = cal.GetVector("speeds", -1, 0.0, 50.0);
    s.calibration.speeds.assign(speeds.data(), speeds.data() + speeds.size());
    if (planar && s.calibration.speeds.empty())
      cal.Fail("speeds", "[]", "at least one speed (the planar arms' calibration)");
  }
  const Eigen::VectorXd seeds = cal.GetVector("seeds", -1, 0.0, 2147483647.0);
  s.calibration.seeds.clear();
  for (Eigen::Index i = 0; i < seeds.size(); ++i) s.calibration.seeds.push_back(static_cast<std::uint64_t>(seeds[i]));
  if (s.calibration.seeds.empty()) cal.Fail("seeds", "[]", "at least one seed");
  if (spatial) {
    const ConfigNode moves = cal.GetChild("moves");
    s.calibration_moves.count = moves.GetInt("count", 1, 1000);
    s.calibration_moves.seed = static_cast<std::uint64_t>(moves.GetInt("seed", 0, 2147483647));
    s.calibration_moves.speed_fraction = moves.GetDoubleOr("speed_fraction", 0.3, 1e-3, 1.0);
    moves.Finish();
    if (cal.Has("sinusoids")) {
      const ConfigNode sin = cal.GetChild("sinusoids");
      CalibrationSinusoids& cs = s.calibration_sinusoids;
      cs.count = sin.GetInt("count", 0, 1000);
      cs.seed = static_cast<std::uint64_t>(sin.GetInt("seed", 0, 2147483647));
      cs.amplitude_fraction = sin.GetDoubleOr("amplitude_fraction", cs.amplitude_fraction, 1e-3, 0.5);
      if (sin.Has("frequency")) {
        const Eigen::VectorXd f = sin.GetVector("frequency", 2, 1e-3, 100.0);
        if (!(f[1] >= f[0])) sin.Fail("frequency", std::to_string(f[1]), "[low, high] with high >= low [Hz]");
        cs.min_frequency = f[0];
        cs.max_frequency = f[1];
      }
      cs.speed_fraction = sin.GetDoubleOr("speed_fraction", cs.speed_fraction, 1e-3, 1.0);
      sin.Finish();
    }
  }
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
    if (!planar)
      cal.Fail("reversal_motions", "(a list)",
               "none without a planar arm (the spatial arms calibrate on calibration.moves)");
    for (const ConfigNode& m : cal.GetChildList("reversal_motions", 1)) {
      s.calibration.reversal_motions.push_back(ReadTrajectory(m, 2));
      m.Finish();
    }
  }
  cal.Finish();
  const SweepCalibrationMoves& moves = s.calibration_moves;
  const CalibrationSinusoids& sinusoids = s.calibration_sinusoids;
  for (const auto& [node, seed] : drawn_seeds) {
    if (!spatial) continue;
    for (const auto& [key, first, count] :
         {std::tuple<const char*, std::uint64_t, int>{"moves", moves.seed, moves.count},
          {"sinusoids", sinusoids.seed, sinusoids.count}}) {
      if (seed >= first && seed < first + static_cast<std::uint64_t>(count)) {
        node.Fail("seed", std::to_string(seed),
                  std::string("a seed outside calibration.") + key + "' " + std::to_string(first) + ".." +
                      std::to_string(first + static_cast<std::uint64_t>(count) - 1) +
                      " (a motion the calibration never saw)");
      }
    }
  }
  // Per arm: a planar arm runs the speeds and the reversal motions, a spatial
  // arm its reachable moves, drawn from seeds no evaluation motion uses.
  for (SweepArm& arm : s.arms) {
    if (arm.arm.is_planar()) continue;
    arm.calibration_moves = ReachableCalibrationMoves(arm.arm, s.calibration_moves.count, s.calibration_moves.seed,
                                                      s.calibration_moves.speed_fraction);
    for (Trajectory& t : ReachableCalibrationSinusoids(arm.arm, s.calibration_sinusoids)) {
      arm.calibration_moves.push_back(std::move(t));
    }
  }

  const ConfigNode col = top.GetChild("collisions");
  SweepCollisions& c = s.collisions;
  const Eigen::VectorXd links = col.GetVector("links", -1, 1.0, kMaxJoints);
  for (Eigen::Index i = 0; i < links.size(); ++i) {
    if (links[i] != std::round(links[i]))
      col.Fail("links", std::to_string(links[i]), "link numbers (1-based integers)");
    c.links.push_back(static_cast<int>(links[i]) - 1);
  }
  if (c.links.empty()) col.Fail("links", "[]", "at least one link");
  for (const std::string& p :
       col.GetStringList("profiles", {"step", "ramp", "half_sine", "obstacle", "push", "clamp"})) {
    c.profiles.push_back(p == "step"        ? SweepProfile::kStep
                         : p == "ramp"      ? SweepProfile::kRamp
                         : p == "half_sine" ? SweepProfile::kHalfSine
                         : p == "obstacle"  ? SweepProfile::kObstacle
                         : p == "push"      ? SweepProfile::kPush
                                            : SweepProfile::kClamp);
  }
  for (std::size_t i = 0; i < s.arms.size(); ++i) {
    SweepArm& arm = s.arms[i];
    const ConfigNode& node = arm_nodes[i];
    const bool own = !own_links[i].empty();
    arm.links = c.links;
    if (own) {
      arm.links.clear();
      for (int l : own_links[i]) arm.links.push_back(l - 1);
    }
    for (int l : arm.links) {
      const std::string value = std::to_string(l + 1);
      if (l + 1 > arm.arm.num_joints()) {
        (own ? node : col)
            .Fail("links", value,
                  "links 1.." + std::to_string(arm.arm.num_joints()) + " of the arm '" + arm.name +
                      "' (give the arm its own links)");
      }
      const bool obstacle =
          std::find(c.profiles.begin(), c.profiles.end(), SweepProfile::kObstacle) != c.profiles.end() ||
          std::find(c.profiles.begin(), c.profiles.end(), SweepProfile::kClamp) != c.profiles.end();
      if (obstacle && !arm.arm.is_planar() && arm.arm.chain.joints[static_cast<std::size_t>(l)].collision.empty()) {
        (own ? node : col)
            .Fail("links", value,
                  "a link of the arm '" + arm.name +
                      "' with collision spheres (the obstacle profile's ball touches them)");
      }
      if (DistalPoint(arm.arm.chain, l).norm() < kMinSegment) {
        (own ? node : col)
            .Fail("links", value,
                  "a link of the arm '" + arm.name + "' whose distal point is at least " + std::to_string(kMinSegment) +
                      " m from its joint (a force on this one turns little but its own axis)");
      }
    }
  }
  c.draws = col.GetInt("draws", 0, 100000);  // 0: no collision runs (a false-alarm campaign)
  ReadRange(col, "magnitude", 1e-3, 1e4, &c.magnitude_min, &c.magnitude_max);
  ReadRange(col, "point", 0.0, 1.0, &c.point_min, &c.point_max);
  ReadRange(col, "direction_deg", -360.0, 360.0, &c.direction_min_deg, &c.direction_max_deg);
  ReadRange(col, "onset", 0.0, 1e4, &c.onset_min, &c.onset_max);
  if (c.onset_min <= s.calibration.settle) {
    col.Fail("onset", std::to_string(c.onset_min),
             "onsets after calibration.settle (" + std::to_string(s.calibration.settle) + " s, no detection before)");
  }
  c.ramp_time = col.GetDouble("ramp_time", 1e-4, 10.0);
  c.impact_duration = col.GetDouble("impact_duration", 1e-4, 10.0);
  c.window = col.GetDouble("window", 1e-3, 100.0);
  c.settle_estimate = col.GetDouble("settle_estimate", 0.0, 100.0);
  if (c.settle_estimate >= c.window) col.Fail("settle_estimate", std::to_string(c.settle_estimate), "less than window");
  c.obstacle_stiffness = col.GetDoubleOr("obstacle_stiffness", c.obstacle_stiffness, 1.0, 1e12);
  c.obstacle_dissipation = col.GetDoubleOr("obstacle_dissipation", c.obstacle_dissipation, 0.0, 100.0);
  c.obstacle_radius = col.GetDoubleOr("obstacle_radius", c.obstacle_radius, 1e-3, 1.0);
  c.obstacle_ball_radius = col.GetDoubleOr("obstacle_ball_radius", c.obstacle_ball_radius, 1e-3, 1.0);
  c.push_rise_time = col.GetDoubleOr("push_rise_time", c.push_rise_time, 0.05, 10.0);
  c.clamp_rise_time = col.GetDoubleOr("clamp_rise_time", c.clamp_rise_time, 0.05, 10.0);
  c.push_magnitude_min = c.magnitude_min;
  c.push_magnitude_max = c.magnitude_max;
  if (col.Has("push_magnitude")) {
    ReadRange(col, "push_magnitude", 1e-3, 1e4, &c.push_magnitude_min, &c.push_magnitude_max);
  }
  col.Finish();

  if (top.Has("isolation")) {
    const ConfigNode iso = top.GetChild("isolation");
    s.isolation.refine_persistence_samples = iso.GetInt("refine_persistence_samples", 1, 100000);
    s.isolation.episode_gap_samples = iso.GetInt("episode_gap_samples", 1, 100000);
    iso.Finish();
  }

  const ConfigNode fa = top.GetChild("false_alarms");
  s.false_alarms.hours_per_arm_sensor = fa.GetDouble("hours_per_arm_sensor", 0.0, 1e4);
  s.false_alarms.run_duration = fa.GetDouble("run_duration", 1.0, 1e5);
  if (s.false_alarms.run_duration <= s.calibration.settle) {
    fa.Fail("run_duration", std::to_string(s.false_alarms.run_duration), "longer than calibration.settle");
  }
  fa.Finish();

  const Eigen::VectorXd rates = top.GetVector("limit_rates_per_hour", -1, 1e-6, 1e7);
  for (Eigen::Index i = 0; i < rates.size(); ++i) {
    if (i > 0 && !(rates[i] < rates[i - 1]))
      top.Fail("limit_rates_per_hour", std::to_string(rates[i]), "strictly decreasing rates");
    s.limit_rates_per_hour.push_back(rates[i]);
  }
  if (s.limit_rates_per_hour.empty()) top.Fail("limit_rates_per_hour", "[]", "at least one rate");
  top.Finish();
  return s;
}

}  // namespace cdi::sweep
