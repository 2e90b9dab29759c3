#include "cdi/messages/lcm_node.h"

#include <poll.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string_view>

namespace cdi::messages {

using faults::FaultCounts;
using faults::FaultDecision;
using faults::FaultInjector;
using faults::LoadFaultPlan;

namespace {

/// Datagrams the injector may hold back at once (delay, reorder); more are
/// delivered at once. Preallocated: no allocation while running.
constexpr std::size_t kHeldCapacity = 256;
constexpr std::size_t kHeldBytes = 4096;

/// `url` with its port moved by `offset` (udpm://GROUP[:PORT][?OPTIONS]).
std::string ClassUrl(const std::string& url, int offset) {
  const std::string scheme = "udpm://";
  const std::size_t query = url.find('?');
  const std::string address =
      url.substr(scheme.size(), query == std::string::npos ? std::string::npos : query - scheme.size());
  const std::string options = query == std::string::npos ? "" : url.substr(query);
  const std::size_t colon = address.find(':');
  const std::string group = address.substr(0, colon);
  const int port = colon == std::string::npos ? 7667 : std::stoi(address.substr(colon + 1));
  return scheme + group + ":" + std::to_string(port + offset) + options;
}

std::optional<KeyRing> KeysOf(const BusSecurity& s) {
  if (s.key_file.empty()) {
    if (!s.insecure) {
      throw std::runtime_error(
          "no --key-file: every cdi datagram is signed and checked (docs/guides/security.md); expected the run's "
          "key file (cdi-run makes one per run), or --insecure to talk to LCM tools without the key");
    }
    return std::nullopt;
  }
  const KeyRing keys = LoadKeyFile(s.key_file);
  return s.run_id.empty() ? keys : DeriveRunKeys(keys, s.run_id);
}
}  // namespace

void InstallStopHandler() {
  common::InstallInterruptHandler(nullptr);
  common::SetGracefulStop(true);
}

std::int64_t WallUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double MonotonicSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

LcmNode::LcmNode(const std::string& url, const std::string& prefix, const std::string& process,
                 const std::string& fault_plan, bool traffic_by_need, const BusSecurity& security)
    : verifier_(KeysOf(security), LoadPermissions(security), prefix, security.insecure), prefix_(prefix) {
  if (verifier_.has_keys()) signer_ = std::make_unique<Signer>(*verifier_.keys(), process, NewSessionId());
  if (security.insecure) {
    std::fprintf(stderr,
                 "cdi %s: WARNING: INSECURE MODE: unsigned datagrams are accepted%s; anyone on the network can "
                 "command this process\n",
                 process.c_str(), signer_ ? "" : " and nothing this process publishes is signed");
  }
  const bool split = traffic_by_need && url.rfind("udpm://", 0) == 0;
  for (int c = 0; c < (split ? channels::kTrafficClasses : 1); ++c) {
    const std::string u = split ? ClassUrl(url, c) : url;
    buses_.push_back(std::make_unique<lcm::LCM>(u));
    if (!buses_.back()->good()) {
      throw std::runtime_error(
          "LCM could not start on URL '" + u +
          "': expected a usable UDP multicast route (see scripts/in-netns.sh: multicast on loopback)");
    }
  }
  if (!fault_plan.empty()) {
    faults_ = std::make_unique<FaultInjector>(LoadFaultPlan(fault_plan), process);
    held_.resize(kHeldCapacity);
    for (Held& h : held_) {
      h.bytes.reserve(kHeldBytes);
      h.channel.reserve(64);
    }
    scratch_.reserve(kHeldBytes);
  }
  health_.process = process;
  health_.state = cdi::health_t::STARTING;
  health_.fault_code = cdi::health_t::FAULT_NONE;
  health_.first_step = -1;
  Subscribe(Channel(channels::kHealth), &LcmNode::OnHealth, this);
  Subscribe(Channel(channels::kOperator), &LcmNode::OnOperator, this);
}

LcmNode::~LcmNode() = default;

std::size_t LcmNode::BusIndex(const std::string& channel) const {
  if (buses_.size() == 1) return 0;
  const std::string_view base =
      std::string_view(channel).substr(channel.compare(0, prefix_.size(), prefix_) == 0 ? prefix_.size() : 0);
  return static_cast<std::size_t>(channels::PortOffset(base));
}

lcm::LCM& LcmNode::ReceivingBus(const std::string& channel) {
  const std::size_t i = BusIndex(channel);
  bool known = false;
  for (int r : receiving_) known = known || r == static_cast<int>(i);
  if (!known) {
    // Every datagram this bus's socket delivers, whatever its channel.
    receiving_.push_back(static_cast<int>(i));
    lcm::Subscription* all = buses_[i]->subscribeFunction(
        ".*", +[](const lcm::ReceiveBuffer*, const std::string&, cdi::health_t* h) { ++h->datagrams_received; },
        &health_);
    all->setQueueCapacity(kSubscriptionQueue);
  }
  return *buses_[i];
}

lcm::LCM& LcmNode::PublishingBus(const std::string& channel) {
  const auto it = publish_bus_.find(channel);
  if (it != publish_bus_.end()) return *it->second;
  lcm::LCM* bus = buses_[BusIndex(channel)].get();
  publish_bus_.emplace(channel, bus);  // once per channel
  return *bus;
}

void LcmNode::AddEndpoint(lcm::LCM& lcm, const std::string& channel, HandlerFn handler) {
  auto e = std::make_unique<Endpoint>();
  e->node = this;
  e->handler = std::move(handler);
  if (faults_) {
    const std::string base =
        channel.compare(0, prefix_.size(), prefix_) == 0 ? channel.substr(prefix_.size()) : channel;
    e->link = faults_->AddLink(base);
    if (!faults_->Active(e->link)) e->link = -1;
  }
  lcm::Subscription* s = lcm.subscribeFunction(channel, &LcmNode::Receive, e.get());
  s->setQueueCapacity(kSubscriptionQueue);
  endpoints_.push_back(std::move(e));
}

void LcmNode::Receive(const lcm::ReceiveBuffer* rbuf, const std::string& channel, Endpoint* endpoint) {
  if (endpoint->link < 0) {
    endpoint->node->Deliver(endpoint, rbuf, channel);
    return;
  }
  endpoint->node->Inject(rbuf, channel, endpoint);
}

void LcmNode::Inject(const lcm::ReceiveBuffer* rbuf, const std::string& channel, Endpoint* endpoint) {
  const FaultDecision d = faults_->Decide(endpoint->link);
  if (d.drop) return;
  lcm::ReceiveBuffer b = *rbuf;
  if (d.corrupt) {
    scratch_.assign(static_cast<const std::uint8_t*>(rbuf->data),
                    static_cast<const std::uint8_t*>(rbuf->data) + rbuf->data_size);
    faults_->Corrupt(endpoint->link, scratch_.data(), scratch_.size());
    b.data = scratch_.data();
  }
  const auto* data = static_cast<const std::uint8_t*>(b.data);
  const double now = MonotonicSeconds();
  if (d.reorder || d.delay > 0.0) {
    const double release = now + (d.reorder ? faults_->reorder_hold(endpoint->link) : d.delay);
    Hold(data, b.data_size, b.recv_utime, channel, endpoint, release, d.reorder);
    if (d.duplicate) Hold(data, b.data_size, b.recv_utime, channel, endpoint, release, d.reorder);
    return;
  }
  Deliver(endpoint, &b, channel);
  if (d.duplicate) Deliver(endpoint, &b, channel);
  // A datagram held back behind this one goes now: they arrive swapped.
  ReleaseDue(true, endpoint);
}

void LcmNode::Deliver(Endpoint* endpoint, const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  std::size_t payload = 0;
  const AuthResult r = verifier_.Check(channel, static_cast<const std::uint8_t*>(rbuf->data), rbuf->data_size, &payload,
                                       MonotonicSeconds());
  if (r != AuthResult::kAccepted) return;  // counted by the verifier, never applied
  lcm::ReceiveBuffer b{rbuf->data, static_cast<std::uint32_t>(payload), rbuf->recv_utime};
  endpoint->handler(&b, channel);
}

void LcmNode::Hold(const std::uint8_t* data, std::size_t size, std::int64_t recv_utime, const std::string& channel,
                   Endpoint* endpoint, double release, bool reorder) {
  for (Held& h : held_) {
    if (h.used) continue;
    h.used = true;
    h.reorder = reorder;
    h.release = release;
    h.endpoint = endpoint;
    h.channel = channel;
    h.bytes.assign(data, data + size);
    h.recv_utime = recv_utime;
    return;
  }
  // Pool full: deliver at once rather than lose what the plan did not drop.
  // lcm::ReceiveBuffer holds a non-const pointer, which the handlers only read.
  lcm::ReceiveBuffer b{const_cast<std::uint8_t*>(data),  // NOLINT(cppcoreguidelines-pro-type-const-cast)
                       static_cast<std::uint32_t>(size), recv_utime};
  Deliver(endpoint, &b, channel);
}

int LcmNode::ReleaseDue(bool reordered_of, const Endpoint* endpoint) {
  int delivered = 0;
  const double now = MonotonicSeconds();
  for (Held& h : held_) {
    if (!h.used) continue;
    const bool due = h.release <= now || (reordered_of && h.reorder && h.endpoint == endpoint);
    if (!due) continue;
    h.used = false;
    lcm::ReceiveBuffer b{h.bytes.data(), static_cast<std::uint32_t>(h.bytes.size()), h.recv_utime};
    Deliver(h.endpoint, &b, h.channel);
    ++delivered;
  }
  return delivered;
}

double LcmNode::NextRelease() const {
  double next = std::numeric_limits<double>::infinity();
  for (const Held& h : held_) {
    if (h.used && h.release < next) next = h.release;
  }
  return next;
}

void LcmNode::OnOperator(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  cdi::operator_command_t m{};
  const Rejection r = Decode(rbuf->data, rbuf->data_size, &m);
  if (r != Rejection::kNone) {
    own_rejects_.Count(r);
    return;
  }
  if (m.action == cdi::operator_command_t::SHUTDOWN) {
    shutdown_ = true;
  } else if (on_operator_) {
    on_operator_(m.action);
  }
}

void LcmNode::SetRejects(const RejectCounts& r) {
  // The process's own counts plus this node's (HEALTH and OPERATOR input).
  health_.rejected_decode = r.decode + own_rejects_.decode;
  health_.rejected_size = r.size + own_rejects_.size;
  health_.rejected_nonfinite = r.nonfinite + own_rejects_.nonfinite;
  health_.rejected_sequence = r.sequence + own_rejects_.sequence;
  health_.rejected_checksum = r.checksum + own_rejects_.checksum;
  health_.duplicates = r.duplicate + own_rejects_.duplicate;
  CopyAuthCounts();
}

void LcmNode::CopyAuthCounts() {
  const AuthCounts& a = verifier_.counts();
  health_.rejected_bad_mac = a.bad_mac;
  health_.rejected_unsigned = a.unsigned_datagrams;
  health_.rejected_replay = a.replay;
  health_.rejected_unknown_sender = a.unknown_sender;
  health_.rejected_not_permitted = a.not_permitted;
  health_.accepted_unsigned = a.accepted_unsigned;
  health_.auth_alarms = verifier_.alarms();
  health_.insecure = verifier_.insecure();
}

void LcmNode::PublishHealth(std::int8_t state) {
  health_.state = state;
  health_.utime = WallUtime();
  CopyAuthCounts();
  if (faults_) {
    const FaultCounts& c = faults_->counts();
    health_.fault_dropped = c.dropped;
    health_.fault_duplicated = c.duplicated;
    health_.fault_reordered = c.reordered;
    health_.fault_delayed = c.delayed;
    health_.fault_corrupted = c.corrupted;
  }
  Publish(Channel(channels::kHealth), health_);
  last_health_ = MonotonicSeconds();
}

void LcmNode::MaybePublishHealth() {
  // A burst of refusals is published at once (the launcher warns about it).
  if (MonotonicSeconds() - last_health_ >= 0.1 || verifier_.alarms() != health_.auth_alarms) {
    PublishHealth(health_.state);
  }
}

void LcmNode::OnHealth(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  cdi::health_t& h = peer_health_;
  const Rejection r = Decode(rbuf->data, rbuf->data_size, &h);
  if (r != Rejection::kNone) {
    own_rejects_.Count(r);
    return;
  }
  peers_[h.process] = Peer{h.state, MonotonicSeconds()};
}

std::optional<int> LcmNode::PeerState(const std::string& process) const {
  const auto it = peers_.find(process);
  if (it == peers_.end()) return std::nullopt;
  return it->second.state;
}

bool LcmNode::PeersFinished(double silence_s) const {
  const double now = MonotonicSeconds();
  for (const auto& [name, p] : peers_) {
    if (name == health_.process || name == "launcher") continue;
    const bool finished = p.state == cdi::health_t::DONE || p.state == cdi::health_t::FAULT;
    if (!finished && now - p.last_seen < silence_s) return false;
  }
  return true;
}

bool LcmNode::WaitForPeers(const std::vector<std::string>& peers, double timeout_s) {
  const double deadline = MonotonicSeconds() + timeout_s;
  for (;;) {
    bool all = true;
    for (const auto& p : peers) {
      const int s = PeerState(p).value_or(-1);
      all = all && (s == cdi::health_t::READY || s == cdi::health_t::RUNNING);
    }
    if (all) return true;
    if (StopRequested() || !(MonotonicSeconds() <= deadline)) return false;  // a NaN deadline expires
    // Rate-limited: Handle() returns on every message, peers' READY included.
    health_.state = cdi::health_t::READY;
    MaybePublishHealth();
    Handle(0.1);
  }
}

int LcmNode::Handle(double timeout_s) {
  if (faults_) {
    const int released = ReleaseDue(false, nullptr);
    if (released > 0) return released;
    const double until = NextRelease() - MonotonicSeconds();
    if (until < timeout_s) timeout_s = until < 0.0 ? 0.0 : until;
  }
  // ppoll with a nanosecond timeout on every receiving bus: LCM's own
  // handleTimeout counts in whole milliseconds, and rounding a 0.4 ms wait
  // down to 0 made a SCHED_FIFO plant spin until its deadline and starve a
  // controller on the same CPU (a third of the commands late).
  pollfd fds[channels::kTrafficClasses];
  const std::size_t n = receiving_.size();
  for (std::size_t i = 0; i < n; ++i) {
    fds[i] = pollfd{buses_[static_cast<std::size_t>(receiving_[i])]->getFileno(), POLLIN, 0};
  }
  const double wait = timeout_s <= 0.0 ? 0.0 : timeout_s;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(wait);
  ts.tv_nsec = static_cast<long>((wait - static_cast<double>(ts.tv_sec)) * 1e9);
  const int ready = ppoll(fds, static_cast<nfds_t>(n), &ts, nullptr);
  if (ready < 0 && errno != EINTR) return -1;
  int rc = 0;
  for (std::size_t i = 0; i < n && ready > 0; ++i) {
    if ((fds[i].revents & POLLIN) == 0) continue;
    const int h = buses_[static_cast<std::size_t>(receiving_[i])]->handleTimeout(0);
    if (h < 0) return h;
    rc += h;
  }
  if (faults_) {
    const int released = ReleaseDue(false, nullptr);
    if (rc <= 0 && released > 0) return released;
  }
  return rc;
}

}  // namespace cdi::messages
