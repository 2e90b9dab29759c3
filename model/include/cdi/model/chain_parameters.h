#pragma once
/// @file
/// The dynamic parameters of any serial chain as one vector π in which the
/// link-side dynamics with friction are linear,
///   M(q) q̈ + C(q,q̇) q̇ + g(q) + τ_f(q̇) = Y(q, q̇, q̈) π,
/// the spatial counterpart of the planar arms' arm_parameters.h. Per link i
/// (the link joint i carries, with its welded parts), kChainParametersPerLink
/// entries in this order:
///   π_i = (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz, f_v, f_c)
/// — the first ten are Pinocchio's standard inertial parameters
/// (Inertia::toDynamicParameters): mass [kg], first moment m·c [kg·m] with c
/// the COM in the link frame, and the inertia tensor about the link frame's
/// origin (not the COM), in link axes, I_O = I_c + m (|c|² 1 − c cᵀ)
/// [kg·m²]; then the joint's viscous [N·m·s/rad] and Coulomb [N·m] friction
/// of serial_chain.h (τ_f = f_v q̇ + f_c tanh(q̇ / v_s); v_s is not in π).
/// Gravity, the joints' geometry, v_s and a flexible chain's transmission
/// (rotor inertia, stiffness, damping, motor friction) stay as the chain has
/// them.

#include <Eigen/Core>
#include <string>

#include "cdi/model/chain_dynamics.h"
#include "cdi/model/serial_chain.h"

namespace cdi::model {

/// Entries of π per link: 10 inertial + 2 friction.
inline constexpr int kChainParametersPerLink = kInertialParametersPerLink + 2;

/// π of `chain` (size kChainParametersPerLink × joints), from each link's
/// total mass properties (LinkMassProperties) and its joint's friction.
/// @param chain the chain
/// @returns π, size kChainParametersPerLink × n
Eigen::VectorXd ChainParameters(const SerialChain& chain);

/// What makes π physically inconsistent for `chain`, or "" if nothing: per
/// link, a mass > 0, an inertia about the COM I_c = I_O − m(|c|²1 − ccᵀ)
/// that is positive definite and whose principal moments satisfy the
/// triangle inequalities (λ_a + λ_b ≥ λ_c to ValidateSerialChain's
/// rounding tolerance: a lamina sits on that boundary), and friction ≥ 0;
/// all finite: exactly the π whose chain ValidateSerialChain accepts. The text
/// names the link (1-based, its URDF name and joint) and what is wrong.
/// @param chain the chain π belongs to (its joint count and names)
/// @param parameters π, size kChainParametersPerLink × joints
/// @returns the first problem found, or "" if π is consistent
std::string ChainParameterProblem(const SerialChain& chain, const Eigen::VectorXd& parameters);

/// `chain` with every link's mass, COM, inertia and joint friction taken
/// from π. Each link's bodies become one body (the link's own name, pose
/// identity) with the link's total mass properties: the dynamics are the
/// same, the split into welded parts is not kept (a model of the detectors,
/// not a plant description). Geometry, limits, collision spheres, gravity
/// and the transmission are kept.
/// @throws std::invalid_argument if π has the wrong size or is not
///   physically consistent (the message is ChainParameterProblem's)
/// @param chain the chain whose geometry, limits and transmission are kept
/// @param parameters π, size kChainParametersPerLink × n
/// @returns the chain with π's mass properties and frictions
SerialChain WithChainParameters(const SerialChain& chain, const Eigen::VectorXd& parameters);

/// A scale per entry of π for `chain` (the entry's magnitude, or a floor
/// from the link's mass and a length L where it is smaller: 0.1 m, 0.1 m·L,
/// 0.1 m·L², 1e-3 for friction; L the larger of the link's COM distance,
/// its next joint's offset and 0.05 m), for well-conditioned least squares.
/// @param chain the chain
/// @returns the scales, size kChainParametersPerLink × n, each > 0
Eigen::VectorXd ChainParameterScales(const SerialChain& chain);

/// The regressor Y (n × kChainParametersPerLink·n) of the link-side
/// dynamics with friction: Y π = InverseDynamics + JointFrictionTorque
/// (Pinocchio's computeJointTorqueRegressor for the inertial columns, q̇_i
/// and tanh(q̇_i / v_s) in joint i's friction columns). Allocates its
/// result: not for the 1 kHz loop.
/// @param q [rad | m], @param qd [rad/s | m/s], @param qdd [rad/s² | m/s²], each size n
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @returns Y, n × kChainParametersPerLink·n
Eigen::MatrixXd ChainRegressor(const ChainModel& model, ChainData& data, const JointVector& q, const JointVector& qd,
                               const JointVector& qdd);

}  // namespace cdi::model
