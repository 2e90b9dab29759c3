// The observers on the real Simbody plant in closed loop with the tracking
// controller (in process): r → τ_e, the paper's isolation cases, and no false
// alarms after calibration.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "cdi/sim/calibration.h"
#include "cdi/sim/closed_loop.h"
#include "test_arms.h"

namespace cdi::sim {

using model::ArmModel;
using observer::BandMode;
using observer::Detection;
using observer::LoadObserverConfig;
using observer::Threshold;
using plant::LoadScenario;
using plant::LoadSensorProfile;
using plant::SensorProfile;
using reaction::LoadTrackingGains;
namespace {

using test::SourcePath;

ClosedLoopSetup PaperSetup(const ArmModel& arm, const std::string& scenario) {
  ClosedLoopSetup s;
  s.arm = arm;
  s.scenario = LoadScenario(SourcePath(scenario), arm);
  s.tracking = LoadTrackingGains(SourcePath("config/controllers/tracking.yaml"), arm);
  s.observers = {LoadObserverConfig(SourcePath("config/observers/first_order.yaml"), 2),
                 LoadObserverConfig(SourcePath("config/observers/second_order.yaml"), 2)};
  return s;
}

struct ArmCase {
  const char* name;
  ArmModel (*load)();
};
const ArmCase kArms[] = {{"rigid", test::RigidArm}, {"flexible", test::FlexibleArm}};

TEST(ObserverClosedLoop, ResidualSettlesToGroundTruthTauExt) {
  // Exact model, ideal sensors, case A (τ_e constant in the body frame).
  // After 2.5 s the first-order transient is e^{−5·2.5} ≈ 4e-6 of τ_e; the
  // trapezoid bound Δt²/12·max|ḧ| ≈ 2e-5 N·m (|ḧ| ≲ 250 N·m/s² at 2 rad/s);
  // the plant integrator (accuracy 1e-9) adds ~1e-6. Allowed: 1e-4 N·m.
  for (const ArmCase& a : kArms) {
    ClosedLoopSetup s = PaperSetup(a.load(), "config/scenarios/paper_case_a.yaml");
    for (auto& o : s.observers) o.model_mass_scale = 1.0;
    const ClosedLoopTrace tr = RunClosedLoop(s);
    for (std::size_t o = 0; o < 2; ++o) {
      double worst = 0.0;
      for (std::size_t k = 0; k < tr.t.size(); ++k) {
        if (tr.t[k] < 8.5) continue;
        worst = std::max(worst, (tr.observers[o].r[k] - tr.tau_ext[k]).cwiseAbs().maxCoeff());
      }
      std::printf("%s %s: max |r - tau_e| after settling = %.3g N·m\n", a.name, s.observers[o].name.c_str(), worst);
      EXPECT_LT(worst, 1e-4) << a.name << " " << s.observers[o].name;
      EXPECT_NEAR(tr.tau_ext.back()[0], 1.0, 1e-12);  // 2 N × 0.5 m, perpendicular
    }
  }
}

TEST(ObserverClosedLoop, PaperCasesAreIsolatedToTheRightLink) {
  // Shipped model error (+3 % mass), ideal sensors, threshold calibrated on
  // the paper's 2 rad/s motion (r0 table) with other seeds than evaluated.
  for (const ArmCase& a : kArms) {
    for (std::size_t o = 0; o < 2; ++o) {
      ClosedLoopSetup s = PaperSetup(a.load(), "config/scenarios/paper_case_a.yaml");
      CalibrationSpec spec;
      spec.speeds = {2.0};
      spec.table_speed = 2.0;
      const Threshold th = Calibrate(s, o, spec);
      for (const char* sc : {"config/scenarios/paper_case_a.yaml", "config/scenarios/paper_case_b.yaml"}) {
        ClosedLoopSetup e = PaperSetup(a.load(), sc);
        e.observers = {s.observers[o]};
        e.thresholds = {th};
        e.seed = 7;
        const ClosedLoopTrace tr = RunClosedLoop(e);
        const Detection& d = tr.observers[0].detection;
        const int true_link = e.scenario.forces[0].link;
        std::printf("%s %s %s: detected %d at %.3f s, link %d (true %d)\n", a.name, s.observers[o].name.c_str(),
                    e.scenario.name.c_str(), d.collision, d.collision_time.value_or(-1.0),
                    d.collision_link.value_or(-1) + 1, true_link + 1);
        ASSERT_TRUE(d.collision) << a.name << " " << sc;
        ASSERT_TRUE(d.collision_time && d.collision_link) << "latched without a time or link";
        EXPECT_GE(*d.collision_time, 6.0) << "false alarm before the force";
        EXPECT_LT(*d.collision_time, 6.0 + 1.0);
        EXPECT_EQ(*d.collision_link, true_link);
        if (true_link == 0) {
          // Case A: joint 2 never leaves its band (paper Fig. 9).
          EXPECT_LT(d.first_exit_time[1], 0.0);
        }
      }
    }
  }
}

TEST(ObserverClosedLoop, NoFalseAlarmInSixtySecondsAtCalibratedAndInBetweenSpeeds) {
  // Realistic sensors and +3 % mass error (identified by the calibration);
  // calibrated (constant r0, widened band; the GLR: its limit on g) at 0.5,
  // 1, 2, 3 rad/s with seeds 101, 102, the observers and the peers (sliding
  // mode, Kalman) by the margin rule, the GLR for 1 false alarm per hour
  // (extreme values, never below χ²₂ at that rate); evaluated with seeds 1–7.
  const SensorProfile realistic = LoadSensorProfile(SourcePath("config/sensors/realistic.yaml"));
  for (const ArmCase& a : kArms) {
    ClosedLoopSetup s = PaperSetup(a.load(), "config/scenarios/free_motion.yaml");
    s.sensor = realistic;
    for (const char* peer : {"sliding_mode", "kalman"}) {
      s.observers.push_back(LoadObserverConfig(SourcePath(std::string("config/observers/") + peer + ".yaml"), 2));
    }
    std::vector<Threshold> th = CalibrateAll(s, CalibrationSpec{});  // one set of runs for the band detectors
    s.observers.push_back(LoadObserverConfig(SourcePath("config/observers/momentum_glr.yaml"), 2));
    CalibrationSpec for_rate;
    for_rate.target_rate_per_hour = 1.0;
    th.push_back(Calibrate(s, s.observers.size() - 1, for_rate));
    std::uint64_t seed = 1;
    for (double v : {0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0}) {
      ClosedLoopSetup e = s;
      e.scenario = FreeMotion(2, v, 60.0);
      e.thresholds = th;
      e.seed = seed++;
      const ClosedLoopTrace tr = RunClosedLoop(e);
      for (std::size_t o = 0; o < e.observers.size(); ++o) {
        EXPECT_FALSE(tr.observers[o].detection.collision)
            << a.name << " " << e.observers[o].name << " at " << v << " rad/s: false alarm at "
            << tr.observers[o].detection.collision_time.value_or(-1.0) << " s";
      }
    }
  }
}

TEST(ObserverClosedLoop, ShiftedBandCalibratesAndDetects) {
  // The literal reading of eq. 15: K4|q̇| moves the band's centre. Calibrated
  // at 0.5–3 rad/s (constant r0, ideal sensors, +3 % mass), it must stay quiet
  // at an uncalibrated speed and still catch case A on link 1.
  const ArmModel arm = test::RigidArm();
  ClosedLoopSetup s = PaperSetup(arm, "config/scenarios/free_motion.yaml");
  s.observers = {s.observers[0]};
  CalibrationSpec spec;
  spec.mode = BandMode::kShifted;
  spec.seeds = {101};
  const Threshold th = Calibrate(s, 0, spec);
  EXPECT_EQ(th.mode, BandMode::kShifted);
  ClosedLoopSetup quiet = s;
  quiet.scenario = FreeMotion(2, 1.5, 10.0);
  quiet.thresholds = {th};
  EXPECT_FALSE(RunClosedLoop(quiet).observers[0].detection.collision);
  ClosedLoopSetup hit = PaperSetup(arm, "config/scenarios/paper_case_a.yaml");
  hit.observers = s.observers;
  hit.thresholds = {th};
  const Detection d = RunClosedLoop(hit).observers[0].detection;
  ASSERT_TRUE(d.collision);
  ASSERT_TRUE(d.collision_time && d.collision_link) << "latched without a time or link";
  EXPECT_GE(*d.collision_time, 6.0);
  EXPECT_EQ(*d.collision_link, 0);
}

}  // namespace
}  // namespace cdi::sim
