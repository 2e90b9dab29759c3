#pragma once
/// @file
/// One cdi process's LCM endpoint: prefixed channels, an allocation-free
/// publisher (encodes into a reused buffer), the authenticated bus (auth.h:
/// it signs every datagram it publishes and checks every one it receives
/// before a handler sees it), the periodic cdi.health_t with the process's
/// counters, and the ready handshake with its peers.

#include <cstdint>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cdi/common/interrupt.h"
#include "cdi/faults/fault_injector.h"
#include "cdi/health_t.hpp"
#include "cdi/messages/auth.h"
#include "cdi/messages/channels.h"
#include "cdi/messages/translate.h"
#include "cdi/messages/wire.h"
#include "cdi/operator_command_t.hpp"

namespace cdi::messages {

/// LCM keeps at most 30 unhandled messages per subscription by default and
/// silently drops newer ones; a virtual machine can stall for tens of ms.
/// Every cdi subscription therefore queues up to this many.
inline constexpr int kSubscriptionQueue = 10000;

/// Hands SIGINT and SIGTERM to the caller's loop (cdi/common/interrupt.h):
/// from now on a signal only sets common::InterruptSignal(), which
/// LcmNode::StopRequested() reports, and the loop stops cleanly.
/// @throws nothing
void InstallStopHandler();

/// Wall-clock time [µs since the Unix epoch].
std::int64_t WallUtime();
/// Monotonic time [s].
double MonotonicSeconds();

class LcmNode {
 public:
  /// Throws std::runtime_error naming the URL when LCM cannot start on it.
  /// `fault_plan` (a FaultPlan file, "" = none) makes this process suffer
  /// the plan's network faults on what it receives. `traffic_by_need`: a
  /// udpm URL becomes one bus per traffic class (channels.h, port + offset),
  /// so this process's sockets receive only the classes it subscribes to;
  /// false, or any other provider: one bus for every channel. `security`:
  /// the key file this process signs with and checks every datagram against
  /// (auth.h), the permission table, and insecure mode; without a key file
  /// and not insecure it throws std::runtime_error saying so. `process` is
  /// the sender id (at most kSenderBytes characters).
  /// @param url the LCM provider URL (udpm://, file://, ...)
  /// @param prefix the run's channel prefix, prepended to every base name
  /// @param process this process's name and sender id, 1 to kSenderBytes characters
  /// @param fault_plan a FaultPlan file, "" = none
  /// @param traffic_by_need true for one udpm bus per traffic class
  /// @param security the key file, permission table, run id and insecure mode
  /// @throws ConfigError as LoadFaultPlan and LoadPermissions do, for a bad fault plan or
  ///   permission table
  LcmNode(const std::string& url, const std::string& prefix, const std::string& process,
          const std::string& fault_plan = "", bool traffic_by_need = true, const BusSecurity& security = {});
  ~LcmNode();
  LcmNode(const LcmNode&) = delete;
  LcmNode& operator=(const LcmNode&) = delete;

  /// Subscribes `handler->method` to `channel` on `lcm` (default: this
  /// node's) with a kSubscriptionQueue-deep queue. Every datagram passes the
  /// fault injector first (drop, corrupt, duplicate, delay, reorder), so the
  /// handler sees what a faulty network would deliver, then the Verifier
  /// (auth.h): the handler receives only authenticated, permitted, fresh
  /// datagrams, and only their LCM encoding. Set-up time only.
  /// @param channel the full channel name (with its prefix)
  /// @param method the handler's member function, called with the datagram (its LCM encoding) and
  ///   the channel
  /// @param handler the object whose `method` receives each datagram; outlives the node
  template <typename Handler>
  void Subscribe(const std::string& channel, void (Handler::*method)(const lcm::ReceiveBuffer*, const std::string&),
                 Handler* handler) {
    Subscribe(ReceivingBus(channel), channel, method, handler);
  }
  /// The same, on the bus `lcm`.
  /// @param lcm the bus subscribed on
  /// @param channel the full channel name (with its prefix)
  /// @param method the handler's member function, called with the datagram (its LCM encoding) and
  ///   the channel
  /// @param handler the object whose `method` receives each datagram; outlives the node
  template <typename Handler>
  void Subscribe(lcm::LCM& lcm, const std::string& channel,
                 void (Handler::*method)(const lcm::ReceiveBuffer*, const std::string&), Handler* handler) {
    AddEndpoint(lcm, channel,
                [handler, method](const lcm::ReceiveBuffer* b, const std::string& c) { (handler->*method)(b, c); });
  }

