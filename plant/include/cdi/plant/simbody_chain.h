#pragma once
/// @file
/// The plant for any spatial serial arm: a Simbody multibody model built
/// from a SerialChain (model/serial_chain.h), independent of the
/// detectors' Pinocchio model (model/chain_dynamics.h).
///
/// Joint i is a Pin (revolute) or Slider (prismatic) mobilizer whose
/// inboard frame is the joint frame (URDF \<origin\>) turned so that the
/// mobilizer's axis (Pin: z, Slider: x) lies along the joint's axis, and
/// whose outboard frame is the same turn in the child link: the link frame
/// is the URDF link frame. The link's own body carries its mass
/// properties; each welded part is a body of its own on a Weld mobilizer.
/// Gravity is Force::Gravity along the chain's vector (−z for the shipped
/// robots). Flexible joints: rotor i is a body on a Pin to Ground with
/// inertia B_i about the pin (no inertial coupling with the links, the
/// Spong model), coupled by +τ_t = K(θ − q) + D(θ̇ − q̇) on link mobility i
/// and −τ_t on rotor mobility i.
///
/// Joint (and motor) friction is smooth Coulomb plus viscous, in one
/// Force::Custom with the transmissions and the prescribed point forces.
/// The motor torque is a Force::DiscreteForces entry, so a new command is a
/// discrete state change: the integrator is re-initialised at every control
/// boundary and never steps across it (zero-order hold, the paper's 1 kHz
/// loop). Profile breakpoints (force onset, end of a pulse) inside a period
/// are stepped to exactly.
///
/// Integrator: Simbody's Runge–Kutta–Merson (4th order, error controlled),
/// accuracy 1e-9 by default (PlantOptions; RK3, RK2 and SemiExplicitEuler2
/// selectable); its real accuracy is measured against the CVODE reference
/// (cdi-bench-plant).
///
/// A planar arm is the chain ToSerialChain makes of it (revolute joints
/// about z, link frames at the previous link's distal end); its dynamics
/// here are held against the planar closed forms (arm_dynamics.h,
/// simbody_planar_test).
///
/// External forces are 3-D point forces on any link; the obstacle is a
/// wall (a half-space) that every link's collision spheres touch through
/// Simbody's compliant contact (Hertz elastic force, Hunt–Crossley
/// dissipation, frictionless).

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "cdi/model/arm.h"
#include "cdi/model/serial_chain.h"
#include "cdi/model/types.h"
#include "cdi/plant/arm_plant.h"
#include "cdi/plant/scenario.h"

namespace cdi::plant {

/// A prescribed point force on one link of a chain (scenario.h).
using ChainForce = ForceSpec;

/// An obstacle the links' collision spheres can hit: the scenario's wall (a
/// half-space) or ball fixed in the world (e.g. a person's arm in the
/// workspace), ObstacleSpec (scenario.h). The chain constructor reads its
/// shape, surface, contact material and appear_time; its sphere fields are
/// the Arm + Scenario constructor's (ObstacleSpec::scenario_sphere).
using ChainObstacle = ObstacleSpec;

/// One active external force on a chain, evaluated (ground truth; scenario.h).
using ChainAppliedForce = AppliedForce;

class SimbodyChainPlant final : public ArmPlant {
 public:
  /// @param chain the arm (validated by ValidateSerialChain)
  /// @param forces prescribed forces; their links must exist
  /// @param obstacle a wall, or none
  /// @throws std::invalid_argument for an invalid chain, a force on a link
  ///         that does not exist, or a wall normal that is not a unit vector
  /// @param options control period, integrator and accuracy
  SimbodyChainPlant(const model::SerialChain& chain, std::vector<ChainForce> forces,
                    const std::optional<ChainObstacle>& obstacle, const PlantOptions& options);
  /// Any arm with a scenario's forces and obstacle: the arm's collision
  /// spheres and the scenario's own sphere (ObstacleSpec::scenario_sphere)
  /// touch it.
  /// @param arm the arm
  /// @param scenario its forces and, if it has one, its obstacle
  /// @param options control period, integrator and accuracy
  /// @throws std::invalid_argument as the chain constructor does, and for an
  ///   obstacle that no sphere of the arm or the scenario can touch
  SimbodyChainPlant(const model::Arm& arm, const Scenario& scenario, const PlantOptions& options);
  ~SimbodyChainPlant();
  SimbodyChainPlant(const SimbodyChainPlant&) = delete;
  SimbodyChainPlant& operator=(const SimbodyChainPlant&) = delete;

