#pragma once
/// @file
/// Motions for any serial chain: configurations drawn inside the joint
/// limits that keep the arm clear of the surface it stands on, and
/// minimum-jerk moves between two of them within the joints' velocity
/// limits. Seeded: the same engine state gives the same motion.

#include <random>

#include "cdi/model/chain_dynamics.h"
#include "cdi/model/trajectory.h"

namespace cdi::model {

/// What a drawn configuration must satisfy.
struct ReachOptions {
  /// Fraction of each joint's range kept free at either end, in [0, 0.5).
  double limit_margin = 0.1;
  /// Every collision sphere (but those of the first link, which turns on
  /// the mount) and the tool point stay this far above the world plane
  /// z = 0 (the table the robot stands on) [m].
  double floor_clearance = 0.05;
  /// Range drawn for a joint without position limits [rad | m]: [-this, this].
  double unlimited_range = 3.14159265358979;
  /// Attempts before giving up.
  int max_tries = 10000;
};

/// A configuration with every joint inside its limits less the margin and
/// the arm clear of the floor (ReachOptions).
/// @throws std::runtime_error naming the chain if no draw satisfies it
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param rng the random generator drawn from (fixed seed for reproducibility)
/// @param options the limits margin, floor clearance and number of tries
/// @returns q, size n [rad | m]
JointVector RandomReachableConfiguration(const ChainModel& model, ChainData& data, std::mt19937_64& rng,
                                         const ReachOptions& options);

/// True if `q` satisfies ReachOptions (limits with margin, floor clearance).
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param options the limits margin and floor clearance
/// @returns whether `q` satisfies them
bool IsReachable(const ChainModel& model, ChainData& data, const JointVector& q, const ReachOptions& options);

/// A minimum-jerk move back and forth between two reachable configurations
/// (Trajectory::Kind::kMinimumJerk) whose every point on the joint-space
/// path is reachable too, timed so that no joint exceeds `speed_fraction`
/// of its velocity limit (peak speed 1.875 |Δq| / T), at least
/// `min_move_time` per move, with `dwell` at each end.
/// @param speed_fraction in (0, 1]
/// @param min_move_time [s], @param dwell [s]
/// @throws std::runtime_error if no reachable pair is found
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param rng the random generator drawn from
/// @param options what both end points and the path must satisfy
/// @returns the move (q0, q1, move_time, dwell)
Trajectory RandomMinimumJerkMove(const ChainModel& model, ChainData& data, std::mt19937_64& rng,
                                 const ReachOptions& options, double speed_fraction, double min_move_time,
                                 double dwell);

/// A sinusoid about a reachable configuration (Trajectory::Kind::kSinusoid),
/// q_d = q0 + a sin(2π f t), whose every point is reachable: per joint the
/// frequency f drawn uniformly in [min_frequency, max_frequency] and the
/// amplitude `amplitude_fraction` of the joint's range (less the margins),
/// cut so that no joint exceeds `speed_fraction` of its velocity limit
/// (peak speed 2π f a); the centre is redrawn until the whole path (checked
/// over the longest joint's period) stays reachable.
/// @param amplitude_fraction in (0, 0.5]
/// @param min_frequency, max_frequency [Hz], 0 < min ≤ max
/// @param speed_fraction in (0, 1]
/// @throws std::invalid_argument for parameters out of range
/// @throws std::runtime_error if no reachable centre is found
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param rng the random generator drawn from
/// @param options what every point of the path must satisfy
/// @returns the sinusoid (q0, amplitude, frequency)
Trajectory RandomSinusoid(const ChainModel& model, ChainData& data, std::mt19937_64& rng, const ReachOptions& options,
                          double amplitude_fraction, double min_frequency, double max_frequency, double speed_fraction);

}  // namespace cdi::model
