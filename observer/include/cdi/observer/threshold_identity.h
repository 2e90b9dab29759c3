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

namespace cdi {

/// 64-bit FNV-1a of `text` as 16 hex digits (an identity, not a security hash).
std::string ParameterHash(const std::string& text);

/// The arm's parameters as text (17 digits, every field): what the arm hash
/// covers (a planar arm's planar parameters, a spatial arm's chain).
std::string ArmParameterText(const Arm& arm);

/// The config's kind as written in its YAML (first_order, second_order, ...).
std::string ObserverKindName(ObserverKind kind);

/// The identity of a threshold calibrated for `detector` on `arm` with the
/// sensor `sensor_name` whose parameters read `sensor_text`.
ThresholdIdentity MakeThresholdIdentity(const ObserverConfig& detector, const Arm& arm,
                                        const std::string& sensor_name, const std::string& sensor_text);

/// Throws ConfigError naming `path`, the identity key, what the file holds and
/// what `detector` and `arm` expect, if the threshold was calibrated for
/// another detector or arm. `detector` is the config as read (before the
/// threshold's identified model is applied).
void CheckThresholdIdentity(const Threshold& th, const std::string& path, const ObserverConfig& detector,
                            const Arm& arm);

}  // namespace cdi
