#pragma once
/// @file
/// The plant: a Simbody multibody model of the planar arm.
///
/// Rigid arm: link i on a Pin mobilizer (about z) on link i−1.
/// Flexible arm (docs/theory/dynamics.md): additionally rotor i as its own body on a Pin
/// to Ground with inertia B_i about the axis — no inertial coupling between
/// rotor and links, as in the Spong model — and a Force::Custom that applies
/// +τ_t = K(θ − q) + D(θ̇ − q̇) to link mobility i and −τ_t to rotor mobility i.
/// Joint (and motor) friction, smooth Coulomb as in arm_model.h, are in the same
/// custom force; gravity is Force::Gravity; the scenario's point forces are
/// applied at their body stations.
///
/// The motor torque is a Force::DiscreteForces entry, so a new command is a
/// discrete state change: the integrator is re-initialised at every control
/// boundary and never steps across it (zero-order hold, paper's 1 kHz loop).
/// Profile breakpoints (force onset, end of a pulse) inside a period are
/// stepped to exactly.
///
/// Obstacle (optional): a ContactGeometry::Sphere on the link and a
/// ContactGeometry::HalfSpace on Ground, in a CompliantContactSubsystem
/// (Hertz elastic force with Hunt–Crossley dissipation, frictionless). Its
/// force is part of the ground truth and of τ_e.
///
/// Integrator: Simbody's Runge–Kutta–Merson (4th order, error controlled),
/// accuracy 1e-9 by default (see PlantOptions; RK3, RK2 and
/// SemiExplicitEuler2 selectable); its real accuracy is measured against the
/// CVODE reference.

#include <memory>
#include <string>
#include <vector>

#include "cdi/model/arm_model.h"
#include "cdi/model/types.h"
#include "cdi/plant/scenario.h"

namespace cdi {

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
PlantIntegrator ParsePlantIntegrator(const std::string& name);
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
  double time = 0.0;     ///< [s]
  JointVector q;         ///< link angles [rad]
  JointVector qd;        ///< [rad/s]
  JointVector theta;     ///< motor angles, link side [rad]; rigid: = q
  JointVector thetad;    ///< [rad/s]; rigid: = qd
};

class SimbodyArmPlant {
 public:
  SimbodyArmPlant(const ArmModel& arm, std::vector<ForceSpec> forces, const PlantOptions& options);
  /// With the scenario's forces and, if it has one, its compliant obstacle.
  SimbodyArmPlant(const ArmModel& arm, const Scenario& scenario, const PlantOptions& options);
  ~SimbodyArmPlant();
  SimbodyArmPlant(const SimbodyArmPlant&) = delete;
  SimbodyArmPlant& operator=(const SimbodyArmPlant&) = delete;

  /// Sets time 0 and the state; for a rigid arm theta/thetad are ignored.
  void Reset(const JointVector& q, const JointVector& qd, const JointVector& theta,
             const JointVector& thetad);
  /// Sets time 0, links at (q, q̇), and for a flexible arm the motors where the
  /// springs carry the rigid inverse-dynamics torque at q̈ = 0:
  /// θ = q + K⁻¹(C q̇ + g + τ_f), θ̇ = q̇ (a nearly transient-free start).
  void ResetOnTrajectory(const JointVector& q, const JointVector& qd);

  /// Advances one control period holding `motor_torque` [N·m] constant.
  void Step(const JointVector& motor_torque);

  const ArmModel& arm() const;
  const PlantState& state() const { return state_; }
  long step_index() const { return step_index_; }
  double control_period() const;

  /// Motor torque held over the last period [N·m].
  const JointVector& applied_torque() const { return applied_torque_; }
  /// Forces acting now (profile magnitude > 0), evaluated; reuses `out`'s capacity.
  void ActiveForces(std::vector<AppliedForce>* out) const;
  /// True external joint torque τ_e = Σ Jᵀ F now, from Simbody's
  /// multiplyBySystemJacobianTranspose [N·m].
  JointVector ExternalJointTorque() const;
  /// Mechanical energy from Simbody (kinetic + gravity + spring) [J].
  double Energy() const;
  /// Integrator steps taken so far (cost accounting).
  long integrator_steps() const;
  /// Forward-dynamics evaluations so far: realizations of the Acceleration
  /// stage, each a full pass through kinematics, forces and the articulated-
  /// body solve (RK–Merson needs 5 per step, RK3 3, RK2 2).
  long dynamics_evaluations() const;

  // Simbody's own dynamics terms at the current state, for checking the
  // Eigen model (link mobilities only).
  JointMatrix SimbodyMassMatrix() const;
  JointVector SimbodyCoriolisTimesVelocity() const;
  JointVector SimbodyGravityTorque() const;
  PlanarJacobian SimbodyPointJacobian(int link, const Eigen::Vector2d& point_in_link) const;
  /// τ_e from Simbody for an arbitrary force on a link (for tests).
  JointVector SimbodyJacobianTransposeForce(int link, const Eigen::Vector2d& point_in_link,
                                            const Eigen::Vector2d& force_world) const;

  struct Impl;  ///< implementation (Simbody types); opaque to users

 private:
  void ReadState();
  std::unique_ptr<Impl> impl_;
  PlantState state_;
  JointVector applied_torque_;
  long step_index_ = 0;
};

}  // namespace cdi
