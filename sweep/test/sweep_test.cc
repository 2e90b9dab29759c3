// The sweep file's validation, the plan's determinism and seeds, and one
// collision case end to end in process.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "cdi/common/config.h"
#include "cdi/sim/closed_loop.h"
#include "cdi/sweep/sweep_runner.h"
#include "test_files.h"

namespace cdi::sweep {

using common::ConfigError;
using model::Trajectory;
using observer::ObserverConfig;
using observer::ObserverKind;
namespace {

std::string Quick() { return test::ReadSourceFile("config/sweeps/quick.yaml"); }

TEST(SweepSpec, ShippedSweepsLoad) {
  for (const char* name : {"quick", "full"}) {
    const SweepSpec s = LoadSweepSpec(std::string(CDI_SOURCE_DIR) + "/config/sweeps/" + name + ".yaml", CDI_SOURCE_DIR);
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.arms.size(), 2u);
    EXPECT_EQ(s.sensors.size(), 3u);
    EXPECT_GE(s.false_alarms.hours_per_arm_sensor, std::string(name) == "full" ? 1.0 : 0.0);
  }
}

// Every sweep file shipped in config/sweeps loads, is named after its file
// and plans collision cases and collision-free runs.
TEST(SweepSpec, EveryShippedSweepFileLoadsAndPlans) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(CDI_SOURCE_DIR) + "/config/sweeps")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    ++files;
    const SweepSpec s = LoadSweepSpec(entry.path().string(), CDI_SOURCE_DIR);
    EXPECT_EQ(s.name, entry.path().stem().string());
    EXPECT_FALSE(s.arms.empty());
    std::size_t free_runs = 0;
    for (const SweepItem& it : PlanSweep(s)) free_runs += it.kind == SweepItem::Kind::kFree ? 1 : 0;
    EXPECT_GT(free_runs, 0u);
  }
  EXPECT_GE(files, 10);
}

// The false-alarm and calibration-accuracy campaigns: collision-free only,
// at least 10 simulated hours per arm × sensor, every motion unlike any the
// calibration runs (no constant speed, no reversal motion of the calibration),
// calibrated for the rate each campaign measures.
TEST(SweepSpec, CampaignsAreCollisionFreeTenHoursOnUnseenMotions) {
  const struct {
    const char* name;
    double target;
  } campaigns[] = {{"false_alarms", 1.0}, {"calibration_10", 10.0}, {"calibration_100", 100.0}};
  for (const auto& c : campaigns) {
    SCOPED_TRACE(c.name);
    const SweepSpec s =
        LoadSweepSpec(std::string(CDI_SOURCE_DIR) + "/config/sweeps/" + c.name + ".yaml", CDI_SOURCE_DIR);
    EXPECT_EQ(s.name, c.name);
    EXPECT_EQ(s.calibration.target_rate_per_hour, c.target);
    EXPECT_GE(s.false_alarms.hours_per_arm_sensor, 10.0);
    EXPECT_EQ(s.arms.size(), 2u);
    for (const SweepMotion& m : s.motions) {
      SCOPED_TRACE(m.name);
      EXPECT_NE(m.kind, Trajectory::Kind::kConstantVelocity);
      for (std::size_t a = 0; a < s.arms.size(); ++a) {
        const Trajectory& t = m.per_arm[a];
        for (const Trajectory& r : ArmCalibration(s, static_cast<int>(a)).reversal_motions) {
          EXPECT_FALSE(t.kind == r.kind && t.q0 == r.q0 && t.amplitude == r.amplitude && t.frequency == r.frequency);
        }
      }
    }
    const std::vector<SweepItem> plan = PlanSweep(s);
    std::vector<double> hours(s.arms.size() * s.sensors.size(), 0.0);
    for (const SweepItem& it : plan) {
      ASSERT_EQ(it.kind, SweepItem::Kind::kFree);
      ASSERT_TRUE(it.sensor.has_value());
      hours[static_cast<std::size_t>(it.arm) * s.sensors.size() + static_cast<std::size_t>(*it.sensor)] +=
          (it.duration - s.calibration.settle) / 3600.0;  // the exposure after the hold-off
    }
    for (double h : hours) EXPECT_GE(h, 10.0);
  }
}

