#pragma once
/// @file
/// The one place that names cdi's LCM channels. Every process prepends the
/// same `--prefix` (default "") so that concurrent runs stay apart. The
/// Python tools (python/cdi_tools/paths.py) read this header.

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

/// The LCM URL every cdi process uses unless given --lcm-url: UDP multicast,
/// TTL 0 (never leaves the host), and a 4 MiB socket receive buffer. LCM
/// delivers every packet on the port to every process's socket; with the
/// kernel default (≈208 KiB, ≈300 packets) a process starved for ~10 ms of
/// a flat-out lockstep run lost packets, and one lost ARM_STATE stalls the
/// lockstep loop until its timeout. The kernel caps the buffer at
/// net.core.rmem_max. The Python tools (python/cdi_tools/paths.py) read this.
inline constexpr char kDefaultUrl[] = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

/// prefix + name.
inline std::string Name(const std::string& prefix, const char* name) { return prefix + name; }

}  // namespace cdi::channels