  /// The admin bus (HEALTH, OPERATOR), or the only one.
  lcm::LCM& lcm() { return *buses_[0]; }
  /// @param base a channel's base name (channels.h)
  /// @returns the channel with this node's prefix
  std::string Channel(const char* base) const { return prefix_ + base; }

  /// Encodes into a buffer that only grows, signs and publishes (no
  /// per-call allocation).
  /// @param channel the full channel name (with its prefix)
  /// @param msg the LCM message
  template <typename T>
  void Publish(const std::string& channel, const T& msg) {
    EncodeSealed(msg, &buffer_);
    PublishBytes(channel, buffer_.data(), SealedSize(msg));
  }
  /// Signs and publishes bytes encoded before (EncodeSealed: the encoding
  /// and room for the trailer), e.g. a copy kept to re-send: every call is a
  /// new datagram with the next counter. In insecure mode without a key the
  /// encoding goes out bare.
  /// @param channel the full channel name (with its prefix)
  /// @param data the encoding followed by kTrailerBytes of room, as EncodeSealed leaves it; not
  ///   null
  /// @param size the bytes of `data`, encoding and trailer (SealedSize)
  void PublishBytes(const std::string& channel, std::uint8_t* data, std::size_t size) {
    if (signer_) {
      signer_->Sign(channel, data, size);
    } else {
      size -= kTrailerBytes;
    }
    if (PublishingBus(channel).publish(channel, data, static_cast<unsigned int>(size)) == 0) {
      ++published_;
    } else {
      ++publish_failures_;
    }
  }
  /// Messages LCM accepted to send (to a file:// URL: events it wrote).
  std::int64_t published() const { return published_; }
  /// Messages LCM refused (publish() returned an error).
  std::int64_t publish_failures() const { return publish_failures_; }

  /// The receiving side's checks and their counts.
  const Verifier& verifier() const { return verifier_; }

  /// The health message this process publishes; update its counters freely.
  cdi::health_t& health() { return health_; }
  /// Copies reject counters into the health message (adding the node's own,
  /// for HEALTH and OPERATOR input).
  /// @param r the receiver's reject counts
  void SetRejects(const RejectCounts& r);
  /// Publishes health now with the given state.
  /// @param state the health_t state (STARTING, READY, RUNNING, FAULT, DONE)
  void PublishHealth(std::int8_t state);
  /// Publishes health if ≥ 100 ms of wall time passed since the last one.
  void MaybePublishHealth();

  /// Ready handshake: publishes READY every 100 ms and handles traffic until
  /// every process in `peers` has published READY or RUNNING. Returns false
  /// after `timeout_s` or on a stop request.
  /// @param peers the process names waited for
  /// @param timeout_s the longest wait [s], monotonic time
  /// @returns true once every peer is ready, false on timeout or a stop request
  bool WaitForPeers(const std::vector<std::string>& peers, double timeout_s);
  /// Last health state seen from `process`.
  /// @param process the process's name
  /// @returns its health_t state; empty if none was seen
  std::optional<int> PeerState(const std::string& process) const;
  /// True when every other process seen on HEALTH has finished (DONE or
  /// FAULT) or has been silent for `silence_s` (it publishes every 100 ms
  /// while alive, so silence means it exited).
  /// @param silence_s the silence after which a process counts as exited [s], > 0
  /// @returns whether every other process is done, in fault or silent
  bool PeersFinished(double silence_s) const;