  /// Sets time 0 and the state; for a rigid chain theta/thetad are ignored.
  /// @throws std::invalid_argument on wrong sizes
  /// @param q link positions [rad | m], size n
  /// @param qd link velocities [rad/s | m/s], size n
  /// @param theta motor positions, link side [rad | m], size n; ignored if rigid
  /// @param thetad motor velocities, link side [rad/s | m/s], size n; ignored if rigid
  void Reset(const model::JointVector& q, const model::JointVector& qd, const model::JointVector& theta,
             const model::JointVector& thetad);
  /// Sets time 0, links at (q, q̇), and for flexible joints the motors where
  /// the springs carry Simbody's own C q̇ + g + τ_f at q̈ = 0 (θ̇ = q̇).
  /// @param q link positions [rad | m], size n
  /// @param qd link velocities [rad/s | m/s], size n
  void ResetOnTrajectory(const model::JointVector& q, const model::JointVector& qd) override;

  /// Advances one control period holding `motor_torque` [N·m | N] constant.
  /// @throws std::invalid_argument unless n finite torques are given
  /// @param motor_torque the torque held over the period [N·m | N], size n, finite
  void Step(const model::JointVector& motor_torque) override;

  /// The chain simulated.
  const model::SerialChain& chain() const;
  /// The true state at the current time.
  const PlantState& state() const override { return state_; }
  /// Control periods stepped since the reset.
  long step_index() const override { return step_index_; }
  /// Motor torque held over the last period [N·m | N].
  const model::JointVector& applied_torque() const override { return applied_torque_; }
  double control_period() const override;

  /// Forces acting now, evaluated; reuses `out`'s capacity.
  /// @param out written: one entry per active force (cleared first); not null
  void ActiveForces(std::vector<ChainAppliedForce>* out) const override;
  /// True external joint torque τ_e = Σ Jᵀ F now (Simbody's system Jacobian) [N·m].
  model::JointVector ExternalJointTorque() const override;
  /// Mechanical energy from Simbody (kinetic + gravity + springs) [J].
  double Energy() const override;
  /// Integrator steps taken so far (cost).
  long integrator_steps() const override;
  /// Forward-dynamics evaluations so far (cost).
  long dynamics_evaluations() const override;

  // Simbody's own dynamics terms at the current state (link mobilities), for
  // holding the Pinocchio model against them.
  /// Simbody's M(q) at the current state [kg·m² | kg], n × n.
  model::JointMatrix SimbodyMassMatrix() const;
  /// C q̇ (Simbody's residual at u̇ = 0 without applied forces) [N·m].
  model::JointVector SimbodyCoriolisTimesVelocity() const;
  /// Simbody's g(q) at the current state [N·m], size n.
  model::JointVector SimbodyGravityTorque() const;
  /// Linear Jacobian of a link-fixed point, 3 × n [m/rad].
  /// @param link the link, 0-based, in [0, n)
  /// @param point_in_link the point in the link frame [m]
  /// @returns the 3 × n Jacobian
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, model::kMaxJoints> SimbodyPointJacobian(
      int link, const Eigen::Vector3d& point_in_link) const;
  /// World position of a link-fixed point [m].
  /// @param link the link, 0-based, in [0, n)
  /// @param point_in_link the point in the link frame [m]
  /// @returns the point in the world [m]
  Eigen::Vector3d SimbodyPointPosition(int link, const Eigen::Vector3d& point_in_link) const;
  /// Jᵀ F from Simbody for a world force F [N] at a link-fixed point [N·m].
  /// @param link the link, 0-based, in [0, n)
  /// @param point_in_link the point in the link frame [m]
  /// @param force_world the force in world axes [N]
  /// @returns Jᵀ F, size n [N·m]
  model::JointVector SimbodyJacobianTransposeForce(int link, const Eigen::Vector3d& point_in_link,
                                                   const Eigen::Vector3d& force_world) const;

  struct Impl;  ///< Simbody types; opaque to users

 private:
  void ReadState();
  std::unique_ptr<Impl> impl_;
  PlantState state_;
  model::JointVector applied_torque_;
  long step_index_ = 0;
};

}  // namespace cdi::plant