TEST(SweepSpec, ErrorsNameFileKeyValueAndExpectation) {
  struct Case {
    const char* from;
    const char* to;
    const char* key;
    const char* value;
    const char* expected;
  };
  const Case cases[] = {
      {"profiles: [step, ramp, half_sine, obstacle, push, clamp]", "profiles: [step, bump]", "collisions.profiles[1]",
       "bump", "one of {step, ramp, half_sine, obstacle, push, clamp}"},
      {"push_rise_time: 1.0", "push_rise_time: 0.01", "collisions.push_rise_time", "0.01", "a number in [0.05, 10]"},
      {"clamp_rise_time: 1.0", "clamp_rise_time: 12", "collisions.clamp_rise_time", "12", "a number in [0.05, 10]"},
      {"clamp_rise_time: 1.0", "clamp_rise_time: 1.0\n  push_magnitude: [5.0, 1.0]", "collisions.push_magnitude",
       "5.000000 > 1.000000", "[min, max] with min <= max"},
      {"onset: [2.0, 4.0]", "onset: [1.0, 4.0]", "collisions.onset", "1.000000", "onsets after calibration.settle"},
      {"draws: 2", "draws: -1", "collisions.draws", "-1", "an integer in [0, 100000]"},
      {"threshold_scales: [0.7, 0.85, 1.0, 1.25, 1.6]", "threshold_scales: [1.0, 0.7]", "detectors.threshold_scales",
       "0.7", "strictly increasing"},
      {"hours_per_arm_sensor: 0.1", "hours_per_arm_sensor: 0.1\n  runs: 3", "false_alarms.runs", "", "unknown key"},
      {"target_rate_per_hour: 1.0", "target_rates_per_hour: [10.0, 1.0]", "calibration.target_rates_per_hour",
       "1.000000", "strictly increasing rates"},
      {"target_rate_per_hour: 1.0", "target_rates_per_hour: []", "calibration.target_rates_per_hour", "[]",
       "at least one rate"},
      {"target_rate_per_hour: 1.0", "target_rate_per_hour: 1.0\n  target_rates_per_hour: [1.0, 10.0]",
       "calibration.target_rate_per_hour", "1.000000", "not both"},
      {"identify_model: true", "identify_model: true\n  null_floor: sometimes", "calibration.null_floor", "sometimes",
       "one of {samples, episodes}"},
      {"file: config/sensors/low_cost.yaml}", "file: config/sensors/low_cost.yaml, detector_noise: guess}",
       "sensors[2].detector_noise", "guess", "one of {detectors, profile}"},
      {"file: config/sensors/ideal.yaml}", "file: config/sensors/ideal.yaml, detector_noise: profile}",
       "sensors[0].detector_noise", "profile", "'detectors' for a sensor without noise or quantization"},
  };
  for (const Case& c : cases) {
    const std::string path = test::WriteTempFile(test::ReplaceOnce(Quick(), c.from, c.to), "bad_sweep.yaml");
    try {
      LoadSweepSpec(path, CDI_SOURCE_DIR);
      ADD_FAILURE() << "accepted: " << c.to;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(c.key), std::string::npos) << what;
      EXPECT_NE(what.find(c.value), std::string::npos) << what;
      EXPECT_NE(what.find(c.expected), std::string::npos) << what;
    }
  }
}

