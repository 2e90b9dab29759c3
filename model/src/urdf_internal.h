#pragma once
// Internal to cdi_model: the URDF reader without the final
// ValidateSerialChain, for the robot YAML, which overrides parameters
// (inertials of massless links, for one) before it validates.

#include "cdi/model/urdf.h"

namespace cdi::internal {

/// ChainFromUrdf without ValidateSerialChain. Every link the chain carries
/// (path and welded links) is a BodyPart named after its URDF link.
SerialChain ReadUrdfChain(const std::string& urdf_path, const UrdfChainOptions& options);

}  // namespace cdi::internal
