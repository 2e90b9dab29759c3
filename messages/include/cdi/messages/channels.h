#pragma once
/// @file
/// The one place that names cdi's LCM channels. Every process prepends the
/// same `--prefix` (default "") so that concurrent runs stay apart. The
/// Python tools (python/cdi_tools/channels.py) read this header.

#include <string>

namespace cdi::channels {

inline constexpr char kArmState[] = "ARM_STATE";              ///< cdi.arm_state_t, plant → all
inline constexpr char kArmCommand[] = "ARM_COMMAND";          ///< cdi.arm_command_t, reaction → plant
inline constexpr char kGroundTruth[] = "GROUND_TRUTH";        ///< cdi.ground_truth_t, plant → logs
inline constexpr char kObserverStatus[] = "OBSERVER_STATUS";  ///< cdi.observer_status_t (+ suffix per observer)
inline constexpr char kCollisionEvent[] = "COLLISION_EVENT";  ///< cdi.collision_event_t (+ suffix)
inline constexpr char kReactionStatus[] = "REACTION_STATUS";  ///< cdi.reaction_status_t
inline constexpr char kHealth[] = "HEALTH";                   ///< cdi.health_t, every process
inline constexpr char kOperator[] = "OPERATOR";               ///< cdi.operator_command_t

/// prefix + name.
inline std::string Name(const std::string& prefix, const char* name) { return prefix + name; }

}  // namespace cdi::channels
