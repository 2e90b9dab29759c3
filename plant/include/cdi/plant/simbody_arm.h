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
#include "cdi/plant/arm_plant.h"
#include "cdi/plant/scenario.h"

namespace cdi::plant {

class SimbodyArmPlant final : public ArmPlant {
 public:
  /// @param arm the planar arm
  /// @param forces prescribed forces; their links must exist
  /// @param options control period, integrator and accuracy
  SimbodyArmPlant(const model::ArmModel& arm, std::vector<ForceSpec> forces, const PlantOptions& options);
  /// With the scenario's forces and, if it has one, its compliant obstacle.
  /// @param arm the planar arm
  /// @param scenario the forces and obstacle; their links must exist
  /// @param options control period, integrator and accuracy
  SimbodyArmPlant(const model::ArmModel& arm, const Scenario& scenario, const PlantOptions& options);
  ~SimbodyArmPlant();
  SimbodyArmPlant(const SimbodyArmPlant&) = delete;
  SimbodyArmPlant& operator=(const SimbodyArmPlant&) = delete;

  /// Sets time 0 and the state; for a rigid arm theta/thetad are ignored.
  /// @param q link positions [rad | m], size n
  /// @param qd link velocities [rad/s | m/s], size n
  /// @param theta motor positions, link side [rad | m], size n; ignored if rigid
  /// @param thetad motor velocities, link side [rad/s | m/s], size n; ignored if rigid
  void Reset(const model::JointVector& q, const model::JointVector& qd, const model::JointVector& theta,
             const model::JointVector& thetad);
  /// Sets time 0, links at (q, q̇), and for a flexible arm the motors where the
  /// springs carry the rigid inverse-dynamics torque at q̈ = 0:
  /// θ = q + K⁻¹(C q̇ + g + τ_f), θ̇ = q̇ (a nearly transient-free start).
  /// @param q link positions [rad | m], size n
  /// @param qd link velocities [rad/s | m/s], size n
  void ResetOnTrajectory(const model::JointVector& q, const model::JointVector& qd) override;

  /// Advances one control period holding `motor_torque` [N·m] constant.
  /// @param motor_torque the torque held over the period [N·m], size n, finite
  /// @throws std::invalid_argument unless n finite torques are given
  void Step(const model::JointVector& motor_torque) override;

  /// The planar arm simulated.
  const model::ArmModel& arm() const;
  /// The true state at the current time.
  const PlantState& state() const override { return state_; }
  /// Control periods stepped since the reset.
  long step_index() const override { return step_index_; }
  double control_period() const override;

  /// Motor torque held over the last period [N·m].
  const model::JointVector& applied_torque() const override { return applied_torque_; }
  /// Forces acting now (profile magnitude > 0), evaluated; reuses `out`'s capacity.
  /// @param out written: one entry per active force (cleared first); not null
  void ActiveForces(std::vector<AppliedForce>* out) const override;
  /// True external joint torque τ_e = Σ Jᵀ F now, from Simbody's
  /// multiplyBySystemJacobianTranspose [N·m].
  model::JointVector ExternalJointTorque() const override;
  /// Mechanical energy from Simbody (kinetic + gravity + spring) [J].
  double Energy() const override;
  /// Integrator steps taken so far (cost accounting).
  long integrator_steps() const override;
  /// Forward-dynamics evaluations so far: realizations of the Acceleration
  /// stage, each a full pass through kinematics, forces and the articulated-
  /// body solve (RK–Merson needs 5 per step, RK3 3, RK2 2).
  long dynamics_evaluations() const override;

  // Simbody's own dynamics terms at the current state, for checking the
  // Eigen model (link mobilities only).
  /// Simbody's M(q) at the current state [kg·m²], n × n (for checking the model).
  model::JointMatrix SimbodyMassMatrix() const;
  /// Simbody's C(q,q̇) q̇ at the current state [N·m], size n.
  model::JointVector SimbodyCoriolisTimesVelocity() const;
  /// Simbody's g(q) at the current state [N·m], size n.
  model::JointVector SimbodyGravityTorque() const;
  /// Simbody's planar linear Jacobian of a link-fixed point at the current state.
  /// @param link the link, 0-based, in [0, n)
  /// @param point_in_link the point in the link frame [m]
  /// @returns the 2 × n Jacobian [m/rad]
  model::PlanarJacobian SimbodyPointJacobian(int link, const Eigen::Vector2d& point_in_link) const;
  /// τ_e from Simbody for an arbitrary force on a link (for tests).
  /// @param link the link, 0-based, in [0, n)
  /// @param point_in_link the point in the link frame [m]
  /// @param force_world the force in world axes [N]
  /// @returns Jᵀ F, size n [N·m]
  model::JointVector SimbodyJacobianTransposeForce(int link, const Eigen::Vector2d& point_in_link,
                                                   const Eigen::Vector2d& force_world) const;

  struct Impl;  ///< implementation (Simbody types); opaque to users

 private:
  void ReadState();
  std::unique_ptr<Impl> impl_;
  PlantState state_;
  model::JointVector applied_torque_;
  long step_index_ = 0;
};

}  // namespace cdi::plant