// `detector_noise: profile`: the GLR assumes the sensor's reading noise
// σ = √(σ_n² + δ²/12) and the Kalman peer its differenced velocity's
// √2·σ/Δt (the 14-bit encoder: δ = 2π/16384, σ_n = 10 µrad, Δt = 1 ms); the
// other sensors and the band detectors keep their files' settings.
TEST(SweepSpec, DetectorNoiseFromTheProfileSetsTheGlrAndKalmanNoise) {
  const std::string path =
      test::WriteTempFile(test::ReplaceOnce(Quick(), "file: config/sensors/low_cost.yaml}",
                                            "file: config/sensors/low_cost.yaml, detector_noise: profile}"),
                          "noise_sweep.yaml");
  const SweepSpec s = LoadSweepSpec(path, CDI_SOURCE_DIR);
  ASSERT_EQ(s.sensors.size(), 3u);
  EXPECT_FALSE(s.sensors[1].detector_noise_from_profile);
  EXPECT_TRUE(s.sensors[2].detector_noise_from_profile);
  const double delta = 2.0 * M_PI / 16384.0, sigma = std::sqrt(1e-10 + delta * delta / 12.0);
  const std::vector<ObserverConfig> files = ItemDetectors(s, 0, 0, 1), low_cost = ItemDetectors(s, 0, 0, 2);
  ASSERT_EQ(files.size(), low_cost.size());
  int glr = 0, kalman = 0;
  for (std::size_t d = 0; d < files.size(); ++d) {
    const ObserverKind kind = files[d].gains.kind;
    if (kind == ObserverKind::kMomentumGlr) {
      ++glr;
      EXPECT_EQ(files[d].glr.noise_std, 8.5e-6);  // config/observers/momentum_glr.yaml and _ramp.yaml
      EXPECT_NEAR(low_cost[d].glr.noise_std, sigma, 1e-12);
    }
    if (kind == ObserverKind::kKalman) {
      ++kalman;
      EXPECT_EQ(files[d].kalman.velocity_noise_std, 0.012);  // config/observers/kalman.yaml
      EXPECT_NEAR(low_cost[d].kalman.velocity_noise_std, std::sqrt(2.0) * sigma / 1e-3, 1e-9);
    }
    EXPECT_EQ(low_cost[d].gains.k1, files[d].gains.k1);
    EXPECT_EQ(low_cost[d].model_mass_scale, files[d].model_mass_scale);
  }
  EXPECT_EQ(glr, 2);  // momentum_glr and momentum_glr_ramp
  EXPECT_EQ(kalman, 1);
}

TEST(SweepPlan, IsDeterministicCoversTheAxesAndNeverUsesCalibrationSeeds) {
  const SweepSpec s = LoadSweepSpec(std::string(CDI_SOURCE_DIR) + "/config/sweeps/quick.yaml", CDI_SOURCE_DIR);
  const std::vector<SweepItem> a = PlanSweep(s), b = PlanSweep(s);
  ASSERT_EQ(a.size(), b.size());
  std::size_t hits = 0, obstacles = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].index, i);
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].onset, b[i].onset);
    EXPECT_EQ(a[i].magnitude, b[i].magnitude);
    for (auto c : s.calibration.seeds) EXPECT_NE(a[i].seed, c);
    if (a[i].kind != SweepItem::Kind::kCollision) continue;
    ++hits;
    obstacles += a[i].profile == SweepProfile::kObstacle;
    EXPECT_GE(a[i].magnitude, s.collisions.magnitude_min);
    EXPECT_LE(a[i].magnitude, s.collisions.magnitude_max);
    EXPECT_GE(a[i].onset, s.collisions.onset_min);
    EXPECT_LE(a[i].onset, s.collisions.onset_max);
    EXPECT_NE(
        s.motions[static_cast<std::size_t>(a[i].motion)].name == "hold" && a[i].profile == SweepProfile::kObstacle,
        true);  // nothing runs into an obstacle while holding still
  }
  // arms × model errors × motions × (profiles × links × draws), less the held obstacle and clamp cases.
  EXPECT_EQ(hits, 2u * 1 * 4 * 6 * 2 * 2 - 2 * 2 * 2 * 2);
  EXPECT_EQ(obstacles, 2u * 3 * 2 * 2);
}

