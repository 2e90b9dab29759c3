#pragma once
/// @file
/// Deterministic, seeded network faults for one receiving process
/// (docs/theory/faults.md: these kernels have no netem, so cdi injects its own).
///
/// Every draw is a hash of (plan seed, process, channel, n, draw), where n
/// counts the datagrams this process has received on that channel: the n-th
/// datagram on a channel meets the same fate in every run with the same plan
/// and the same sequence of receptions. No allocation after set-up.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cdi/faults/fault_plan.h"

namespace cdi::faults {

/// The fate of one received datagram.
struct FaultDecision {
  bool drop = false;
  bool duplicate = false;  ///< deliver a second, identical copy
  bool reorder = false;    ///< hold until the channel's next datagram
  double delay = 0.0;      ///< hold this long before delivery [s]
  bool corrupt = false;    ///< call Corrupt() on the copy delivered
};

/// Counts of what was done, for HEALTH.
struct FaultCounts {
  std::int64_t dropped = 0, duplicated = 0, reordered = 0, delayed = 0, corrupted = 0;
};

class FaultInjector {
 public:
  /// `process` names the receiver ("plant", ...).
  /// @param plan the fault plan (its seed makes the draws reproducible)
  /// @param process the receiver's name ("plant", "observer" or "reaction")
  FaultInjector(FaultPlan plan, std::string process);

  /// A link for one subscribed channel (base name, without prefix); set-up
  /// time only. Returns its index for Decide().
  /// @param base_channel the channel's name without prefix
  /// @returns the link's index, 0-based
  int AddLink(const std::string& base_channel);

  /// True if the link has any fault at all (else Decide() always delivers).
  /// @param link a link's index, as AddLink returned it
  /// @returns whether any fault applies
  bool Active(int link) const { return links_[static_cast<std::size_t>(link)].faults.Any(); }

  /// Draws the fate of the link's next datagram.
  /// @param link a link's index, as AddLink returned it
  /// @returns the datagram's fate (drop, duplicate, reorder, delay, corrupt)
  FaultDecision Decide(int link);

  /// XORs the decision's bytes of `data` (size ≥ 1) with non-zero values;
  /// deterministic from the same draw as the last Decide() on `link`.
  /// @param link a link's index, as AddLink returned it
  /// @param data the datagram's bytes, changed in place; not null
  /// @param size the number of bytes, ≥ 1
  void Corrupt(int link, std::uint8_t* data, std::size_t size);

  /// What was done so far, per kind of fault.
  const FaultCounts& counts() const { return counts_; }
  /// @param link a link's index, as AddLink returned it
  /// @returns the longest a reordered datagram is held [s]
  double reorder_hold(int link) const { return links_[static_cast<std::size_t>(link)].faults.reorder_hold; }

 private:
  struct Link {
    LinkFaults faults;
    std::uint64_t key = 0;  // hash of seed, process, channel
    std::uint64_t n = 0;    // datagrams decided so far
    bool bad = false;       // Gilbert–Elliott state
  };
  double Uniform(const Link& l, std::uint64_t draw) const;

  FaultPlan plan_;
  std::string process_;
  std::vector<Link> links_;
  FaultCounts counts_;
};

/// FNV-1a 64-bit of a string (stable across runs and machines).
/// @param s the string
/// @returns the hash
std::uint64_t Fnv1a64(const std::string& s);
/// SplitMix64 finalizer: a well-mixed 64-bit hash of x.
/// @param x the value
/// @returns the hash
std::uint64_t Mix64(std::uint64_t x);

}  // namespace cdi::faults
