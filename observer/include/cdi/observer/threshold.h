#pragma once
/// @file
/// Dynamic threshold, paper eq. (15): r_th = r0 + K4 |q̇| ± K5, per joint.
/// The paper's text leaves open whether K4|q̇| shifts the band or widens it;
/// both are offered and every result names the one it used:
///   kShifted (literal reading): [r0 + K4|q̇| − K5,  r0 + K4|q̇| + K5]
///   kWidened:                   [r0 − K4|q̇| − K5,  r0 + K4|q̇| + K5]
/// r0 is a constant per joint, or a table r0(t) along the calibrated
/// trajectory (linear interpolation in t, optionally periodic).
/// Before `active_after` (the observers' start-up transient, which calibration
/// skips too) the band is infinite: nothing is detected.

#include <string>
#include <vector>

#include "cdi/model/types.h"

namespace cdi::observer {

enum class BandMode { kShifted = 0, kWidened = 1 };

/// What a threshold was calibrated for (cdi/observer/threshold_identity.h).
struct ThresholdIdentity {
  std::string detector_kind;  ///< e.g. "second_order"
  std::string detector_name;  ///< the observer config's name
  std::string detector_hash;  ///< ParameterHash of ObserverConfigText
  std::string arm_name;
  std::string arm_kind;  ///< "rigid" | "flexible"
  int arm_joints = 0;
  std::string arm_hash;     ///< ParameterHash of ArmParameterText
  std::string sensor_name;  ///< the sensor profile's name, or "recording"
  std::string sensor_hash;  ///< ParameterHash of its parameters (or of the recordings' names)
  /// The detector's nominal sample period it was calibrated at [s] (a GLR's
  /// windows are counted in samples, every band is fitted on samples at
  /// it); 0 when the file does not say (key `identity.sample_period`).
  double sample_period = 0.0;
};

struct Threshold {
  BandMode mode = BandMode::kWidened;
  model::JointVector r0;                     ///< [N·m] (used when the table is empty)
  model::JointVector k4;                     ///< [N·m·s/rad]
  model::JointVector k5;                     ///< [N·m]
  std::vector<double> table_time;            ///< r0 table sample times [s], increasing
  std::vector<model::JointVector> table_r0;  ///< r0 at those times [N·m]
  double table_period = 0.0;                 ///< > 0: t is taken modulo this [s]
  double active_after = 0.0;                 ///< no detection before this time [s]
  /// > 0: a joint test (the GLR). Alarm when its statistic g > joint_limit;
  /// the band (for isolation and plots) is r0 ± √joint_limit · scale_j.
  double joint_limit = 0.0;
  /// The detector's model as calibration identified it (model-error
  /// compensation fitted on the calibration motions): the link-side dynamic
  /// parameters π of cdi/model/arm_parameters.h, per link (m, m·c_x, m·c_y,
  /// I_O, f_v, f_c); the band above was fitted with that model, so the
  /// detector must run it (ObserverConfig::Identified). Empty: the config's
  /// own model. See sim/include/cdi/sim/calibration.h.
  Eigen::VectorXd model_parameters;
  /// The detector, arm and sensor it was calibrated for (required in a file).
  ThresholdIdentity identity;

  /// r0 at time t [N·m].
  /// @param t time since the start [s] (modulo table_period if > 0)
  /// @returns r0(t), size n [N·m]
  model::JointVector R0(double t) const;
  /// Band at time t for measured speed q̇.
  /// @param t time since the start [s]
  /// @param qd measured joint velocities [rad/s | m/s], size n
  /// @param lower written: lower edge per joint [N·m], size n; not null
  /// @param upper written: upper edge per joint [N·m], size n; not null
  void Band(double t, const model::JointVector& qd, model::JointVector* lower, model::JointVector* upper) const;
  /// The same, for a detector whose band is measured in `scale` (joint tests).
  /// @param t time since the start [s]
  /// @param qd measured joint velocities [rad/s | m/s], size n
  /// @param scale the joint test's standard deviation per joint [N·m], size n
  /// @param lower written: lower edge per joint [N·m], size n; not null
  /// @param upper written: upper edge per joint [N·m], size n; not null
  void Band(double t, const model::JointVector& qd, const model::JointVector& scale, model::JointVector* lower,
            model::JointVector* upper) const;
  /// A joint test's alarm at time t for statistic g (false before active_after).
  /// @param t time since the start [s]
  /// @param g the joint statistic [−], ≥ 0
  /// @returns true if the alarm is raised
  bool JointAlarm(double t, double g) const { return joint_limit > 0.0 && t >= active_after && g > joint_limit; }
  /// A joint test's band half-width in standard deviations (√joint_limit; 0 otherwise).
  double JointBandSigmas() const;
};

/// Reads a threshold file (written by cdi-calibrate or cdi-sweep; keys:
/// docs/reference/config.md). A file without `identity` is an error that
/// says how to regenerate it.
/// @param path the threshold file
/// @param num_joints n, the size of every per-joint entry
/// @returns the threshold
/// @throws ConfigError naming file, key, value and expectation on a bad, missing or unknown key
/// @throws std::invalid_argument for a file without `identity`, naming how to regenerate it
Threshold LoadThreshold(const std::string& path, int num_joints);
/// Writes one in the same format (`comment` goes into the header), atomically
/// (cdi/common/atomic_file.h).
/// @param tool the program's name for the `replacing PATH` notice ("" = none)
/// @throws FileError naming the path and the system's reason; the file is then untouched
/// @param th the threshold written
/// @param path the file written (replaced if it exists)
/// @param comment written into the file's header
void SaveThreshold(const Threshold& th, const std::string& path, const std::string& comment,
                   const std::string& tool = "");

/// @param m the band mode
/// @returns its name in a threshold file ("shifted" or "widened")
const char* BandModeName(BandMode m);

}  // namespace cdi::observer
