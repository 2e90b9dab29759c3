// Identification of a spatial arm's detector model (calibration.h): the
// 7-joint Franka Panda, rigid, realistic encoders, the robot tracking
// controller on reachable minimum-jerk moves, the detector's prior off by a
// mass scale of 1.1. Identified with the commanded motion as regressor
// (CalibrateAll), the model's torque error along a held-out move must fall
// well below the prior's. Identified from the recordings alone
// (IdentifyFromRecordings: the regressor from the measured samples), the
// closed loop correlates the regressor's noise with the torque: the test
// measures that bias against the commanded-motion fit and the true model,
// and holds the fit to the held-out residual it reports. On the planar
// rigid arm, CalibrateFromRecordings keeps a fit that lowers the held-out
// residual and refuses one that does not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cdi/model/arm.h"
#include "cdi/model/arm_parameters.h"
#include "cdi/model/chain_dynamics.h"
#include "cdi/model/chain_parameters.h"
#include "cdi/sim/calibration.h"
#include "cdi/sim/closed_loop.h"
#include "test_arms.h"

namespace cdi::sim {

using model::Arm;
using model::ArmModel;
using model::ChainData;
using model::ChainDynamics;
using model::ChainModel;
using model::ChainParameterProblem;
using model::InverseDynamics;
using model::JointVector;
using model::kChainParametersPerLink;
using model::kParametersPerLink;
using model::LoadArm;
using model::MeasuredState;
using model::Trajectory;
using model::WithMassScale;
using observer::LoadObserverConfig;
using observer::ObserverConfig;
using observer::Threshold;
using plant::LoadSensorProfile;
using reaction::LoadTrackingGains;
namespace {

using test::SourcePath;

struct Panda {
  Arm arm = LoadArm(SourcePath("config/robots/panda.yaml"));
  ObserverConfig prior = [this] {
    ObserverConfig o = LoadObserverConfig(SourcePath("config/observers/first_order.yaml"), arm.num_joints());
    o.model_mass_scale = 1.1;
    return o;
  }();
  ClosedLoopSetup Setup() const {
    ClosedLoopSetup s;
    s.arm = arm;
    s.scenario.planar = false;
    s.sensor = LoadSensorProfile(SourcePath("config/sensors/realistic.yaml"));
    s.tracking = LoadTrackingGains(SourcePath("config/controllers/robot_tracking.yaml"), arm);
    s.observers = {prior};
    return s;
  }
  CalibrationSpec Spec() const {
    CalibrationSpec spec;
    spec.speeds.clear();
    spec.seeds = {101};
    spec.duration = 6.0;
    spec.reversal_motions = ReachableCalibrationMoves(arm, 3, 101);
    return spec;
  }
};

// RMS per joint of the difference between `model`'s link torque
// (M q̈ + C q̇ + g + τ_f) and the plant's along `motion`, noise-free [N·m].
JointVector TorqueError(const Arm& truth, const Arm& model, const Trajectory& motion, double duration) {
  ChainDynamics a(truth), b(model);
  const int n = truth.num_joints();
  JointVector sum = JointVector::Zero(n);
  int count = 0;
  const ChainModel ma(truth.chain), mb(model.chain);
  ChainData da(ma), db(mb);
  for (double t = 0.0; t < duration; t += 0.01) {
    JointVector q, qd, qdd;
    motion.Evaluate(t, &q, &qd, &qdd);
    const JointVector ta = InverseDynamics(ma, da, q, qd, qdd) + a.JointFrictionTorque(qd);
    const JointVector tb = InverseDynamics(mb, db, q, qd, qdd) + b.JointFrictionTorque(qd);
    sum += (tb - ta).cwiseAbs2();
    ++count;
  }
  return (sum / static_cast<double>(count)).cwiseSqrt();
}

std::string Row(const JointVector& v) {
  std::string s;
  char b[32];
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    std::snprintf(b, sizeof b, " %.3f", v[j]);
    s += b;
  }
  return s;
}

TEST(SpatialIdentification, CommandedMotionFitOfThePanda) {
  const Panda p;
  const CalibrationSpec spec = p.Spec();
  const std::vector<Threshold> th = CalibrateAll(p.Setup(), spec);
  ASSERT_EQ(th[0].model_parameters.size(), kChainParametersPerLink * 7);
  const Arm fitted = p.prior.Identified(th[0].model_parameters).Model(p.arm);
  const Arm prior = p.prior.Model(p.arm);
  const Trajectory held = ReachableCalibrationMoves(p.arm, 1, 7)[0];
  const JointVector e_prior = TorqueError(p.arm, prior, held, 6.0);
  const JointVector e_fit = TorqueError(p.arm, fitted, held, 6.0);
  std::printf("torque error rms per joint [N·m], a held-out move:\n prior %s\n fit   %s\n", Row(e_prior).c_str(),
              Row(e_fit).c_str());
  // The prior's 10 % mass error is a few N·m of gravity torque on joints
  // 2–4; the fit must remove at least 95 % of it (what remains is the
  // noise's scatter and the weakly excited combinations held near the prior).
  EXPECT_LT(e_fit.norm(), 0.05 * e_prior.norm());
  // Physically consistent (a link's mass alone is mostly not identifiable:
  // link 1's acts on no joint; the fit keeps such entries near the prior).
  EXPECT_EQ(ChainParameterProblem(p.arm.chain, th[0].model_parameters), "");
}

TEST(SpatialIdentification, RecordingFitOfThePandaAndItsClosedLoopBias) {
  const Panda p;
  const CalibrationSpec spec = p.Spec();
  // The calibration moves as recordings, with their commanded motion.
  std::vector<std::vector<MeasuredState>> recs, refs;
  for (const Trajectory& m : spec.reversal_motions) {
    ClosedLoopSetup s = p.Setup();
    s.observers.clear();
    s.scenario = FreeMotion(7, 0.0, spec.duration);
    s.scenario.planar = false;
    s.scenario.trajectory = m;
    s.duration = spec.duration;
    s.seed = 101;
    s.record_measured = true;
    recs.push_back(RunClosedLoop(s).measured);
    std::vector<MeasuredState> ref = recs.back();
    JointVector qdd;
    for (MeasuredState& x : ref) {
      m.Evaluate(x.time, &x.q, &x.qd, &qdd);
      x.theta = x.q;
      x.thetad = x.qd;
    }
    refs.push_back(ref);
  }
  const RecordingIdentification fit = IdentifyFromRecordings(p.arm, p.prior, recs, 1e-3, spec);
  const Eigen::VectorXd with_ref = IdentifyDynamicParameters(p.arm, p.prior, recs, refs, 1e-3, spec);
  const Arm truth = p.arm, prior = p.prior.Model(p.arm);
  const Arm from_rec = p.prior.Identified(fit.parameters).Model(p.arm);
  const Arm from_ref = p.prior.Identified(with_ref).Model(p.arm);
  const Trajectory held = ReachableCalibrationMoves(p.arm, 1, 7)[0];
  const JointVector e_prior = TorqueError(truth, prior, held, 6.0), e_rec = TorqueError(truth, from_rec, held, 6.0),
                    e_cmd = TorqueError(truth, from_ref, held, 6.0),
                    e_between = TorqueError(from_ref, from_rec, held, 6.0);
  std::printf(
      "torque error rms per joint [N·m], a held-out move:\n prior                 %s\n from the "
      "recordings   %s\n"
      " from the commanded    %s\n recordings - commanded %s\n",
      Row(e_prior).c_str(), Row(e_rec).c_str(), Row(e_cmd).c_str(), Row(e_between).c_str());
  ObserverConfig true_model = p.prior;
  true_model.model_mass_scale = 1.0;
  std::vector<std::vector<MeasuredState>> held_out;
  for (const auto& r : recs) {
    const auto cut =
        static_cast<std::ptrdiff_t>(std::llround((1.0 - spec.identification_held_out) * static_cast<double>(r.size())));
    held_out.emplace_back(r.begin() + cut, r.end());
  }
  const JointVector rms_true = ResidualTorqueRms(p.arm, true_model, held_out, 1e-3, spec);
  std::printf(
      "held-out residual rms per joint [N·m] (last third of each recording):\n prior       %s\n"
      " identified  %s\n true model  %s\n",
      Row(fit.rms_before).c_str(), Row(fit.rms_after).c_str(), Row(rms_true).c_str());
  EXPECT_TRUE(fit.Improves());
  // The fit from the recordings removes the prior's error (95 %, as the
  // commanded-motion fit must) ...
  EXPECT_LT(e_rec.norm(), 0.05 * e_prior.norm());
  // ... and its closed-loop bias is not larger than the unbiased fit's own
  // scatter: the commanded-motion fit (its regressor noise-free) errs by
  // the noise's effect on r and the held combinations alone; a bias of the
  // recording's regressor would add to that. Twice that error allows the
  // scatter of one noise realization of either fit.
  EXPECT_LT(e_rec.norm(), 2.0 * e_cmd.norm());
  EXPECT_LT(e_between.norm(), 2.0 * e_cmd.norm());
  // The held-out residual with the identified model comes within the noise
  // floor's order: at most 3× the true model's on every joint, + 0.02 N·m
  // for the wrist joints, whose true-model residual is far below the
  // encoders' torque resolution there (a ratio alone would ask for more
  // than the noise allows); a 10 % mass error left on joints 2–4 would be
  // tens of times that.
  for (int j = 0; j < 7; ++j) EXPECT_LT(fit.rms_after[j], 3.0 * rms_true[j] + 0.02) << "joint " << j + 1;
}

// Collision-free closed-loop samples of the planar rigid arm (the plant
// `plant`, realistic encoders) along a sinusoid that excites every planar
// parameter, `duration` s.
std::vector<MeasuredState> PlanarRecording(const ArmModel& plant, std::uint64_t seed, double duration) {
  ClosedLoopSetup s;
  s.arm = plant;
  s.sensor = LoadSensorProfile(SourcePath("config/sensors/realistic.yaml"));
  s.tracking = LoadTrackingGains(SourcePath("config/controllers/tracking.yaml"), s.arm);
  s.scenario = FreeMotion(2, 0.0, duration);
  s.scenario.trajectory.kind = Trajectory::Kind::kSinusoid;
  s.scenario.trajectory.q0 = (JointVector(2) << 0.3, -0.2).finished();
  s.scenario.trajectory.amplitude = (JointVector(2) << 0.8, 1.1).finished();
  s.scenario.trajectory.frequency = (JointVector(2) << 0.45, 0.3).finished();
  s.duration = duration;
  s.seed = seed;
  s.record_measured = true;
  return RunClosedLoop(s).measured;
}

TEST(RecordingIdentification, KeepsAFitThatLowersTheHeldOutResidualAndRefusesOneThatDoesNot) {
  const ArmModel arm = test::RigidArm();
  ObserverConfig o = LoadObserverConfig(SourcePath("config/observers/second_order.yaml"), 2);
  CalibrationSpec spec;
  spec.settle = 1.0;
  const std::vector<MeasuredState> rec = PlanarRecording(arm, 101, 12.0);
  // The prior 10 % heavy: the fit from the recording lowers the held-out
  // residual (the model error is most of it), the thresholds carry it.
  o.model_mass_scale = 1.1;
  std::vector<RecordingIdentification> fits;
  const std::vector<Threshold> th = CalibrateFromRecordings(arm, {o}, {rec}, 1e-3, spec, &fits);
  ASSERT_EQ(fits.size(), 1u);
  EXPECT_TRUE(fits[0].Improves());
  EXPECT_LT(fits[0].rms_after.norm(), 0.5 * fits[0].rms_before.norm());
  EXPECT_EQ(th[0].model_parameters, fits[0].parameters);
  ASSERT_EQ(th[0].model_parameters.size(), kParametersPerLink * 2);
  EXPECT_EQ(fits[0].fit_samples + fits[0].held_out_samples, rec.size());
  std::printf("planar, prior mass x 1.1: held-out residual %.4f %.4f -> %.4f %.4f N·m rms\n", fits[0].rms_before[0],
              fits[0].rms_before[1], fits[0].rms_after[0], fits[0].rms_after[1]);
  // Without identification, the configured model and no fit.
  CalibrationSpec keep = spec;
  keep.identify_model = false;
  EXPECT_EQ(CalibrateFromRecordings(arm, {o}, {rec}, 1e-3, keep, &fits)[0].model_parameters.size(), 0);
  EXPECT_TRUE(fits.empty());
  // The prior exact, and the part that fits recorded on a plant 30 % heavier
  // than the one of the held-out part: the fit moves the model away from
  // the held-out plant, and is refused with the residual per joint.
  o.model_mass_scale = 1.0;
  const std::vector<MeasuredState> heavy = PlanarRecording(WithMassScale(arm, 1.3), 101, 12.0);
  std::vector<MeasuredState> spliced(heavy.begin(), heavy.begin() + static_cast<std::ptrdiff_t>(8000));
  spliced.insert(spliced.end(), rec.begin() + static_cast<std::ptrdiff_t>(8000), rec.end());
  try {
    CalibrateFromRecordings(arm, {o}, {spliced}, 1e-3, spec, &fits);
    ADD_FAILURE() << "a fit that raises the held-out residual was kept";
  } catch (const IdentificationRefused& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("refused for " + o.name), std::string::npos) << what;
    EXPECT_NE(what.find("held-out residual torque per joint"), std::string::npos) << what;
    EXPECT_NE(what.find("without --identify-recordings"), std::string::npos) << what;
    ASSERT_EQ(fits.size(), 1u);
    EXPECT_FALSE(fits[0].Improves());
  }
}

}  // namespace
}  // namespace cdi::sim