// The slow contacts' keys: optional, with their defaults; push_magnitude
// replaces `magnitude` for push and clamp only.
TEST(SweepSpec, SlowContactKeysHaveDefaultsAndPushMagnitudeIsTheirsAlone) {
  std::string text = test::ReplaceOnce(Quick(), "  push_rise_time: 1.0", "");
  text = test::ReplaceOnce(text, "  clamp_rise_time: 1.0", "");
  const SweepSpec d = LoadSweepSpec(test::WriteTempFile(text, "defaults.yaml"), CDI_SOURCE_DIR);
  EXPECT_EQ(d.collisions.push_rise_time, 1.0);
  EXPECT_EQ(d.collisions.clamp_rise_time, 1.0);
  EXPECT_EQ(d.collisions.push_magnitude_min, d.collisions.magnitude_min);
  EXPECT_EQ(d.collisions.push_magnitude_max, d.collisions.magnitude_max);
  EXPECT_EQ(ProfileWindow(d.collisions, SweepProfile::kPush), 1.0 + d.collisions.window);
  EXPECT_EQ(ProfileWindow(d.collisions, SweepProfile::kClamp), 1.0 + d.collisions.window);
  EXPECT_EQ(ProfileWindow(d.collisions, SweepProfile::kStep), d.collisions.window);
  text = test::ReplaceOnce(Quick(), "push_rise_time: 1.0", "push_rise_time: 0.4\n  push_magnitude: [20.0, 30.0]");
  text = test::ReplaceOnce(text, "clamp_rise_time: 1.0", "clamp_rise_time: 2.5");
  const SweepSpec s = LoadSweepSpec(test::WriteTempFile(text, "slow.yaml"), CDI_SOURCE_DIR);
  EXPECT_EQ(s.collisions.push_rise_time, 0.4);
  EXPECT_EQ(s.collisions.clamp_rise_time, 2.5);
  EXPECT_EQ(ProfileWindow(s.collisions, SweepProfile::kPush), 0.4 + s.collisions.window);
  EXPECT_EQ(ProfileWindow(s.collisions, SweepProfile::kClamp), 2.5 + s.collisions.window);
  std::size_t slow = 0;
  for (const SweepItem& it : PlanSweep(s)) {
    if (it.kind != SweepItem::Kind::kCollision) continue;
    SCOPED_TRACE(it.index);
    const bool is_slow = IsSlowProfile(it.profile);
    slow += is_slow;
    EXPECT_GE(it.magnitude, is_slow ? 20.0 : s.collisions.magnitude_min);
    EXPECT_LE(it.magnitude, is_slow ? 30.0 : s.collisions.magnitude_max);
    const double margin = it.profile == SweepProfile::kClamp ? 0.25 : 0.0;  // for the clamp's contact to start
    EXPECT_NEAR(it.duration, it.onset + ProfileWindow(s.collisions, it.profile) + margin, 0.5e-3 + 1e-12);
  }
  EXPECT_EQ(slow, 2u * 4 * 2 * 2 + 2u * 3 * 2 * 2);  // push on every motion, clamp on the moving ones
}

