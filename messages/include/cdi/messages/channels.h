#pragma once
/// @file
/// The one place that names cdi's LCM channels. Every process prepends the
/// same `--prefix` (default "") so that concurrent runs stay apart. The
/// Python tools (python/cdi_tools/paths.py) read this header.

#include <string>
#include <string_view>

namespace cdi::messages::channels {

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

/// Traffic by need: each channel travels on a port of its own class, the
/// URL's port + this offset, so that a socket receives only the classes its
/// process subscribes to (UDP delivers a datagram to every socket bound to
/// its port; with one port each process got every channel, ~30 000
/// datagrams a second in a flat-out run). The plant receives commands and
/// admin traffic only, the observer states, the reaction states and
/// statuses; lcm-logger runs once per class. Python: paths.channel_url.
inline constexpr int kPortAdmin = 0;      ///< HEALTH, OPERATOR (and LCM's self test)
inline constexpr int kPortState = 1;      ///< ARM_STATE
inline constexpr int kPortCommand = 2;    ///< ARM_COMMAND
inline constexpr int kPortStatus = 3;     ///< OBSERVER_STATUS_<name>
inline constexpr int kPortTelemetry = 4;  ///< GROUND_TRUTH, REACTION_STATUS, COLLISION_EVENT_<name>
inline constexpr int kTrafficClasses = 5;

struct ChannelPort {
  const char* base;
  int offset;
};
inline constexpr ChannelPort kChannelPorts[] = {
    {kArmState, kPortState},        {kArmCommand, kPortCommand},       {kGroundTruth, kPortTelemetry},
    {kObserverStatus, kPortStatus}, {kCollisionEvent, kPortTelemetry}, {kReactionStatus, kPortTelemetry},
    {kHealth, kPortAdmin},          {kOperator, kPortAdmin},
};

/// The port offset of a channel without its prefix (a base name, or base +
/// "_" + suffix); channels cdi does not know travel with the admin class.
/// @param channel a channel name without its prefix
/// @returns its traffic class's port offset, in [0, kTrafficClasses)
inline int PortOffset(std::string_view channel) {
  for (const ChannelPort& c : kChannelPorts) {
    const std::size_t n = std::char_traits<char>::length(c.base);
    if (channel.compare(0, n, c.base) == 0 && (channel.size() == n || channel[n] == '_')) return c.offset;
  }
  return kPortAdmin;
}

/// prefix + name.
/// @param prefix the run's channel prefix
/// @param name a base channel name
/// @returns the full channel name
inline std::string Name(const std::string& prefix, const char* name) { return prefix + name; }

}  // namespace cdi::messages::channels
