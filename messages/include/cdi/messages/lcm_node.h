#pragma once
/// @file
/// One cdi process's LCM endpoint: prefixed channels, an allocation-free
/// publisher (encodes into a reused buffer), the periodic cdi.health_t with
/// the process's counters, and the ready handshake with its peers.

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "cdi/health_t.hpp"
#include "cdi/messages/channels.h"
#include "cdi/messages/translate.h"
#include "cdi/operator_command_t.hpp"

namespace cdi {

/// LCM keeps at most 30 unhandled messages per subscription by default and
/// silently drops newer ones; machines like CI's stall for 20–60 ms at times.
/// Every cdi subscription therefore queues up to this many.
inline constexpr int kSubscriptionQueue = 10000;

/// lcm.subscribe with a kSubscriptionQueue-deep queue.
template <typename Handler>
lcm::Subscription* Subscribe(lcm::LCM& lcm, const std::string& channel,
                             void (Handler::*method)(const lcm::ReceiveBuffer*, const std::string&),
                             Handler* handler) {
  lcm::Subscription* s = lcm.subscribe(channel, method, handler);
  s->setQueueCapacity(kSubscriptionQueue);
  return s;
}

/// Set by SIGINT/SIGTERM once InstallStopHandler() has run.
extern std::atomic<bool> g_stop_requested;
void InstallStopHandler();

/// Wall-clock time [µs since the Unix epoch].
std::int64_t WallUtime();
/// Monotonic time [s].
double MonotonicSeconds();

class LcmNode {
 public:
  /// Throws std::runtime_error naming the URL when LCM cannot start on it.
  LcmNode(const std::string& url, const std::string& prefix, const std::string& process);

  lcm::LCM& lcm() { return lcm_; }
  std::string Channel(const char* base) const { return prefix_ + base; }

  /// Encodes into a buffer that only grows, then publishes (no per-call allocation).
  template <typename T>
  void Publish(const std::string& channel, const T& msg) {
    const int size = msg.getEncodedSize();
    if (static_cast<int>(buffer_.size()) < size) buffer_.resize(static_cast<std::size_t>(size));
    msg.encode(buffer_.data(), 0, size);
    lcm_.publish(channel, buffer_.data(), static_cast<unsigned int>(size));
  }

  /// The health message this process publishes; update its counters freely.
  cdi::health_t& health() { return health_; }
  /// Copies reject counters into the health message.
  void SetRejects(const RejectCounts& r);
  /// Publishes health now with the given state.
  void PublishHealth(std::int8_t state);
  /// Publishes health if ≥ 100 ms of wall time passed since the last one.
  void MaybePublishHealth();

  /// Ready handshake: publishes READY every 100 ms and handles traffic until
  /// every process in `peers` has published READY or RUNNING. Returns false
  /// after `timeout_s` or on a stop request.
  bool WaitForPeers(const std::vector<std::string>& peers, double timeout_s);
  /// Last health state seen from `process`, or -1.
  int PeerState(const std::string& process) const;

  /// lcm.handleTimeout with a timeout in seconds; returns its result.
  int Handle(double timeout_s);

  /// Called with every other OPERATOR action (RESET_COLLISION, RESUME).
  void SetOperatorHandler(std::function<void(std::int8_t)> handler) { on_operator_ = std::move(handler); }

  /// True after SIGINT/SIGTERM or an OPERATOR SHUTDOWN message.
  bool StopRequested() const { return shutdown_ || g_stop_requested.load(); }

 private:
  void OnHealth(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnOperator(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM lcm_;
  std::string prefix_;
  std::vector<std::uint8_t> buffer_;
  cdi::health_t health_{};
  double last_health_ = -1.0;
  std::map<std::string, int> peers_;
  bool shutdown_ = false;
  std::function<void(std::int8_t)> on_operator_;
};

}  // namespace cdi