  /// lcm.handleTimeout with a timeout in seconds, plus delivery of datagrams
  /// the fault injector held back whose time has come; returns > 0 if
  /// anything was delivered, 0 on timeout, < 0 on an LCM error.
  /// @param timeout_s the longest wait [s], ≥ 0
  /// @returns > 0 if anything was delivered, 0 on timeout, < 0 on an LCM error
  int Handle(double timeout_s);

  /// Called with every other OPERATOR action (RESET_COLLISION, RESUME).
  /// @param handler called with the action (operator_command_t's constant)
  void SetOperatorHandler(std::function<void(std::int8_t)> handler) { on_operator_ = std::move(handler); }

  /// True after SIGINT/SIGTERM or an OPERATOR SHUTDOWN message.
  bool StopRequested() const { return shutdown_ || common::InterruptSignal() != 0; }

  /// The fault injector, or null without a fault plan.
  const faults::FaultInjector* faults() const { return faults_.get(); }

 private:
  using HandlerFn = std::function<void(const lcm::ReceiveBuffer*, const std::string&)>;
  struct Endpoint {
    LcmNode* node = nullptr;
    HandlerFn handler;
    int link = -1;  // fault-injector link, -1 = no faults
  };
  struct Held {  // a datagram the injector holds back (delay, reorder)
    bool used = false;
    bool reorder = false;
    double release = 0.0;  // monotonic [s]
    Endpoint* endpoint = nullptr;
    std::string channel;
    std::vector<std::uint8_t> bytes;
    std::int64_t recv_utime = 0;
  };

  void AddEndpoint(lcm::LCM& lcm, const std::string& channel, HandlerFn handler);
  std::size_t BusIndex(const std::string& channel) const;
  lcm::LCM& ReceivingBus(const std::string& channel);
  lcm::LCM& PublishingBus(const std::string& channel);
  static void Receive(const lcm::ReceiveBuffer* rbuf, const std::string& channel, Endpoint* endpoint);
  void Inject(const lcm::ReceiveBuffer* rbuf, const std::string& channel, Endpoint* endpoint);
  void Deliver(Endpoint* endpoint, const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void Hold(const std::uint8_t* data, std::size_t size, std::int64_t recv_utime, const std::string& channel,
            Endpoint* endpoint, double release, bool reorder);
  int ReleaseDue(bool all_reordered_of, const Endpoint* endpoint);
  double NextRelease() const;
  void OnHealth(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void CopyAuthCounts();
  void OnOperator(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  Verifier verifier_;
  std::unique_ptr<Signer> signer_;                // null: insecure without a key
  std::vector<std::unique_ptr<lcm::LCM>> buses_;  // one per traffic class, or one
  std::vector<int> receiving_;                    // buses with a subscription (their index)
  std::map<std::string, lcm::LCM*> publish_bus_;  // channel → bus, filled on first use
  std::string prefix_;
  std::vector<std::uint8_t> buffer_;
  cdi::health_t health_{};
  double last_health_ = -1.0;
  struct Peer {
    int state = -1;
    double last_seen = 0.0;  // monotonic [s]
  };
  std::map<std::string, Peer> peers_;
  cdi::health_t peer_health_{};
  RejectCounts own_rejects_;
  bool shutdown_ = false;
  std::function<void(std::int8_t)> on_operator_;
  std::unique_ptr<faults::FaultInjector> faults_;
  std::vector<std::unique_ptr<Endpoint>> endpoints_;
  std::vector<Held> held_;
  std::vector<std::uint8_t> scratch_;
  std::string prefix_stripped_;
  std::int64_t published_ = 0, publish_failures_ = 0;
};

}  // namespace cdi::messages