// The slow contacts are appended: the plan of a sweep without them is the
// start of the plan with them, item for item (seed, draw, duration), every
// item after it is a push or a clamp, and a push is the plant's ramp of
// push_rise_time at the drawn magnitude.
TEST(SweepPlan, SlowContactsFollowEveryOtherItemAndLeaveTheirSeeds) {
  const SweepSpec with = LoadSweepSpec(std::string(CDI_SOURCE_DIR) + "/config/sweeps/quick.yaml", CDI_SOURCE_DIR);
  SweepSpec without = with;
  without.collisions.profiles = {SweepProfile::kStep, SweepProfile::kRamp, SweepProfile::kHalfSine,
                                 SweepProfile::kObstacle};
  const std::vector<SweepItem> a = PlanSweep(without), b = PlanSweep(with);
  ASSERT_GT(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(a[i].kind, b[i].kind);
    EXPECT_EQ(a[i].profile, b[i].profile);
    EXPECT_EQ(a[i].arm, b[i].arm);
    EXPECT_EQ(a[i].motion, b[i].motion);
    EXPECT_EQ(a[i].link, b[i].link);
    EXPECT_EQ(a[i].draw, b[i].draw);
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].onset, b[i].onset);
    EXPECT_EQ(a[i].magnitude, b[i].magnitude);
    EXPECT_EQ(a[i].duration, b[i].duration);
    EXPECT_FALSE(IsSlowProfile(b[i].profile));
  }
  EXPECT_EQ(a.back().kind, SweepItem::Kind::kFree);
  std::size_t pushes = 0, clamps = 0;
  for (std::size_t i = a.size(); i < b.size(); ++i) {
    SCOPED_TRACE(i);
    const SweepItem& it = b[i];
    ASSERT_EQ(it.kind, SweepItem::Kind::kCollision);
    ASSERT_TRUE(IsSlowProfile(it.profile));
    EXPECT_EQ(it.index, i);
    const plant::Scenario sc = ItemScenario(with, it);
    if (it.profile == SweepProfile::kClamp) {
      ++clamps;
      EXPECT_NE(with.motions[static_cast<std::size_t>(it.motion)].kind, Trajectory::Kind::kHold);
      EXPECT_TRUE(sc.has_obstacle);
      EXPECT_TRUE(sc.forces.empty());
      EXPECT_EQ(sc.trajectory.kind, Trajectory::Kind::kConstantVelocity);
      continue;
    }
    ++pushes;
    ASSERT_EQ(sc.forces.size(), 1u);
    EXPECT_EQ(sc.forces[0].profile, plant::ForceProfile::kRamp);
    EXPECT_EQ(sc.forces[0].rise_time, 1.0);
    EXPECT_NEAR(sc.forces[0].vector.norm(), it.magnitude, 1e-12 * it.magnitude);
    EXPECT_NEAR(sc.forces[0].Magnitude(it.onset + 0.5), 0.5, 1e-12);  // half-way up
    EXPECT_EQ(sc.forces[0].Magnitude(it.onset + 1.2), 1.0);           // holding
  }
  EXPECT_EQ(pushes, 2u * 4 * 2 * 2);
  EXPECT_EQ(clamps, 2u * 3 * 2 * 2);
}

TEST(SweepRun, MovingInObstacleIsHitAtItsOnsetAndTheLimitPrecedesNoDetection) {
  // One obstacle case on the rigid arm, ideal and realistic sensors: the
  // contact starts within a sample of the drawn onset (the wall appears
  // touching the sphere), and the second-order observer's delay is not
  // below the limit.
  const SweepSpec s = LoadSweepSpec(std::string(CDI_SOURCE_DIR) + "/config/sweeps/quick.yaml", CDI_SOURCE_DIR);
  const std::vector<SweepItem> plan = PlanSweep(s);
  const SweepItem* it = nullptr;
  for (const SweepItem& i : plan) {
    if (i.kind == SweepItem::Kind::kCollision && i.profile == SweepProfile::kObstacle && i.arm == 0) {
      it = &i;
      break;
    }
  }
  ASSERT_NE(it, nullptr);
  SweepSpec one = s;
  one.sensors.resize(2);  // ideal, realistic
  one.calibration.speeds = {2.0};
  double sim = 0;
  const SweepThresholds th = CalibrateSweep(one, 2, &sim);
  const std::vector<SweepRow> rows = RunItem(one, th, *it, &sim);
  ASSERT_EQ(rows.size(), 2 * one.detectors.size() * one.threshold_scales.size());
  for (const SweepRow& r : rows) {
    ASSERT_TRUE(r.onset.has_value());
    EXPECT_NEAR(*r.onset, it->onset, 1.5e-3);
    if (one.detectors[static_cast<std::size_t>(r.detector)].name == "second_order" && r.detected && r.limit[0]) {
      ASSERT_TRUE(r.delay.has_value());
      EXPECT_GE(*r.delay + 1e-12, *r.limit[0]);
    }
    // Every detector's band is finite on every sample after its hold-off:
    // armed throughout.
    ASSERT_TRUE(r.armed_fraction.has_value());
    EXPECT_EQ(*r.armed_fraction, 1.0) << one.detectors[static_cast<std::size_t>(r.detector)].name;
  }
  // A band with an infinite edge never arms its detector (the first, a band
  // detector: the GLR's band is its joint limit's), and leaves the others armed.
  ASSERT_NE(one.detectors[0].gains.kind, ObserverKind::kMomentumGlr);
  SweepThresholds open = th;
  for (std::vector<observer::Threshold>& per_sensor : open[0][0]) {
    per_sensor[0].k5.setConstant(std::numeric_limits<double>::infinity());
  }
  for (const SweepRow& r : RunItem(one, open, *it, &sim)) {
    ASSERT_TRUE(r.armed_fraction.has_value());
    EXPECT_EQ(*r.armed_fraction, r.detector == 0 ? 0.0 : 1.0) << r.detector;
  }
}

