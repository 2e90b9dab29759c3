#pragma once
// Internal to cdi_model: the URDF reader without the final
// ValidateSerialChain, for the robot YAML, which overrides parameters
// (inertials of massless links, for one) before it validates.

#include <string>
#include <utility>

#include "cdi/model/urdf.h"

namespace cdi::model::internal {

/// A UrdfError caused by the options (root_link, tip_link, locked_joints)
/// rather than the file: the robot YAML reports it under its own key.
class UrdfOptionError : public UrdfError {
 public:
  UrdfOptionError(const std::string& what, std::string option_name, std::string option_value, std::string expectation)
      : UrdfError(what),
        option(std::move(option_name)),
        value(std::move(option_value)),
        expected(std::move(expectation)) {}
  std::string option;    ///< root_link | tip_link | locked_joints
  std::string value;     ///< the value given
  std::string expected;  ///< what was expected
};

/// ChainFromUrdf without ValidateSerialChain. Every link the chain carries
/// (path and welded links) is a BodyPart named after its URDF link.
SerialChain ReadUrdfChain(const std::string& urdf_path, const UrdfChainOptions& options);

}  // namespace cdi::model::internal
