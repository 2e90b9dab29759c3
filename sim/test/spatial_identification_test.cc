// Identification of a spatial arm's detector model (calibration.h): the
// 7-joint Franka Panda, rigid, realistic encoders, the robot tracking
// controller on reachable minimum-jerk moves, the detector's prior off by a
// mass scale of 1.1. Identified with the commanded motion as regressor
// (CalibrateAll), the model's torque error along a held-out move must fall
// well below the prior's. Identified from the recordings alone
// (IdentifyFromRecordings: the regressor from the measured samples), the
// closed loop correlates the regressor's noise with the torque: the test
// measures that bias against the commanded-motion fit and the true model,
// and holds the fit to the held-out residual it reports.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cdi/model/arm.h"
#include "cdi/model/chain_dynamics.h"
#include "cdi/model/chain_parameters.h"
#include "cdi/sim/calibration.h"
#include "cdi/sim/closed_loop.h"
#include "test_arms.h"

namespace cdi {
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
                    e_cmd = TorqueError(truth, from_ref, held, 6.0), e_between = TorqueError(from_ref, from_rec, held, 6.0);
  std::printf("torque error rms per joint [N·m], a held-out move:\n prior                 %s\n from the recordings   %s\n"
              " from the commanded    %s\n recordings - commanded %s\n",
              Row(e_prior).c_str(), Row(e_rec).c_str(), Row(e_cmd).c_str(), Row(e_between).c_str());
  ObserverConfig true_model = p.prior;
  true_model.model_mass_scale = 1.0;
  std::vector<std::vector<MeasuredState>> held_out;
  for (const auto& r : recs) {
    const auto cut = static_cast<std::ptrdiff_t>(
        std::llround((1.0 - spec.identification_held_out) * static_cast<double>(r.size())));
    held_out.emplace_back(r.begin() + cut, r.end());
  }
  const JointVector rms_true = ResidualTorqueRms(p.arm, true_model, held_out, 1e-3, spec);
  std::printf("held-out residual rms per joint [N·m] (last third of each recording):\n prior       %s\n"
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
  // (the residual of the weakly loaded wrist joints is itself ~0.01 N·m).
  for (int j = 0; j < 7; ++j) EXPECT_LT(fit.rms_after[j], 3.0 * rms_true[j] + 0.02) << "joint " << j + 1;
}

}  // namespace
}  // namespace cdi