// A clamp is slow: on both arms (ideal sensors, the constant-velocity motion,
// both links), the ground-truth contact force takes at least 0.3 s after the
// onset to reach half the drawn magnitude, is within a factor 2 of it
// clamp_rise_time after the onset (the creep aims there, quasi-statically:
// friction and the arm's dynamics make it approximate), and goes on growing
// with the tracking error until the end of the window. An obstacle case, hit
// at the motion's speed (the clamp's creep: 0.3–10 mm/s here), is at 1 N
// within 20 ms, where a clamp takes 0.3 s and more to half its magnitude.
TEST(SweepRun, ClampForceRisesOverHundredsOfMilliseconds) {
  const SweepSpec s = LoadSweepSpec(std::string(CDI_SOURCE_DIR) + "/config/sweeps/quick.yaml", CDI_SOURCE_DIR);
  ASSERT_TRUE(s.sensors[0].profile.ideal());
  int clamps = 0, obstacles = 0;
  for (const SweepItem& it : PlanSweep(s)) {
    const bool clamp = it.profile == SweepProfile::kClamp, obstacle = it.profile == SweepProfile::kObstacle;
    if (it.kind != SweepItem::Kind::kCollision || !(clamp || obstacle) || it.motion != 0 || it.draw != 0) continue;
    if (obstacle && it.arm != 0) continue;
    SCOPED_TRACE(std::string(SweepProfileName(it.profile)) + " item " + std::to_string(it.index));
    sim::ClosedLoopSetup setup = ItemSetup(s, it, 0);
    setup.observers.clear();
    const sim::ClosedLoopTrace tr = sim::RunClosedLoop(setup);
    std::size_t k0 = tr.t.size();
    double peak = 0.0;
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      if (k0 == tr.t.size() && tr.force_link[k]) k0 = k;
      peak = std::max(peak, tr.contact_force[k]);
    }
    ASSERT_LT(k0, tr.t.size());
    EXPECT_NEAR(tr.t[k0], it.onset, 0.05);
    auto first_at = [&](double force) {
      for (std::size_t k = k0; k < tr.t.size(); ++k) {
        if (tr.contact_force[k] >= force) return tr.t[k] - tr.t[k0];
      }
      return std::numeric_limits<double>::infinity();
    };
    if (obstacle) {
      ++obstacles;
      EXPECT_GT(peak, 1.0);
      EXPECT_LT(first_at(1.0), 0.02);
      continue;
    }
    ++clamps;
    EXPECT_GT(ClampCreepSpeed(s, it), 0.0);
    EXPECT_GE(first_at(0.5 * it.magnitude), 0.3);
    const auto at_rise = static_cast<std::size_t>(std::lround(s.collisions.clamp_rise_time / s.plant.control_period));
    ASSERT_LT(k0 + at_rise, tr.t.size());
    const double rise = tr.contact_force[k0 + at_rise];
    EXPECT_GT(rise, 0.5 * it.magnitude);
    EXPECT_LT(rise, 2.0 * it.magnitude);
    EXPECT_GT(tr.contact_force.back(), rise);
  }
  EXPECT_EQ(clamps, 4);  // 2 arms × 2 links
  EXPECT_EQ(obstacles, 2);
}

