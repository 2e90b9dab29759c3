#pragma once
/// @file
/// Observer configuration (config/observers/*.yaml): kind, gains, friction
/// compensation, and the observer's model error against the nominal arm.

#include <string>

#include "cdi/model/arm.h"
#include "cdi/model/arm_parameters.h"
#include "cdi/model/chain_parameters.h"
#include "cdi/observer/kalman_momentum_observer.h"
#include "cdi/observer/momentum_glr.h"
#include "cdi/observer/momentum_observer.h"
#include "cdi/observer/sliding_mode_observer.h"

namespace cdi::observer {

struct ObserverConfig {
  std::string name;
  ObserverGains gains;          ///< kind, and the observers' gains
  MomentumGlrConfig glr;        ///< kind kMomentumGlr: the test's windows and noise scale
  SlidingModeGains sliding;     ///< kind kSlidingMode
  KalmanObserverConfig kalman;  ///< kind kKalman
  bool friction_compensation = true;
  double model_mass_scale = 1.0;      ///< observer model mass = nominal mass × this
  double model_friction_scale = 1.0;  ///< observer model friction = nominal × this
  /// The calibrated model (Threshold::model_parameters): when set, the link
  /// masses, COMs, inertias and joint frictions of the model are these
  /// identified ones (a planar arm's π, cdi/model/arm_parameters.h; any
  /// other chain's, cdi/model/chain_parameters.h), whatever the scales
  /// above say. Empty: the scaled nominal arm.
  Eigen::VectorXd identified_parameters;

  /// The observer's model of `nominal_arm`.
  /// @throws std::invalid_argument for identified parameters of the wrong
  ///   size or (a chain's) not physically consistent
  /// @param nominal_arm the arm as described (config/arms, config/robots)
  /// @returns the scaled or identified model
  model::Arm Model(const model::Arm& nominal_arm) const;
  /// This config with the identified parameters `parameters` (empty: as is).
  /// @param parameters π as Threshold::model_parameters holds it, or empty
  /// @returns the config with those parameters
  ObserverConfig Identified(const Eigen::VectorXd& parameters) const {
    ObserverConfig c = *this;
    if (parameters.size() > 0) c.identified_parameters = parameters;
    return c;
  }
};

/// Reads an observer config (keys: docs/reference/config.md), per kind:
/// first_order: key k_o [1/s]; second_order: k1 [1/s], k2 [1/s²], k3 [1/s];
/// momentum_glr: windows [samples], baseline [samples], noise_std [rad],
/// optional max_gap and long_interval [s];
/// sliding_mode: t1, t2, s1, s2 per joint; kalman: torque_rate_variance
/// [(N·m)²/s], velocity_noise_std [rad/s];
/// model_friction_scale is optional (default 1).
/// @param path the YAML file
/// @param num_joints n, the size of every per-joint gain
/// @returns the config
/// @throws ConfigError naming file, key, value and expectation on a bad, missing or unknown key
ObserverConfig LoadObserverConfig(const std::string& path, int num_joints);
/// The config as its YAML text (no comment; numbers to 17 digits, exact):
/// what SaveObserverConfig writes, and what a threshold's identity hashes.
/// @param config the config
/// @returns the YAML text
std::string ObserverConfigText(const ObserverConfig& config);
/// Writes `config` in the format LoadObserverConfig reads (numbers exact to
/// the last bit), so a generated observer can be run by cdi-observer.
/// Written atomically (cdi/common/atomic_file.h); @throws FileError naming the path and the reason.
/// @param config the config written
/// @param path the file written (replaced if it exists)
/// @param comment written as the file's header comment ("" = none)
/// @param tool the program's name for the `replacing PATH` notice ("" = none)
void SaveObserverConfig(const ObserverConfig& config, const std::string& path, const std::string& comment,
                        const std::string& tool = "");

}  // namespace cdi::observer
