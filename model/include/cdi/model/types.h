#pragma once
/// @file
/// Fixed-capacity Eigen types for joint-space quantities. Their storage is
/// inline (no heap), so the 1 kHz loop never allocates.

#include <Eigen/Core>

namespace cdi::model {

/// Largest number of joints any cdi arm may have: the 7 of the largest
/// shipped arms (Panda, xArm7). It stays below Eigen's
/// EIGEN_CACHEFRIENDLY_PRODUCT_THRESHOLD (8): from that capacity on, Eigen
/// takes its general matrix–vector kernel for these types, which rounds
/// differently, and every figure of the planar arms moves in its last digits.
inline constexpr int kMaxJoints = 7;

/// Joint-space vector (angles [rad], velocities [rad/s], torques [N·m], ...).
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;
/// Joint-space square matrix (mass matrix [kg·m²], Coriolis matrix, gains).
using JointMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;
/// Planar point Jacobian: 2 × n, maps q̇ [rad/s] to point velocity [m/s].
using PlanarJacobian = Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, kMaxJoints>;

}  // namespace cdi::model
