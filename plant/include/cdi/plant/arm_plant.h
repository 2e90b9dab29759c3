#pragma once
/// @file
/// What a closed loop needs from the plant, whichever arm it simulates:
/// it steps one control period with the motor torque held (zero-order
/// hold) and reports the true state and the external forces. MakeArmPlant
/// builds the Simbody plant of any arm, planar or spatial
/// (SimbodyChainPlant, simbody_chain.h).

#include <memory>
#include <string>
#include <vector>

#include "cdi/model/arm.h"
#include "cdi/model/types.h"
#include "cdi/plant/scenario.h"

namespace cdi::plant {

/// Simbody's error-controlled explicit integrators. Each forward-dynamics
/// evaluation costs about the same whatever the method
/// (build/bench/cdi-bench-plant), so the cost per 1 ms step is set by the
/// evaluations per step: RK–Merson 5, RK3 3, RK2 2.
enum class PlantIntegrator {
  kRungeKuttaMerson,   ///< "rk-merson": 4th order; the default
  kRungeKutta3,        ///< "rk3": 3rd order
  kRungeKutta2,        ///< "rk2": 2nd order; the ≥ 50× real-time setting
  kSemiExplicitEuler2  ///< "semi-explicit-euler2": step doubling; slow and coarse here
};

/// "rk-merson", "rk3", "rk2", "semi-explicit-euler2" → the enum; anything
/// else throws std::invalid_argument naming the value and the names expected.
/// @param name the integrator's name
/// @returns the integrator
PlantIntegrator ParsePlantIntegrator(const std::string& name);
/// @param integrator the integrator
/// @returns its name, as ParsePlantIntegrator reads it
const char* PlantIntegratorName(PlantIntegrator integrator);

/// RK–Merson at 1e-9 is the default: it costs the same as at 1e-6 (one step
/// per period either way), meets the 1e-6 rad the reference test asks, and
/// conserves energy. rk2 at 1e-4 is the ≥ 50× setting: its angle error is
/// larger (tested ≤ 1e-5 rad), but what detection sees moves far less than
/// the tightest band, so it serves long detection sweeps.
/// build/bench/cdi-bench-plant 10 prints each setting's cost per step, its
/// error against the CVODE reference, its effect on the residual and the
/// energy drift (docs/reference/choices.md).
struct PlantOptions {
  double control_period = 1e-3;  ///< Δt, the torque hold time [s]
  double accuracy = 1e-9;        ///< Simbody integrator relative accuracy
  PlantIntegrator integrator = PlantIntegrator::kRungeKuttaMerson;
};

/// The true mechanical state.
struct PlantState {
  double time = 0.0;          ///< [s]
  model::JointVector q;       ///< link angles [rad]
  model::JointVector qd;      ///< [rad/s]
  model::JointVector theta;   ///< motor angles, link side [rad]; rigid: = q
  model::JointVector thetad;  ///< [rad/s]; rigid: = qd
};

class ArmPlant {
 public:
  virtual ~ArmPlant() = default;
  /// Sets time 0, links at (q, q̇) and, for flexible joints, the motors
  /// where the springs carry the rigid inverse dynamics at q̈ = 0.
  /// @param q link positions [rad | m], size n
  /// @param qd link velocities [rad/s | m/s], size n
  virtual void ResetOnTrajectory(const model::JointVector& q, const model::JointVector& qd) = 0;
  /// Advances one control period holding `motor_torque` [N·m | N].
  /// @throws std::invalid_argument unless n finite torques are given
  /// @param motor_torque the torque held over the period [N·m | N], size n, finite
  virtual void Step(const model::JointVector& motor_torque) = 0;
  /// The true state at the current time.
  virtual const PlantState& state() const = 0;
  /// Control periods stepped since the reset (0-based index of the next step).
  virtual long step_index() const = 0;
  /// Δt [s].
  virtual double control_period() const = 0;
  /// Motor torque held over the last period [N·m | N].
  virtual const model::JointVector& applied_torque() const = 0;
  /// Forces acting now, evaluated (ground truth); reuses `out`'s capacity.
  /// @param out written: one entry per active force (cleared first); not null
  virtual void ActiveForces(std::vector<AppliedForce>* out) const = 0;
  /// True external joint torque τ_e = Σ Jᵀ F now [N·m].
  virtual model::JointVector ExternalJointTorque() const = 0;
  /// Mechanical energy (kinetic + gravity + springs) [J].
  virtual double Energy() const = 0;
  /// Integrator steps and forward-dynamics evaluations so far (cost).
  virtual long integrator_steps() const = 0;
  /// Forward-dynamics evaluations so far (cost).
  virtual long dynamics_evaluations() const = 0;
};

/// The plant of `arm` running `scenario` (its forces and obstacle): the
/// Simbody chain plant, whose obstacle the arm's collision spheres and the
/// scenario's own sphere hit.
/// @throws std::invalid_argument for a force on a link the arm lacks, or a
///   scenario with an obstacle but no sphere to touch it
/// @param arm the arm simulated (planar or spatial)
/// @param scenario its forces and obstacle, links checked against the arm
/// @param options control period, integrator and accuracy
/// @returns the plant, not yet reset
std::unique_ptr<ArmPlant> MakeArmPlant(const model::Arm& arm, const Scenario& scenario, const PlantOptions& options);

}  // namespace cdi::plant
