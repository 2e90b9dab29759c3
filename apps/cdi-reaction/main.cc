/// cdi-reaction — the tracking and reaction controller as an LCM process.
///
/// For every valid ARM_STATE of step k it publishes the ARM_COMMAND answering
/// k and a REACTION_STATUS (mode, strategy, last switch with time and cause).
/// With --observer NAME it follows OBSERVER_STATUS_NAME: the command for step
/// k is computed only from the status of the same step k (never an older
/// one), so in lockstep a latched collision switches the mode in the very
/// step it was detected. Strategies and gains: config/controllers/reaction_*.yaml
/// (reaction/include/cdi/reaction/reaction_controller.h has the laws).
///
/// Watchdogs: no OBSERVER_STATUS for the pending state within
/// --observer-timeout → SAFE_STOP (hold where the arm is), HEALTH FAULT, and
/// it keeps commanding the hold so the plant stays in a defined state; exit
/// code 3 at the end. No ARM_STATE for --state-timeout → SAFE_STOP, exit 3.
/// OPERATOR RESUME leaves the post-reflex hold. Until the first state it
/// publishes HEALTH READY (the plant starts on it); PLANT_DONE ends the run.
///
/// Loss and restarts: a second copy of a state it already answered (the
/// plant re-sends it when the command is overdue) is answered by re-sending
/// that command, never computed again; a copy of the state it is still
/// waiting on the observer for, and a second status for a step answered, are
/// duplicates: counted, not applied. A first state after step 0 means it was
/// restarted and joins the run in progress (`first_step` in HEALTH) in
/// TRACKING; a collision still latched in the observer's status switches it
/// at once. In real time, the launcher sets both timeouts to 20 control
/// periods (libfranka stops after a set number of lost cycles).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>

#include "app_main.h"
#include "cdi/arm_command_t.hpp"
#include "cdi/messages/channels.h"
#include "cdi/messages/lcm_node.h"
#include "cdi/observer_status_t.hpp"
#include "cdi/plant/scenario.h"
#include "cdi/reaction/reaction_controller.h"
#include "cdi/reaction_status_t.hpp"
#include "security_options.h"

