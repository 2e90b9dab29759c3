#pragma once
/// @file
/// What a threshold file was calibrated for (ThresholdIdentity): the detector
/// (kind, config name, a hash of its parameters), the arm (name, kind,
/// joints, a hash of its parameters) and the sensor. cdi-calibrate and
/// cdi-sweep write it; cdi-observer refuses a threshold whose identity is not
/// its own detector's and arm's (a GLR limit given to the second-order
/// observer read as a ±5.7 N·m band and missed the collision).

#include <string>

#include "cdi/model/arm.h"
#include "cdi/observer/observer_config.h"
#include "cdi/observer/threshold.h"

namespace cdi::observer {

/// 64-bit FNV-1a of `text` as 16 hex digits (an identity, not a security hash).
/// @param text the text hashed
/// @returns 16 lowercase hex digits
std::string ParameterHash(const std::string& text);

/// The arm's parameters as text (17 digits, every field): what the arm hash
/// covers (a planar arm's planar parameters, a spatial arm's chain).
/// @param arm the arm
/// @returns the text
std::string ArmParameterText(const model::Arm& arm);

/// The config's kind as written in its YAML (first_order, second_order, ...).
/// @param kind the detector family
/// @returns its YAML name
std::string ObserverKindName(ObserverKind kind);

/// The identity of a threshold calibrated for `detector` on `arm` with the
/// sensor `sensor_name` whose parameters read `sensor_text`.
/// @param detector the detector config calibrated (as read, before an identified model)
/// @param arm the arm calibrated on
/// @param sensor_name the sensor profile's name, or "recording"
/// @param sensor_text the sensor's parameters as text (hashed)
/// @param sample_period the detector's nominal sample period [s] (0: not said)
/// @returns the identity
ThresholdIdentity MakeThresholdIdentity(const ObserverConfig& detector, const model::Arm& arm,
                                        const std::string& sensor_name, const std::string& sensor_text,
                                        double sample_period);

/// How far apart a threshold's calibrated period and the detector's nominal
/// period may be [relative]: a recording's nominal period is an estimate
/// from its jittered rows (cdi-import), and the detectors integrate over the
/// true intervals; 1 % apart the bands and windows are the same to within
/// their calibration's own spread.
inline constexpr double kThresholdPeriodTolerance = 0.01;

/// Throws ConfigError naming `path`, identity.sample_period, the period it
/// holds and `period`, if the threshold says it was calibrated at another
/// nominal sample period than `period` (more than kThresholdPeriodTolerance
/// apart); a file that does not say is not checked.
/// @param th the threshold read
/// @param path its file (named in the error)
/// @param period the detector's nominal sample period [s]
/// @param source where `period` comes from, for the message (e.g. "the log's control period")
void CheckThresholdPeriod(const Threshold& th, const std::string& path, double period, const std::string& source);

/// Throws ConfigError naming `path`, the identity key, what the file holds and
/// what `detector` and `arm` expect, if the threshold was calibrated for
/// another detector or arm. `detector` is the config as read (before the
/// threshold's identified model is applied).
/// @param th the threshold read
/// @param path its file (named in the error)
/// @param detector the detector config as read
/// @param arm the arm the detector runs on
void CheckThresholdIdentity(const Threshold& th, const std::string& path, const ObserverConfig& detector,
                            const model::Arm& arm);

}  // namespace cdi::observer
