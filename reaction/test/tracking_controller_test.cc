// The tracking controller closed around the real Simbody plant (in process):
// the paper's 2 rad/s motion is tracked with bounded error on both arms.
#include "cdi/reaction/tracking_controller.h"

#include <gtest/gtest.h>

#include "cdi/model/arm_dynamics.h"
#include "cdi/plant/simbody_chain.h"
#include "test_arms.h"

namespace cdi::reaction {

using common::ConfigNode;
using model::ArmModel;
using model::JointVector;
using model::MeasuredState;
using model::ReadTrajectory;
using model::Trajectory;
using plant::ForceSpec;
using plant::PlantOptions;
using plant::PlantState;
using plant::SimbodyChainPlant;
namespace {

double MaxTrackingError(const ArmModel& arm, double mass_scale, double seconds) {
  TrackingGains gains = LoadTrackingGains(test::SourcePath("config/controllers/tracking.yaml"), arm);
  gains.model_mass_scale = mass_scale;
  const Trajectory traj =
      ReadTrajectory(ConfigNode::FromString("type: constant_velocity\nq0: [0, 0]\nvelocity: [2, 2]", "t"), 2);
  TrackingController controller(arm, traj, gains);
  SimbodyChainPlant plant(model::ToSerialChain(arm), {}, std::nullopt, PlantOptions{});
  JointVector q, qd, qdd;
  traj.Evaluate(0.0, &q, &qd, &qdd);
  plant.ResetOnTrajectory(q, qd);
  double worst = 0.0;
  const int steps = static_cast<int>(seconds / plant.control_period());
  for (int k = 0; k < steps; ++k) {
    const PlantState& s = plant.state();
    MeasuredState x{k, s.time, s.q, s.qd, s.theta, s.thetad, plant.applied_torque(), {}};
    plant.Step(controller.Compute(x));
    traj.Evaluate(plant.state().time, &q, &qd, &qdd);
    worst = std::max(worst, (plant.state().q - q).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(TrackingController, RigidArmTracksExactlyWithExactModel) {
  // Computed torque with the exact model and ideal sensors: the only error is
  // the zero-order hold, O(Δt·|q̈ change|) ≈ 1e-4 rad at most.
  EXPECT_LT(MaxTrackingError(test::RigidArm(), 1.0, 3.0), 1e-3);
}

TEST(TrackingController, RigidArmTracksWithFivePercentModelError) {
  // 5 % mass error is a 5 % torque error on ~15 N·m of gravity: Kp = 400/s²
  // on M ≈ 0.5 kg·m² turns ~0.75 N·m into ≈ 4e-3 rad.
  EXPECT_LT(MaxTrackingError(test::RigidArm(), 1.05, 3.0), 1e-2);
}

TEST(TrackingController, FlexibleArmMotorPdIsStableAndTracks) {
  EXPECT_LT(MaxTrackingError(test::FlexibleArm(), 1.0, 3.0), 0.05);
}

}  // namespace
}  // namespace cdi::reaction
