#include "cdi/messages/lcm_node.h"

#include <chrono>
#include <csignal>
#include <stdexcept>

namespace cdi {

std::atomic<bool> g_stop_requested{false};

namespace {
extern "C" void OnStopSignal(int) { g_stop_requested.store(true); }
}  // namespace

void InstallStopHandler() {
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
}

std::int64_t WallUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double MonotonicSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

LcmNode::LcmNode(const std::string& url, const std::string& prefix, const std::string& process)
    : lcm_(url), prefix_(prefix) {
  if (!lcm_.good()) {
    throw std::runtime_error("LCM could not start on URL '" + url +
                             "': expected a usable UDP multicast route (see README: multicast on loopback)");
  }
  health_.process = process;
  health_.state = cdi::health_t::STARTING;
  health_.fault_code = cdi::health_t::FAULT_NONE;
  Subscribe(lcm_, Channel(channels::kHealth), &LcmNode::OnHealth, this);
  Subscribe(lcm_, Channel(channels::kOperator), &LcmNode::OnOperator, this);
}

void LcmNode::OnOperator(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  cdi::operator_command_t m;
  if (Decode(rbuf->data, rbuf->data_size, &m) != Rejection::kNone) return;
  if (m.action == cdi::operator_command_t::SHUTDOWN) {
    shutdown_ = true;
  } else if (on_operator_) {
    on_operator_(m.action);
  }
}

void LcmNode::SetRejects(const RejectCounts& r) {
  health_.rejected_decode = r.decode;
  health_.rejected_size = r.size;
  health_.rejected_nonfinite = r.nonfinite;
  health_.rejected_sequence = r.sequence;
}

void LcmNode::PublishHealth(std::int8_t state) {
  health_.state = state;
  health_.utime = WallUtime();
  Publish(Channel(channels::kHealth), health_);
  last_health_ = MonotonicSeconds();
}

void LcmNode::MaybePublishHealth() {
  if (MonotonicSeconds() - last_health_ >= 0.1) PublishHealth(health_.state);
}

void LcmNode::OnHealth(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  cdi::health_t h;
  if (h.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) < 0) return;
  peers_[h.process] = h.state;
}

int LcmNode::PeerState(const std::string& process) const {
  const auto it = peers_.find(process);
  return it == peers_.end() ? -1 : it->second;
}

bool LcmNode::WaitForPeers(const std::vector<std::string>& peers, double timeout_s) {
  const double deadline = MonotonicSeconds() + timeout_s;
  for (;;) {
    bool all = true;
    for (const auto& p : peers) {
      const int s = PeerState(p);
      all = all && (s == cdi::health_t::READY || s == cdi::health_t::RUNNING);
    }
    if (all) return true;
    if (StopRequested() || MonotonicSeconds() > deadline) return false;
    // Rate-limited: Handle() returns on every message, peers' READY included.
    health_.state = cdi::health_t::READY;
    MaybePublishHealth();
    Handle(0.1);
  }
}

int LcmNode::Handle(double timeout_s) {
  const int ms = timeout_s <= 0.0 ? 0 : static_cast<int>(timeout_s * 1000.0 + 0.5);
  return lcm_.handleTimeout(ms);
}

}  // namespace cdi
