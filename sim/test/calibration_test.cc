// The extreme-value level of the calibration (cdi::sim::GumbelLevel) against a
// Gumbel law it should recover and against χ² block maxima.
#include "cdi/sim/calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "cdi/model/arm_dynamics.h"
#include "cdi/model/arm_parameters.h"
#include "cdi/plant/sensor_model.h"
#include "test_arms.h"

namespace cdi::sim {

using model::ArmModel;
using model::JointVector;
using model::kParametersPerLink;
using model::LinkParameters;
using model::MeasuredState;
using model::Trajectory;
using observer::LoadObserverConfig;
using observer::ObserverConfig;
using observer::Threshold;
using plant::LoadSensorProfile;
using reaction::LoadTrackingGains;
namespace {

TEST(GumbelLevel, RecoversTheQuantileOfAGumbelLaw) {
  // Gumbel(μ = 3, β = 2) by inversion; the level exceeded with p = 1e-3 is
  // μ − β ln(−ln(1 − p)) = 16.8. 20 000 maxima: moments to ≈ 1 %, the
  // extrapolated level to ≈ 2 %.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x;
  for (int i = 0; i < 20000; ++i) x.push_back(3.0 - 2.0 * std::log(-std::log(u(rng))));
  EXPECT_NEAR(GumbelLevel(x, 1e-3), 3.0 - 2.0 * std::log(-std::log1p(-1e-3)), 0.35);
  EXPECT_THROW(GumbelLevel({1.0}, 0.5), std::invalid_argument);
}

TEST(GumbelLevel, ChiSquareBlockMaximaGiveTheRightExceedanceRate) {
  // Maxima of 1000 χ²₂ samples per block (exponential tail: the Gumbel
  // domain). Fit on 200 blocks, then count exceedances of the level for
  // p = 0.01 per block on 20 000 fresh blocks: 200 ± 3·14 expected; the
  // moment fit on 200 maxima adds ≈ 25 % to the rate, so 100–300.
  std::mt19937_64 rng(5);
  std::exponential_distribution<double> half(0.5);  // χ²₂ = Exp(1/2)
  auto block = [&] {
    double m = 0;
    for (int k = 0; k < 1000; ++k) m = std::max(m, half(rng));
    return m;
  };
  std::vector<double> fit;
  for (int i = 0; i < 200; ++i) fit.push_back(block());
  const double level = GumbelLevel(fit, 0.01);
  int over = 0;
  for (int i = 0; i < 20000; ++i) over += block() > level;
  EXPECT_GT(over, 100);
  EXPECT_LT(over, 300);
}

TEST(ChiSquareLevel, MatchesClosedFormsAndTables) {
  // dof 2: Q(x) = e^{−x/2}, so x = −2 ln p exactly; dof 4: Q = e^{−x/2}(1 + x/2);
  // dof 1 and 3 (Wilson–Hilferty) against tables: χ²₁(0.01) = 6.635,
  // χ²₃(0.001) = 16.27, to 2 %.
  EXPECT_NEAR(ChiSquareLevel(2, 1e-6), -2.0 * std::log(1e-6), 1e-9);
  const double x4 = ChiSquareLevel(4, 1e-5);
  EXPECT_NEAR(std::exp(-0.5 * x4) * (1.0 + 0.5 * x4), 1e-5, 1e-15);
  EXPECT_NEAR(ChiSquareLevel(1, 0.01), 6.635, 0.02 * 6.635);
  EXPECT_NEAR(ChiSquareLevel(3, 0.001), 16.27, 0.02 * 16.27);
  EXPECT_THROW(ChiSquareLevel(0, 0.5), std::invalid_argument);
}

TEST(ModelIdentification, RecoversTheArmsDynamicsFromTheCalibrationRuns) {
  // A detector model with +3 % mass and its friction × 0.8 or × 1.2 of the
  // plant's; ideal sensors, one seed, the four constant speeds and one
  // reversing sinusoid, 6 s each. What identification must recover is the
  // plant's dynamics, not each parameter (the masses of a planar arm enter
  // only in combinations): the identified model's inverse dynamics at random
  // states within the runs' range must be ≥ 100× closer to the plant's than
  // the prior model's (prior: 3 % of the rigid-body torque and 20 % of the
  // friction, 0.25 N·m rms; measured 3–6e-4 N·m after, 400–800×). What is
  // left is not the integrator (accuracy 1e-9) but the regressor: it is
  // taken along the commanded motion, and the tracking error (≈ 1e-3 rad
  // here) is what it leaves out; the ridge (1e-3 on the normalized
  // equations) holds the weakly excited combinations near the prior. Joint
  // friction, viscous and Coulomb apart (the speeds differ): to 1 % each.
  for (const char* arm_name : {"rigid", "flexible"}) {
    const ArmModel arm = std::string(arm_name) == "rigid" ? test::RigidArm() : test::FlexibleArm();
    for (double scale : {0.8, 1.2}) {
      ClosedLoopSetup s;
      s.arm = arm;
      s.tracking = LoadTrackingGains(test::SourcePath("config/controllers/tracking.yaml"), arm);
      ObserverConfig o = LoadObserverConfig(test::SourcePath("config/observers/second_order.yaml"), 2);
      o.model_friction_scale = scale;
      s.observers = {o};
      CalibrationSpec spec;
      spec.seeds = {101};
      spec.duration = 6.0;
      Trajectory sine;
      sine.kind = Trajectory::Kind::kSinusoid;
      sine.q0 = (JointVector(2) << 0.3, -0.2).finished();
      sine.amplitude = (JointVector(2) << 0.5, 0.9).finished();
      sine.frequency = (JointVector(2) << 0.7, 0.3).finished();
      spec.reversal_motions = {sine};
      spec.identify_model = false;
      EXPECT_EQ(Calibrate(s, 0, spec).model_parameters.size(), 0);
      // Identification needs the commanded motion beside each recording.
      spec.identify_model = true;
      MeasuredState x;
      x.q = x.qd = x.theta = x.thetad = x.tau_motor = x.tau_elastic = JointVector::Zero(2);
      EXPECT_THROW(IdentifyDynamicParameters(arm, o, {{x, x}}, {}, 1e-3, spec), std::invalid_argument);
      spec.identify_model = true;
      const Threshold th = Calibrate(s, 0, spec);
      ASSERT_EQ(th.model_parameters.size(), kParametersPerLink * 2);
      const ArmModel prior = *o.Model(arm).planar, fitted = *o.Identified(th.model_parameters).Model(arm).planar;
      std::mt19937_64 rng(11);
      double e_prior = 0.0, e_fitted = 0.0;
      for (int trial = 0; trial < 200; ++trial) {
        const JointVector q = test::RandomJoints(rng, 2, 3.2), qd = test::RandomJoints(rng, 2, 3.0),
                          qdd = test::RandomJoints(rng, 2, 6.0);
        const JointVector truth = test::LinkTorque(arm, q, qd, qdd);
        e_prior += (test::LinkTorque(prior, q, qd, qdd) - truth).squaredNorm();
        e_fitted += (test::LinkTorque(fitted, q, qd, qdd) - truth).squaredNorm();
      }
      EXPECT_LT(std::sqrt(e_fitted), std::sqrt(e_prior) / 100.0) << arm_name << " friction x " << scale;
      for (int j = 0; j < 2; ++j) {
        const LinkParameters& t = arm.links[static_cast<std::size_t>(j)];
        const LinkParameters& f = fitted.links[static_cast<std::size_t>(j)];
        EXPECT_NEAR(f.viscous_friction, t.viscous_friction, 0.01 * t.viscous_friction) << arm_name << " joint " << j;
        EXPECT_NEAR(f.coulomb_friction, t.coulomb_friction, 0.01 * t.coulomb_friction) << arm_name << " joint " << j;
      }
      std::printf(
          "%s, model friction x %.1f: inverse-dynamics error %.3g (prior %.3g) N·m rms; friction "
          "%.4f %.4f / %.4f %.4f (plant %.4f %.4f / %.4f %.4f)\n",
          arm_name, scale, std::sqrt(e_fitted / 200), std::sqrt(e_prior / 200), fitted.links[0].viscous_friction,
          fitted.links[0].coulomb_friction, fitted.links[1].viscous_friction, fitted.links[1].coulomb_friction,
          arm.links[0].viscous_friction, arm.links[0].coulomb_friction, arm.links[1].viscous_friction,
          arm.links[1].coulomb_friction);
    }
  }
}

TEST(CalibrateAllAtRates, EqualsOneCalibrationPerTargetRate) {
  // One set of runs scored at 1, 10 and 100 per hour must give, for every
  // detector (band detectors and the GLR), exactly what a calibration for
  // that rate alone gives: the same runs, identification and margin band,
  // bit for bit. And the rates must matter: a higher target is a narrower
  // band (the Gumbel level falls as p rises) and a lower GLR limit.
  // Realistic sensors (noise, so every level differs), +3 % mass, short runs.
  ClosedLoopSetup s;
  s.arm = test::RigidArm();
  s.tracking = LoadTrackingGains(test::SourcePath("config/controllers/tracking.yaml"), s.arm);
  s.sensor = LoadSensorProfile(test::SourcePath("config/sensors/realistic.yaml"));
  for (const char* name : {"second_order", "momentum_glr", "kalman"}) {
    ObserverConfig o = LoadObserverConfig(test::SourcePath(std::string("config/observers/") + name + ".yaml"), 2);
    o.model_mass_scale = 1.03;
    s.observers.push_back(o);
  }
  CalibrationSpec spec;
  spec.speeds = {1.0, 2.0};
  spec.seeds = {101};
  spec.duration = 4.0;
  const std::vector<double> rates{1.0, 10.0, 100.0};
  const std::vector<std::vector<Threshold>> all = CalibrateAllAtRates(s, spec, rates);
  ASSERT_EQ(all.size(), rates.size());
  for (std::size_t t = 0; t < rates.size(); ++t) {
    CalibrationSpec one = spec;
    one.target_rate_per_hour = rates[t];
    const std::vector<Threshold> alone = CalibrateAll(s, one);
    ASSERT_EQ(all[t].size(), alone.size());
    for (std::size_t i = 0; i < alone.size(); ++i) {
      const std::string what = s.observers[i].name + " at " + std::to_string(rates[t]) + "/h";
      EXPECT_EQ(all[t][i].r0, alone[i].r0) << what;
      EXPECT_EQ(all[t][i].k4, alone[i].k4) << what;
      EXPECT_EQ(all[t][i].k5, alone[i].k5) << what;
      EXPECT_EQ(all[t][i].joint_limit, alone[i].joint_limit) << what;
      EXPECT_EQ(all[t][i].active_after, alone[i].active_after) << what;
      EXPECT_EQ(all[t][i].model_parameters, alone[i].model_parameters) << what;
    }
  }
  for (std::size_t t = 1; t < rates.size(); ++t) {
    EXPECT_LT(all[t][0].k5.maxCoeff(), all[t - 1][0].k5.maxCoeff()) << "second_order at " << rates[t] << "/h";
    EXPECT_LT(all[t][2].k5.maxCoeff(), all[t - 1][2].k5.maxCoeff()) << "kalman at " << rates[t] << "/h";
    EXPECT_LT(all[t][1].joint_limit, all[t - 1][1].joint_limit) << "momentum_glr at " << rates[t] << "/h";
  }
  EXPECT_THROW(CalibrateAllAtRates(s, spec, {}), std::invalid_argument);
  EXPECT_THROW(CalibrateAllAtRates(s, spec, {10.0, 0.0}), std::invalid_argument);
}

TEST(CalibrationNullFloor, CountedInEpisodesIsLowerWhereTheStatisticReachesItsTail) {
  // The GLR's floor counted as the detector counts alarms (one per
  // excursion of g, NullFloor::kEpisodes) is never above the per-sample
  // floor; with realistic sensors, where g reaches its χ² tail (on the
  // reversing motion) and each
  // excursion spans several samples and windows, it is below it (at 100/h
  // the per-sample floor binds: the extreme-value level is under it); with
  // ideal sensors g stays far below its null law (no noise, the law assumes
  // the configured σ), no run reaches the reference level, and the floors are
  // the same. The band detectors have no floor: unchanged.
  for (const char* sensor : {"ideal", "realistic"}) {
    SCOPED_TRACE(sensor);
    ClosedLoopSetup s;
    s.arm = test::RigidArm();
    s.tracking = LoadTrackingGains(test::SourcePath("config/controllers/tracking.yaml"), s.arm);
    s.sensor = LoadSensorProfile(test::SourcePath(std::string("config/sensors/") + sensor + ".yaml"));
    for (const char* name : {"momentum_glr", "second_order"}) {
      s.observers.push_back(LoadObserverConfig(test::SourcePath(std::string("config/observers/") + name + ".yaml"), 2));
    }
    // One speed and the sweeps' reversing sinusoid (where g reaches its tail:
    // at constant speed it stays below its null law), one seed.
    CalibrationSpec spec;
    spec.speeds = {1.0};
    spec.seeds = {101};
    Trajectory sine;
    sine.kind = Trajectory::Kind::kSinusoid;
    sine.q0 = (JointVector(2) << 0.3, -0.2).finished();
    sine.amplitude = (JointVector(2) << 0.5, 0.9).finished();
    sine.frequency = (JointVector(2) << 0.7, 0.3).finished();
    spec.reversal_motions = {sine};
    spec.target_rate_per_hour = 100.0;
    const std::vector<Threshold> samples = CalibrateAll(s, spec);
    spec.null_floor = NullFloor::kEpisodes;
    const std::vector<Threshold> episodes = CalibrateAll(s, spec);
    const double per_sample = ChiSquareLevel(2, 100.0 * 1e-3 / 3600.0 / 4.0);  // 4 windows, 1 kHz
    EXPECT_GE(samples[0].joint_limit, per_sample);
    EXPECT_LE(episodes[0].joint_limit, samples[0].joint_limit);
    if (std::string(sensor) == "realistic") {
      EXPECT_DOUBLE_EQ(samples[0].joint_limit, per_sample);
      EXPECT_LT(episodes[0].joint_limit, samples[0].joint_limit - 1.0);  // c ≤ 0.6: a level ≥ 1 lower (−2 ln c)
    } else {
      EXPECT_EQ(episodes[0].joint_limit, samples[0].joint_limit);
    }
    EXPECT_EQ(episodes[1].k5, samples[1].k5);
  }
}

}  // namespace
}  // namespace cdi::sim
