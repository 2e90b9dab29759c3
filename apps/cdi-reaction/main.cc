/// cdi-reaction — the controller as an LCM process.
///
/// For every valid ARM_STATE of step k it publishes the ARM_COMMAND answering
/// k and a REACTION_STATUS. Now: the tracking mode (computed torque for the
/// rigid arm, motor-side PD for the flexible one; config/controllers/). The
/// reaction issue adds the mode state machine on top.
///
/// Until the first state arrives it publishes HEALTH READY every 100 ms (the
/// plant starts on it). A state that fails to decode, has the wrong joint
/// count, a non-finite value, or a step not after the last one is rejected
/// and counted. Silence for --state-timeout while running is a fault: it
/// publishes SAFE_STOP and exits 3. A final state with plant_mode PLANT_DONE
/// ends the run (exit 0).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "cdi/arm_command_t.hpp"
#include "cdi/messages/lcm_node.h"
#include "cdi/plant/scenario.h"
#include "cdi/reaction/tracking_controller.h"
#include "cdi/reaction_status_t.hpp"

namespace {

using namespace cdi;

struct Options {
  std::string arm = "config/arms/rigid_2link.yaml";
  std::string scenario = "config/scenarios/paper_case_a.yaml";
  std::string controller = "config/controllers/tracking.yaml";
  std::string url = "udpm://239.255.76.67:7667?ttl=0";
  std::string prefix;
  double state_timeout = 1.0;
  double startup_timeout = 30.0;
};

class ReactionProcess {
 public:
  explicit ReactionProcess(const Options& o)
      : o_(o),
        arm_(LoadArmModel(o.arm)),
        scenario_(LoadScenario(o.scenario, arm_)),
        controller_(arm_, scenario_.trajectory, LoadTrackingGains(o.controller, arm_.num_joints())),
        node_(o.url, o.prefix, "reaction") {
    Subscribe(node_.lcm(), node_.Channel(channels::kArmState), &ReactionProcess::OnState, this);
    status_.strategy = cdi::reaction_status_t::STRATEGY_NONE;
    status_.mode = cdi::reaction_status_t::TRACKING;
    status_.last_switch_time = -1.0;
  }

  int Run() {
    InstallStopHandler();
    const double start = MonotonicSeconds();
    node_.PublishHealth(cdi::health_t::READY);
    while (!started_) {
      if (node_.StopRequested()) return 0;
      if (MonotonicSeconds() - start > o_.startup_timeout) {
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
      const double silence = MonotonicSeconds() - last_state_wall_;
      if (silence > o_.state_timeout) {
        node_.health().fault_code = cdi::health_t::FAULT_STATE_TIMEOUT;
        node_.health().fault_text = "no ARM_STATE for " + std::to_string(o_.state_timeout) + " s";
        std::fprintf(stderr, "cdi-reaction: %s; safe stop\n", node_.health().fault_text.c_str());
        status_.last_from = status_.mode;
        status_.mode = cdi::reaction_status_t::SAFE_STOP;
        status_.last_cause = cdi::reaction_status_t::CAUSE_STATE_TIMEOUT;
        ++status_.num_switches;
        node_.Publish(node_.Channel(channels::kReactionStatus), status_);
        node_.SetRejects(rejects_);
        node_.PublishHealth(cdi::health_t::FAULT);
        return 3;
      }
      node_.Handle(o_.state_timeout - silence);
      node_.SetRejects(rejects_);
      node_.MaybePublishHealth();
    }
    node_.SetRejects(rejects_);
    node_.PublishHealth(cdi::health_t::DONE);
    return 0;
  }

 private:
  void OnState(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    Rejection r = Decode(rbuf->data, rbuf->data_size, &state_msg_);
    if (r == Rejection::kNone) r = ReadState(state_msg_, arm_.num_joints(), last_step_, &x_);
    if (r != Rejection::kNone) {
      rejects_.Count(r);
      return;
    }
    if (last_step_ >= 0 && x_.step != last_step_ + 1) node_.health().lost_messages += x_.step - last_step_ - 1;
    last_step_ = x_.step;
    started_ = true;
    last_state_wall_ = MonotonicSeconds();
    if (state_msg_.plant_mode == cdi::arm_state_t::PLANT_DONE) {
      done_ = true;
      return;
    }
    const JointVector tau = controller_.Compute(x_);
    WriteCommand(x_.step, x_.time, status_.mode, tau, &command_msg_);
    node_.Publish(node_.Channel(channels::kArmCommand), command_msg_);
    WriteStatus();
    node_.Publish(node_.Channel(channels::kReactionStatus), status_);
    node_.health().steps = x_.step + 1;
  }

  void WriteStatus() {
    JointVector q_d, qd_d, qdd_d;
    controller_.trajectory().Evaluate(x_.time, &q_d, &qd_d, &qdd_d);
    status_.utime = SimUtime(x_.time);
    status_.step = x_.step;
    status_.sim_time = x_.time;
    status_.num_joints = arm_.num_joints();
    status_.q_desired.assign(q_d.data(), q_d.data() + q_d.size());
    status_.qd_desired.assign(qd_d.data(), qd_d.data() + qd_d.size());
  }


  Options o_;
  ArmModel arm_;
  Scenario scenario_;
  TrackingController controller_;
  LcmNode node_;
  cdi::arm_state_t state_msg_{};
  cdi::arm_command_t command_msg_{};
  cdi::reaction_status_t status_{};
  MeasuredState x_;
  RejectCounts rejects_;
  std::int64_t last_step_ = -1;
  double last_state_wall_ = 0.0;
  bool started_ = false;
  bool done_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"cdi-reaction: tracking and reaction controller as an LCM process"};
  app.add_option("--arm", o.arm, "arm YAML (nominal; the controller scales its masses)")->check(CLI::ExistingFile);
  app.add_option("--scenario", o.scenario, "scenario YAML (its trajectory is tracked)")->check(CLI::ExistingFile);
  app.add_option("--controller", o.controller, "controller YAML")->check(CLI::ExistingFile);
  app.add_option("--lcm-url", o.url, "LCM URL");
  app.add_option("--prefix", o.prefix, "channel prefix");
  app.add_option("--state-timeout", o.state_timeout, "silence before safe stop [s]")->check(CLI::Range(1e-3, 3600.0));
  app.add_option("--startup-timeout", o.startup_timeout, "wait for the first state [s]")->check(CLI::Range(0.1, 3600.0));
  CLI11_PARSE(app, argc, argv);
  try {
    ReactionProcess p(o);
    return p.Run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdi-reaction: %s\n", e.what());
    return 1;
  }
}