// A target-rate axis scores the same runs with thresholds calibrated for
// each rate: its rows at rate R must equal, count for count, those of the
// same item in a sweep calibrated for R alone (the thresholds equal one
// calibration per rate, and the runs do not depend on them: the sweep only
// observes). The tiny collision-free sweep of the fa_report test, at 10 and
// 100 per hour: its detectors latch many times there (one speed calibrated,
// a sinusoid evaluated), so a wrong threshold would change the counts.
TEST(SweepRun, TargetRateAxisEqualsOneSweepPerRate) {
  std::ifstream f(std::string(CDI_SOURCE_DIR) + "/test/integration/fa_smoke_sweep.yaml");
  std::stringstream text;
  text << f.rdbuf();
  const SweepSpec axis = LoadSweepSpec(test::WriteTempFile(test::ReplaceOnce(text.str(), "target_rate_per_hour: 100.0",
                                                                             "target_rates_per_hour: [10.0, 100.0]"),
                                                           "axis.yaml"),
                                       CDI_SOURCE_DIR);
  ASSERT_EQ(axis.target_rates_per_hour, (std::vector<double>{10.0, 100.0}));
  EXPECT_EQ(axis.calibration.target_rate_per_hour, 10.0);
  const std::vector<SweepItem> plan = PlanSweep(axis);
  ASSERT_FALSE(plan.empty());
  double sim = 0;
  const std::vector<SweepThresholds> th = CalibrateSweepAtTargets(axis, 1, &sim);
  ASSERT_EQ(th.size(), 2u);
  const std::vector<SweepRow> rows = RunItem(axis, th, plan[0], &sim);
  const std::size_t per_target = axis.detectors.size() * axis.threshold_scales.size();
  ASSERT_EQ(rows.size(), 2 * per_target);
  for (std::size_t t = 0; t < 2; ++t) {
    SCOPED_TRACE(axis.target_rates_per_hour[t]);
    SweepSpec one = axis;
    one.target_rates_per_hour.clear();
    one.calibration.target_rate_per_hour = axis.target_rates_per_hour[t];
    const std::vector<SweepRow> alone = RunItem(one, CalibrateSweep(one, 1, &sim), plan[0], &sim);
    ASSERT_EQ(alone.size(), per_target);
    std::size_t k = 0;
    for (const SweepRow& r : rows) {
      if (r.target != static_cast<int>(t)) continue;
      const SweepRow& a = alone[k++];
      EXPECT_EQ(r.detector, a.detector);
      EXPECT_EQ(r.scale, a.scale);
      EXPECT_EQ(r.false_alarms, a.false_alarms) << axis.detectors[static_cast<std::size_t>(r.detector)].name;
      EXPECT_EQ(r.exposure, a.exposure);
    }
    EXPECT_EQ(k, per_target);
  }
  // The rates matter: at scale 1 the 100/h thresholds latch more often than the 10/h ones.
  int at10 = 0, at100 = 0;
  for (const SweepRow& r : rows) {
    if (axis.threshold_scales[static_cast<std::size_t>(r.scale)] != 1.0) continue;
    (r.target == 0 ? at10 : at100) += r.false_alarms;
  }
  EXPECT_GT(at100, at10);
}

}  // namespace
}  // namespace cdi::sweep
