#pragma once
/// @file
/// Observer configuration (config/observers/*.yaml): kind, gains, friction
/// compensation, and the observer's model error against the nominal arm.

#include <string>

#include "cdi/model/arm_model.h"
#include "cdi/observer/momentum_glr.h"
#include "cdi/observer/momentum_observer.h"

namespace cdi {

struct ObserverConfig {
  std::string name;
  ObserverGains gains;           ///< kind, and the observers' gains
  MomentumGlrConfig glr;         ///< kind kMomentumGlr: the test's windows and noise scale
  bool friction_compensation = true;
  double model_mass_scale = 1.0;      ///< observer model mass = nominal mass × this
  double model_friction_scale = 1.0;  ///< observer model friction = nominal × this
  /// Per joint, on top of model_friction_scale: the calibrated compensation
  /// (Threshold::friction_correction; empty = none).
  JointVector friction_correction;

  /// The observer's model of `nominal_arm`.
  ArmModel Model(const ArmModel& nominal_arm) const {
    ArmModel m = WithFrictionScale(WithMassScale(nominal_arm, model_mass_scale), model_friction_scale);
    for (Eigen::Index j = 0; j < friction_correction.size() && j < static_cast<Eigen::Index>(m.links.size()); ++j) {
      const double c = friction_correction[j];
      auto& link = m.links[static_cast<std::size_t>(j)];
      link.viscous_friction *= c;
      link.coulomb_friction *= c;
      if (m.flexible) {
        auto& fl = m.flexibility[static_cast<std::size_t>(j)];
        fl.motor_viscous_friction *= c;
        fl.motor_coulomb_friction *= c;
      }
    }
    return m;
  }

  /// This config with a calibrated threshold's compensation applied.
  ObserverConfig Compensated(const JointVector& correction) const {
    ObserverConfig c = *this;
    c.friction_correction = correction;
    return c;
  }
};

/// first_order: key k_o [1/s]; second_order: k1 [1/s], k2 [1/s²], k3 [1/s];
/// momentum_glr: windows [samples], baseline [samples], noise_std [rad];
/// model_friction_scale is optional (default 1).
ObserverConfig LoadObserverConfig(const std::string& path, int num_joints);
/// Writes `config` in the format LoadObserverConfig reads (numbers exact to
/// the last bit), so a generated observer can be run by cdi-observer.
void SaveObserverConfig(const ObserverConfig& config, const std::string& path, const std::string& comment);

}  // namespace cdi
