#pragma once
/// @file
/// The arm's dynamic parameters as one vector in which the link-side
/// dynamics are linear (the standard parametrization of robot
/// identification; Khalil & Dombre, ch. 12). Per link i, in this order:
///   π_i = (m_i, m_i c_x,i, m_i c_y,i, I_O,i, f_v,i, f_c,i)
/// with c the COM in the link frame [m], I_O = I_com + m |c|² the moment of
/// inertia about the joint axis [kg·m²], f_v and f_c the joint's viscous
/// [N·m·s/rad] and Coulomb [N·m] friction. M(q), C(q,q̇), g(q) and τ_f(q̇) are
/// then linear in π: M(q)q̈ + C q̇ + g + τ_f = Y(q, q̇, q̈) π, so any quantity
/// linear in the dynamics (a momentum observer's residual, in particular)
/// changes by exactly Y δπ when π does. Lengths, gravity, the tanh smoothing
/// and a flexible arm's transmission (B, K, D, motor friction) are not in π:
/// they stay as the model has them.

#include <Eigen/Core>

#include "cdi/model/arm_model.h"

namespace cdi::model {

/// Parameters per link in the vector.
inline constexpr int kParametersPerLink = 6;

/// π of `model` (size kParametersPerLink × links).
/// @param model the planar arm
/// @returns π, size kParametersPerLink × n
Eigen::VectorXd DynamicParameters(const ArmModel& model);

/// `model` with its link masses, COMs, inertias and joint frictions taken
/// from π. Throws std::invalid_argument if π has the wrong size or a link's
/// mass is not positive (its COM would be undefined). The COM inertia it
/// implies, I_O − m|c|², may come out negative for a π far from physical:
/// the dynamics stay the linear function of π all the same.
/// @param model the arm whose geometry and transmission are kept
/// @param parameters π, size kParametersPerLink × n, every link mass > 0
/// @returns the arm with π's parameters
/// @throws std::invalid_argument for a wrong size or a mass ≤ 0 (link 1-based)
ArmModel WithDynamicParameters(const ArmModel& model, const Eigen::VectorXd& parameters);

/// A scale per entry of π for `model` (the entry's magnitude, or a floor
/// from the link's mass and length where it is zero), for well-conditioned
/// least squares.
/// @param model the planar arm
/// @returns the scales, size kParametersPerLink × n, each > 0
Eigen::VectorXd DynamicParameterScales(const ArmModel& model);

}  // namespace cdi::model