namespace {

using namespace cdi::apps;
using namespace cdi::messages;
using namespace cdi::model;
using namespace cdi::plant;
using namespace cdi::reaction;

struct Options {
  std::string arm = "config/arms/rigid_2link.yaml";
  std::string scenario = "config/scenarios/paper_case_a.yaml";
  std::string controller = "config/controllers/tracking.yaml";
  std::string reaction = "config/controllers/reaction_none.yaml";
  std::string observer;  // channel suffix; empty: no observer (tracking only)
  std::string url = channels::kDefaultUrl;
  std::string prefix;
  std::string faults;
  std::string traffic = "by-need";
  RealtimeOptions realtime;
  BusSecurity security;
  double state_timeout = 1.0;
  double observer_timeout = 0.5;
  double startup_timeout = 30.0;
};

void Assign(const JointVector& v, std::vector<double>* out) { out->assign(v.data(), v.data() + v.size()); }
JointVector FromStd(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

class ReactionProcess {
 public:
  explicit ReactionProcess(const Options& o)
      : o_(o),
        arm_(LoadArm(o.arm)),
        scenario_(LoadScenario(o.scenario, arm_)),
        tracking_(arm_, scenario_.trajectory, LoadTrackingGains(o.controller, arm_)),
        controller_(tracking_, LoadReactionConfig(o.reaction, arm_.num_joints())),
        node_(o.url, o.prefix, "reaction", o.faults, o.traffic == "by-need", o.security) {
    node_.Subscribe(node_.Channel(channels::kArmState), &ReactionProcess::OnState, this);
    if (!o.observer.empty()) {
      node_.Subscribe(node_.Channel(channels::kObserverStatus) + "_" + o.observer, &ReactionProcess::OnStatus, this);
    }
    node_.SetOperatorHandler([this](std::int8_t action) {
      if (action == cdi::operator_command_t::RESUME && have_state_) controller_.Resume(x_);
    });
    status_.strategy = static_cast<std::int8_t>(controller_.config().strategy);
    status_.last_switch_time = -1.0;
  }

  int Run() {
    InstallStopHandler();
    const double start = MonotonicSeconds();
    node_.PublishHealth(cdi::health_t::READY);
    while (!started_) {
      if (node_.StopRequested()) return 0;
      if (!(MonotonicSeconds() - start <= o_.startup_timeout)) {  // a timeout that is no number expires
        std::fprintf(stderr, "cdi-reaction: no ARM_STATE within %.1f s\n", o_.startup_timeout);
        node_.PublishHealth(cdi::health_t::FAULT);
        return 2;
      }
      node_.Handle(0.1);
      if (!started_) node_.MaybePublishHealth();  // READY, at most every 100 ms
    }
    node_.PublishHealth(cdi::health_t::RUNNING);
    last_state_wall_ = MonotonicSeconds();
    while (!done_ && !node_.StopRequested()) {
      // Silence is judged only on an empty queue: after this process was
      // descheduled (a loaded VM stalls one for seconds), what arrived
      // meanwhile is handled first, not taken for a dead peer.
      while (!done_ && node_.Handle(0.0) > 0) node_.MaybePublishHealth();
      if (done_) break;
      const double now = MonotonicSeconds();
      if (!(now - last_state_wall_ <= o_.state_timeout)) {
        Fault(cdi::health_t::FAULT_STATE_TIMEOUT, "no ARM_STATE for " + std::to_string(o_.state_timeout) + " s",
              SwitchCause::kStateTimeout);
        PublishStatus();
        break;
      }
      if (pending_ && !(now - pending_since_ <= o_.observer_timeout)) {
        Fault(cdi::health_t::FAULT_OBSERVER_TIMEOUT,
              "no OBSERVER_STATUS_" + o_.observer + " for step " + std::to_string(x_.step) + " within " +
                  std::to_string(o_.observer_timeout) + " s",
              SwitchCause::kObserverTimeout);
        Answer(nullptr);  // keep the plant commanded: hold
      }
      double wait = o_.state_timeout - (now - last_state_wall_);
      if (pending_) wait = std::min(wait, o_.observer_timeout - (now - pending_since_));
      node_.Handle(std::max(wait, 0.0));
      node_.SetRejects(rejects_);
      node_.MaybePublishHealth();
    }
    node_.SetRejects(rejects_);
    node_.PublishHealth(faulted_ ? cdi::health_t::FAULT : cdi::health_t::DONE);
    return faulted_ ? 3 : 0;
  }

 private:
  void Fault(std::int32_t code, const std::string& text, SwitchCause cause) {
    if (!have_state_) return;
    controller_.SafeStop(x_, cause);
    if (faulted_) return;
    faulted_ = true;
    node_.health().fault_code = code;
    node_.health().fault_text = text;
    std::fprintf(stderr, "cdi-reaction: %s; safe stop\n", text.c_str());
    node_.SetRejects(rejects_);
    node_.PublishHealth(cdi::health_t::FAULT);
  }

  void OnState(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    Rejection r = Decode(rbuf->data, rbuf->data_size, &state_msg_);
    if (r == Rejection::kNone && started_) r = CheckResentState(state_msg_, arm_.num_joints(), last_step_, &copy_);
    if (r == Rejection::kDuplicate) {  // a re-sent copy of the state last handled
      rejects_.Count(r);
      last_state_wall_ = MonotonicSeconds();  // the plant is alive
      if (last_answered_ == last_step_) {
        node_.PublishBytes(command_channel_, command_bytes_.data(), command_size_);
        ++node_.health().resent;
      }
      return;
    }
    if (r == Rejection::kNone) r = ReadState(state_msg_, arm_.num_joints(), last_step_, &x_);
    if (r != Rejection::kNone) {
      rejects_.Count(r);
      return;
    }
    if (!started_) node_.health().first_step = x_.step;
    if (last_step_ >= 0 && x_.step != last_step_ + 1) node_.health().lost_messages += x_.step - last_step_ - 1;
    last_step_ = x_.step;
    started_ = have_state_ = true;
    last_state_wall_ = MonotonicSeconds();
    node_.health().steps = x_.step + 1;
    if (state_msg_.plant_mode == cdi::arm_state_t::PLANT_DONE) {
      done_ = true;
      return;
    }
    if (o_.observer.empty() || controller_.mode() == ReactionMode::kSafeStop) {
      Answer(nullptr);
      return;
    }
    // Lockstep with the observer: answer with the status of this very step.
    // The observer is overdue since the first state still unanswered (in
    // real time newer states keep coming while it is silent).
    if (!pending_) pending_since_ = last_state_wall_;
    pending_ = true;
    const auto it = statuses_.find(x_.step);
    if (it != statuses_.end()) Answer(&it->second);
  }

  void OnStatus(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    cdi::observer_status_t& s = incoming_;  // reused: no allocation per step
    Rejection r = Decode(rbuf->data, rbuf->data_size, &s);
    const auto n = static_cast<std::size_t>(arm_.num_joints());
    if (r == Rejection::kNone &&
        (s.num_joints != arm_.num_joints() || s.residual.size() != n || s.r0.size() != n || s.band_lower.size() != n)) {
      r = Rejection::kSize;
    }
    if (r == Rejection::kNone && s.step <= last_answered_) r = Rejection::kDuplicate;  // answered already
    if (r != Rejection::kNone) {
      rejects_.Count(r);
      return;
    }
    if (pending_ && s.step == x_.step) {
      Answer(&s);
      return;
    }
    statuses_[s.step] = s;  // arrived before its state
    while (statuses_.size() > 64) statuses_.erase(statuses_.begin());
  }

  void Answer(const cdi::observer_status_t* s) {
    JointVector tau;
    if (s != nullptr) {
      ObserverView v;
      v.collision = s->collision;
      v.r = FromStd(s->residual);
      v.r0 = FromStd(s->r0);
      v.lower = FromStd(s->band_lower);
      v.upper = FromStd(s->band_upper);
      tau = controller_.Compute(x_, v);
    } else {
      tau = controller_.ComputeWithoutObserver(x_);
    }
    pending_ = false;
    last_answered_ = x_.step;
    statuses_.erase(statuses_.begin(), statuses_.upper_bound(x_.step));
    WriteCommand(x_.step, x_.time, static_cast<std::int8_t>(controller_.mode()), tau, &command_msg_);
    EncodeSealed(command_msg_, &command_bytes_);
    command_size_ = SealedSize(command_msg_);
    node_.PublishBytes(command_channel_, command_bytes_.data(), command_size_);
    PublishStatus();
  }

  void PublishStatus() {
    JointVector q_d, qd_d;
    controller_.Reference(x_.time, &q_d, &qd_d);
    status_.utime = SimUtime(x_.time);
    status_.step = x_.step;
    status_.sim_time = x_.time;
    status_.mode = static_cast<std::int8_t>(controller_.mode());
    status_.num_switches = controller_.num_switches();
    status_.last_switch_time = controller_.last_switch_time().value_or(-1.0);  // the message's −1: none yet
    status_.last_from = static_cast<std::int8_t>(controller_.last_from());
    status_.last_cause = static_cast<std::int8_t>(controller_.last_cause());
    status_.num_joints = arm_.num_joints();
    Assign(q_d, &status_.q_desired);
    Assign(qd_d, &status_.qd_desired);
    node_.Publish(node_.Channel(channels::kReactionStatus), status_);
  }

  Options o_;
  Arm arm_;
  Scenario scenario_;
  TrackingController tracking_;
  ReactionController controller_;
  LcmNode node_;
  cdi::arm_state_t state_msg_{};
  cdi::arm_command_t command_msg_{};
  std::string command_channel_ = node_.Channel(channels::kArmCommand);
  std::vector<std::uint8_t> command_bytes_;  // the last command as sent, to re-send
  std::size_t command_size_ = 0;
  cdi::reaction_status_t status_{};
  cdi::observer_status_t incoming_{};
  std::map<std::int64_t, cdi::observer_status_t> statuses_;  // only statuses ahead of their state
  MeasuredState x_;
  MeasuredState copy_;  // a re-sent state, checked but never applied
  RejectCounts rejects_;
  std::int64_t last_step_ = -1;
  std::int64_t last_answered_ = -1;
  double last_state_wall_ = 0.0;
  double pending_since_ = 0.0;
  bool pending_ = false;
  bool started_ = false;
  bool have_state_ = false;
  bool done_ = false;
  bool faulted_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"cdi-reaction: tracking and reaction controller as an LCM process"};
  app.footer(cdi::common::ExitCodeHelp());
  app.set_version_flag("--version", std::string("cdi-reaction ") + CDI_VERSION);
  app.add_option("--arm", o.arm, "arm YAML (nominal; the controller scales its masses)")->check(CLI::ExistingFile);
  app.add_option("--scenario", o.scenario, "scenario YAML (its trajectory is tracked)")->check(CLI::ExistingFile);
  app.add_option("--controller", o.controller, "tracking controller YAML")->check(CLI::ExistingFile);
  app.add_option("--reaction", o.reaction, "reaction strategy YAML")->check(CLI::ExistingFile);
  app.add_option("--observer", o.observer, "follow OBSERVER_STATUS_<NAME> (empty: tracking only)");
  AddLcmOptions(app, &o.url, &o.prefix, &o.faults, &o.traffic);
  AddSecurityOptions(app, &o.security);
  AddRealtimeOptions(app, &o.realtime);
  app.add_option("--state-timeout", o.state_timeout, "silence before safe stop [s]")->check(Within(1e-3, 3600.0, "s"));
  app.add_option("--observer-timeout", o.observer_timeout, "observer status overdue before safe stop [s]")
      ->check(Within(1e-3, 3600.0, "s"));
  app.add_option("--startup-timeout", o.startup_timeout, "wait for the first state [s]")
      ->check(Within(0.1, 3600.0, "s"));
  CDI_PARSE(app, argc, argv);
  return RunMain("cdi-reaction", [&] {
    ApplyRealtimeOptions(o.realtime);
    ReactionProcess p(o);
    return p.Run();
  });
}
