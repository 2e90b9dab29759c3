#pragma once
/// @file
/// A fault plan: the network faults each receiving process suffers per
/// channel, and the process faults the launcher applies (docs/theory/faults.md).
/// Loaded from YAML and validated like every cdi config, e.g.
///
///     seed: 7
///     network:
///       - channels: ["*"]            # base channel names (no prefix), "*" = all
///         receivers: [plant, observer, reaction]   # default: every cdi process
///         drop: 0.05                 # independent loss per datagram
///         burst: {enter: 0.001, exit: 0.3, drop: 1.0}   # Gilbert–Elliott
///         duplicate: 0.01
///         reorder: 0.01              # held until the next datagram on the channel
///         delay: {probability: 0.0, fixed: 0.002, jitter: 0.001}   # [s]
///         corrupt: {probability: 0.0, bytes: 2}
///     processes:
///       - {process: observer, action: restart, at: 3.0}
///       - {process: plant, action: stall, at: 2.0, duration: 1.5}
///
/// Network faults act where a datagram is received, inside the receiving cdi
/// process; the stock lcm-logger is never a receiver here, so the log holds
/// every datagram that was sent, re-sent copies included.

#include <cstdint>
#include <string>
#include <vector>

namespace cdi::faults {

/// What one receiving process does to the datagrams of one channel. All
/// probabilities are per datagram, in [0, 1].
struct LinkFaults {
  double drop = 0.0;            ///< independent loss
  double burst_enter = 0.0;     ///< Gilbert–Elliott: P(good → bad) per datagram
  double burst_exit = 1.0;      ///< P(bad → good) per datagram
  double burst_drop = 1.0;      ///< loss probability while bad
  double duplicate = 0.0;       ///< delivered twice
  double reorder = 0.0;         ///< held back until the channel's next datagram (or reorder_hold)
  double reorder_hold = 0.005;  ///< longest a reordered datagram is held [s]
  double delay = 0.0;           ///< delayed by delay_fixed + U(0, delay_jitter)
  double delay_fixed = 0.0;     ///< [s]
  double delay_jitter = 0.0;    ///< [s]
  double corrupt = 0.0;         ///< `corrupt_bytes` random bytes XOR-ed with a non-zero value
  int corrupt_bytes = 1;

  /// True if any fault has a non-zero probability.
  bool Any() const { return drop > 0 || burst_enter > 0 || duplicate > 0 || reorder > 0 || delay > 0 || corrupt > 0; }
};

/// Network faults for a set of channels and receiving processes.
struct NetworkFaultRule {
  std::vector<std::string> channels;   ///< base names; "OBSERVER_STATUS" also matches OBSERVER_STATUS_<name>; "*" all
  std::vector<std::string> receivers;  ///< process names ("plant", "observer", "reaction"); empty = all
  LinkFaults faults;
};

/// A fault the launcher applies to a whole process at a simulation time.
struct ProcessFault {
  enum class Action { kStall, kKill, kRestart };
  std::string process;  ///< "plant", "observer" or "reaction"
  Action action = Action::kKill;
  double at = 0.0;        ///< simulation time at which it is applied [s]
  double duration = 0.0;  ///< stall: wall time between SIGSTOP and SIGCONT [s]
};

struct FaultPlan {
  std::uint64_t seed = 1;
  std::vector<NetworkFaultRule> network;
  std::vector<ProcessFault> processes;

  /// The faults `process` applies to `base_channel` (the last matching rule
  /// wins; none: no faults).
  /// @param process the receiver's name
  /// @param base_channel the channel's name without prefix
  /// @returns the faults of the last matching rule, or none
  LinkFaults For(const std::string& process, const std::string& base_channel) const;
};

/// Loads and validates a plan; errors name file, key, value and expectation.
/// @param path the YAML file
/// @returns the validated plan
/// @throws ConfigError naming file, key, value and expectation on a bad, missing or unknown key
FaultPlan LoadFaultPlan(const std::string& path);
/// Parses YAML text (tests); `origin` stands in for the file name.
/// @param text the YAML text
/// @param origin the name errors give for the text
/// @returns the validated plan
/// @throws ConfigError naming origin, key, value and expectation on a bad entry
FaultPlan ParseFaultPlan(const std::string& text, const std::string& origin);

/// The plan as JSON (what the Python launcher reads: it never parses YAML).
/// @param plan the plan
/// @returns the JSON text
std::string FaultPlanJson(const FaultPlan& plan);

/// @param a the process fault's action
/// @returns "stall", "kill" or "restart"
const char* ToString(ProcessFault::Action a);

}  // namespace cdi::faults
