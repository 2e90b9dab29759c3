#pragma once
/// @file
/// The sensor part of a threshold's identity (cdi/observer/threshold_identity.h):
/// a sensor profile's parameters as text, for its hash.
#include <sstream>
#include <string>

#include "cdi/plant/sensor_model.h"

namespace cdi::apps {

inline std::string SensorParameterText(const plant::SensorProfile& s) {
  std::ostringstream o;
  o.precision(17);
  o << "name " << s.name << "\nencoder_counts_per_rev " << s.encoder_counts_per_rev << "\nposition_noise_std "
    << s.position_noise_std << "\nvelocity_by_difference " << s.velocity_by_difference << "\nvelocity_noise_std "
    << s.velocity_noise_std << "\n";
  return o.str();
}

}  // namespace cdi::apps
