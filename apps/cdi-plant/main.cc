/// cdi-plant — the Simbody arm as an LCM process.
///
/// Publishes ARM_STATE (measured, after the sensor model) and GROUND_TRUTH
/// (true state, forces, τ_e) at every control step k, and applies the
/// ARM_COMMAND answering step k, zero-order-held over [t_k, t_k+1).
///
/// Timing modes:
///  - lockstep: step k+1 is integrated only after a valid command for k
///    arrives — deterministic, as fast as the machine allows.
///  - realtime: each step is paced by the wall clock; a command not there by
///    the step's deadline is late: the previous torque is held and counted.
/// --lockstep-speed caps lockstep at a multiple of real time, step to step
/// (never catching up after a stall), e.g. to watch a run in lcm-spy; 0 (the
/// default) is as fast as the peers answer.
/// In real time the timeout is also counted in control periods: that many
/// consecutive steps without a command brake too (libfranka's lost cycles).
/// Rejected commands (undecodable, refused by the bus authentication, wrong joint count,
/// non-finite, wrong step) are counted in HEALTH and never applied; a second
/// copy of the command already applied is a duplicate, counted apart. No
/// valid command for --command-timeout → FAULT: the plant brakes the joints
/// (τ = −b θ̇), publishes the fault, and keeps stepping and publishing to the
/// end.
///
/// Loss in lockstep: while the command for step k is missing, the plant
/// re-sends ARM_STATE k every --resend-after; the observer and the reaction
/// answer a state they already handled by re-sending what they published for
/// it, so a lost datagram anywhere in the loop costs one resend interval. The
/// final PLANT_DONE state is re-sent the same way until every peer seen on
/// HEALTH has finished or gone silent.
///
/// --latency-out FILE writes the command latency (ARM_STATE k published →
/// first valid ARM_COMMAND k received, wall clock) as JSON: n, p50, p99, max
/// [s], and where the loop's wall time went: loop_s (step 0 to the final
/// state), integrate_s (in the Simbody step), publish_s (sensors, ground
/// truth, encoding and sending). The file is written the one way outputs
/// are (cdi/common/atomic_file.h): checked at the start (it may be none of
/// the inputs, and its folder writable), replaced whole at the end of a run
/// that exits 0, with a `replacing` notice; a run that faulted (exit 3) or
/// an error (exit 1) leaves it untouched.
///
/// Start-up: publishes HEALTH READY until every --wait-for peer is READY
/// (no sleeps), then step 0. At the end it publishes a final ARM_STATE with
/// plant_mode PLANT_DONE and HEALTH DONE. Exit code 0 unless a fault occurred.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <vector>

#include "app_main.h"
#include "cdi/arm_command_t.hpp"
#include "cdi/common/atomic_file.h"
#include "cdi/messages/channels.h"
#include "cdi/messages/lcm_node.h"
#include "cdi/plant/arm_plant.h"
#include "cdi/plant/arm_sensors.h"
#include "inputs.h"
#include "security_options.h"

namespace {

using namespace cdi::apps;
using namespace cdi::common;
using namespace cdi::messages;
using namespace cdi::model;
using namespace cdi::plant;

/// The controller's process name (cdi-reaction's HEALTH name): the peer a
/// real-time plant must wait for.
constexpr const char* kController = "reaction";

struct Options {
  std::string arm = "config/arms/rigid_2link.yaml";
  std::string scenario = "config/scenarios/paper_case_a.yaml";
  std::string sensor = "config/sensors/ideal.yaml";
  std::string mode = "lockstep";
  double rate = 1000.0;
  double duration = -1.0;
  std::string url = channels::kDefaultUrl;
  std::string prefix;
  std::string faults;
  std::string traffic = "by-need";
  RealtimeOptions realtime;
  BusSecurity security;
  double resend_after = 0.002;
  std::string latency_out;
  std::uint64_t seed = 1;
  double command_timeout = 1.0;
  double startup_timeout = 30.0;
  double brake_damping = 20.0;
  double accuracy = 1e-9;
  std::string integrator = "rk-merson";
  double lockstep_speed = 0.0;
  std::vector<std::string> wait_for{"reaction"};
};

class PlantProcess {
 public:
  explicit PlantProcess(const Options& o)
      : o_(o),
        arm_(LoadArm(o.arm)),
        scenario_(LoadScenario(o.scenario, arm_)),
        sensor_(LoadSensorProfile(o.sensor)),
        plant_owner_(
            MakeArmPlant(arm_, scenario_, PlantOptions{1.0 / o.rate, o.accuracy, ParsePlantIntegrator(o.integrator)})),
        plant_(*plant_owner_),
        sensors_(sensor_, arm_, 1.0 / o.rate, o.seed),
        node_(o.url, o.prefix, "plant", o.faults, o.traffic == "by-need", o.security) {
    JointVector q, qd, qdd;
    scenario_.trajectory.Evaluate(0.0, &q, &qd, &qdd);
    plant_.ResetOnTrajectory(q, qd);
    node_.Subscribe(node_.Channel(channels::kArmCommand), &PlantProcess::OnCommand, this);
    tau_ = JointVector::Zero(arm_.num_joints());
    // The step bound of --duration holds for the scenario's own duration too.
    const double duration = o_.duration > 0 ? o_.duration : scenario_.duration;
    if (!(duration * o_.rate <= 1e8)) {
      throw std::invalid_argument(o_.scenario + ": duration " + NumberText(duration) + " s at --rate " +
                                  NumberText(o_.rate) + " Hz: expected at most 1e8 steps per run");
    }
  }

  int Run() {
    InstallStopHandler();
    if (!node_.WaitForPeers(o_.wait_for, o_.startup_timeout)) {
      // A signal ends the wait early: an interruption (RunMain reports it), not a timeout.
      if (InterruptSignal() != 0) return ToInt(ExitCode::kInterrupted);
      std::fprintf(stderr, "cdi-plant: peers not ready within %.1f s; stopping\n", o_.startup_timeout);
      node_.PublishHealth(cdi::health_t::FAULT);
      return 2;
    }
    node_.health().first_step = 0;
    node_.PublishHealth(cdi::health_t::RUNNING);
    const double duration = o_.duration > 0 ? o_.duration : scenario_.duration;
    const long steps = static_cast<long>(duration * o_.rate + 0.5);
    latency_.reserve(static_cast<std::size_t>(steps) + 1);
    const double period = 1.0 / o_.rate;
    const bool realtime = o_.mode == "realtime";
    const double wall_start = MonotonicSeconds();
    double last_valid = wall_start;
    double last_publish = wall_start - period;
    for (long k = 0; k <= steps && !node_.StopRequested(); ++k) {
      if (!realtime && o_.lockstep_speed > 0.0) {
        // Optional cap, measured from the previous step so that a stall of
        // the machine is not followed by a catch-up burst.
        const double not_before = last_publish + period / o_.lockstep_speed;
        while (MonotonicSeconds() < not_before) node_.Handle(not_before - MonotonicSeconds());
      }
      last_publish = MonotonicSeconds();
      if (k == 0) loop_start_ = last_publish;
      Publish(k == steps ? cdi::arm_state_t::PLANT_DONE : PlantMode());
      publish_s_ += MonotonicSeconds() - last_publish;
      if (k == steps) {
        loop_s_ = MonotonicSeconds() - loop_start_;
        LingerDone();
        break;
      }
      expected_step_ = k;
      have_command_ = false;
      if (!faulted_) {
        if (realtime) {
          // Wall-clock pacing: step k+1 starts at its deadline whether or not
          // the command came; a missing one is late and the previous torque held.
          const double deadline = wall_start + static_cast<double>(k + 1) * period;
          while (MonotonicSeconds() < deadline && !node_.StopRequested()) {
            node_.Handle(deadline - MonotonicSeconds());
          }
          if (!have_command_) ++node_.health().late_commands;
          if (MonotonicSeconds() > deadline + period) ++node_.health().missed_deadlines;
          // Lost cycles, libfranka's rule: --command-timeout × rate control
          // periods in a row without a command also brake. The wall clock
          // alone does not do: behind schedule after a stall of its own the
          // plant steps on without waiting, and finished the run before the
          // timeout's wall time had passed.
          // (Both watchdog tests are written so that a timeout that is no
          // number brakes at once; the command line refuses one anyway.)
          lost_cycles_ = have_command_ ? 0 : lost_cycles_ + 1;
          if (!(static_cast<double>(lost_cycles_) < o_.command_timeout * o_.rate)) EnterFault();
        } else {
          // The timeout counts only once the queue is empty: a command that
          // arrived while this process was descheduled is handled first.
          double resend_at = last_publish + o_.resend_after;
          while (!have_command_ && !node_.StopRequested()) {
            const double now = MonotonicSeconds();
            const double left = o_.command_timeout - (now - last_valid);
            if (now >= resend_at && left > 0.0) {
              // Lost somewhere in the loop: the peers answer a state they
              // already handled by re-sending their answer.
              node_.PublishBytes(state_channel_, state_bytes_.data(), state_size_);
              ++node_.health().resent;
              resend_at = now + o_.resend_after;
            }
            const double wait = left > 0.0 ? std::min(left, resend_at - now) : 0.0;  // NaN: no wait
            const int handled = node_.Handle(wait > 0.0 ? wait : 0.0);
            node_.MaybePublishHealth();
            if (handled <= 0 && !(left > 0.0)) break;  // a NaN wait expires too
          }
        }
        if (have_command_) last_valid = MonotonicSeconds();
        if (!(MonotonicSeconds() - last_valid < o_.command_timeout)) EnterFault();
      }
      if (faulted_) {
        node_.Handle(0.0);  // keep draining and counting
        tau_ = -o_.brake_damping * plant_.state().thetad;
      }
      const double step_start = MonotonicSeconds();
      plant_.Step(tau_);
      integrate_s_ += MonotonicSeconds() - step_start;
      node_.health().steps = k + 1;
      node_.SetRejects(rejects_);
      node_.MaybePublishHealth();
    }
    node_.SetRejects(rejects_);
    node_.PublishHealth(faulted_ ? cdi::health_t::FAULT : cdi::health_t::DONE);
    if (faulted_) {  // a braked run's latencies are no result: the file stays as it was
      if (!o_.latency_out.empty()) {
        std::fprintf(stderr, "cdi-plant: %s: not written (exit 3)%s\n", o_.latency_out.c_str(),
                     ::access(o_.latency_out.c_str(), F_OK) == 0 ? ", the existing file is untouched" : "");
      }
      return 3;
    }
    if (InterruptSignal() != 0) {  // an interrupted run's latencies are no result either
      if (!o_.latency_out.empty()) {
        std::fprintf(stderr, "cdi-plant: %s: not written (interrupted)\n", o_.latency_out.c_str());
      }
      return ToInt(ExitCode::kInterrupted);
    }
    WriteLatency();
    return 0;
  }

 private:
  /// Re-sends the PLANT_DONE state until every peer seen on HEALTH has
  /// finished or gone silent (at most 2 s): a peer that lost it would
  /// otherwise wait for its state timeout and fault.
  void LingerDone() {
    const double until = MonotonicSeconds() + 2.0;
    double resend_at = MonotonicSeconds() + o_.resend_after;
    while (!node_.PeersFinished(0.35) && MonotonicSeconds() < until && !node_.StopRequested()) {
      if (MonotonicSeconds() >= resend_at) {
        node_.PublishBytes(state_channel_, state_bytes_.data(), state_size_);
        ++node_.health().resent;
        resend_at = MonotonicSeconds() + o_.resend_after;
      }
      node_.Handle(std::max(resend_at - MonotonicSeconds(), 0.0));
    }
  }

  void WriteLatency() {
    if (o_.latency_out.empty()) return;
    std::vector<double> v(latency_.begin(), latency_.end());
    std::sort(v.begin(), v.end());
    std::ostringstream f;
    f.precision(9);
    // Without a command there is no latency: JSON null.
    auto q = [&](double p) {
      std::ostringstream o;
      o.precision(9);
      if (v.empty()) return std::string("null");
      o << v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5)];
      return o.str();
    };
    f << "{\"n\": " << v.size() << ", \"p50_s\": " << q(0.5) << ", \"p99_s\": " << q(0.99) << ", \"max_s\": " << q(1.0)
      << ", \"loop_s\": " << loop_s_ << ", \"integrate_s\": " << integrate_s_ << ", \"publish_s\": " << publish_s_
      << "}\n";
    WriteFileAtomically(o_.latency_out, f.str(), "cdi-plant");  // throws FileError: exit 1
  }

  std::int8_t PlantMode() const { return faulted_ ? cdi::arm_state_t::PLANT_BRAKING : cdi::arm_state_t::PLANT_RUNNING; }

  void EnterFault() {
    if (faulted_) return;
    faulted_ = true;
    node_.health().fault_code = cdi::health_t::FAULT_COMMAND_TIMEOUT;
    node_.health().fault_text = "no valid ARM_COMMAND for " + std::to_string(o_.command_timeout) + " s; braking";
    node_.SetRejects(rejects_);
    node_.PublishHealth(cdi::health_t::FAULT);
    std::fprintf(stderr, "cdi-plant: %s\n", node_.health().fault_text.c_str());
  }

  void Publish(std::int8_t mode) {
    sensors_.Measure(plant_, &measured_);
    WriteState(measured_, plant_.control_period(), arm_.flexible(), mode, &state_msg_);
    plant_.ActiveForces(&forces_);
    WriteGroundTruth(plant_, arm_, forces_, plant_.ExternalJointTorque(), &truth_msg_);
    node_.Publish(node_.Channel(channels::kGroundTruth), truth_msg_);
    EncodeSealed(state_msg_, &state_bytes_);
    state_size_ = SealedSize(state_msg_);
    node_.PublishBytes(state_channel_, state_bytes_.data(), state_size_);
    published_at_ = MonotonicSeconds();
  }

  void OnCommand(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    Rejection r = Decode(rbuf->data, rbuf->data_size, &command_msg_);
    if (r == Rejection::kNone) {
      r = ReadCommand(command_msg_, arm_.num_joints(), expected_step_, &received_tau_);
    }
    // Another copy of an answer already applied (this step's or an earlier
    // one's: the plant has applied every step before) is a duplicate; any
    // answer after the fault is stale.
    if (r == Rejection::kSequence && command_msg_.step < expected_step_) r = Rejection::kDuplicate;
    if (r == Rejection::kNone && have_command_) r = Rejection::kDuplicate;
    if (r == Rejection::kNone && faulted_) r = Rejection::kSequence;
    if (r != Rejection::kNone) {
      rejects_.Count(r);
      return;
    }
    tau_ = received_tau_;
    have_command_ = true;
    if (latency_.size() < latency_.capacity())
      latency_.push_back(static_cast<float>(MonotonicSeconds() - published_at_));
  }

  Options o_;
  Arm arm_;
  Scenario scenario_;
  SensorProfile sensor_;
  std::unique_ptr<ArmPlant> plant_owner_;
  ArmPlant& plant_;
  ArmSensors sensors_;
  LcmNode node_;
  MeasuredState measured_;
  std::vector<AppliedForce> forces_;
  cdi::arm_state_t state_msg_{};
  cdi::ground_truth_t truth_msg_{};
  cdi::arm_command_t command_msg_{};
  std::string state_channel_ = node_.Channel(channels::kArmState);
  std::vector<std::uint8_t> state_bytes_;
  std::size_t state_size_ = 0;
  double published_at_ = 0.0;
  // Wall time [s]: step 0 to the final state, in plant_.Step(), in Publish().
  double loop_start_ = 0.0, loop_s_ = 0.0, integrate_s_ = 0.0, publish_s_ = 0.0;
  std::vector<float> latency_;  // [s], reserved for every step
  JointVector tau_;
  JointVector received_tau_;
  RejectCounts rejects_;
  std::int64_t expected_step_ = 0;
  bool have_command_ = false;
  long lost_cycles_ = 0;  // real time: consecutive steps without a command
  bool faulted_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"cdi-plant: the Simbody arm plant as an LCM process"};
  app.footer(cdi::common::ExitCodeHelp());
  app.set_version_flag("--version", std::string("cdi-plant ") + CDI_VERSION);
  app.add_option("--arm", o.arm, "arm YAML: a planar arm (config/arms/) or a robot (config/robots/)")
      ->check(CLI::ExistingFile);
  app.add_option("--scenario", o.scenario, "scenario YAML")->check(CLI::ExistingFile);
  app.add_option("--sensor", o.sensor, "sensor profile YAML")->check(CLI::ExistingFile);
  app.add_option("--mode", o.mode, "lockstep | realtime")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--rate", o.rate, "control rate [Hz]")->check(Within(10.0, 100000.0, "Hz"));
  app.add_option("--duration", o.duration, "run length [s] (not given: the scenario's duration)")
      ->check(Within(1e-3, 1e5, "s"));
  AddLcmOptions(app, &o.url, &o.prefix, &o.faults, &o.traffic);
  AddSecurityOptions(app, &o.security);
  AddRealtimeOptions(app, &o.realtime);
  app.add_option("--resend-after", o.resend_after,
                 "lockstep: re-send the state after this long without its command [s]")
      ->check(Within(1e-4, 10.0, "s"))
      ->capture_default_str();
  app.add_option("--latency-out", o.latency_out, "write command-latency percentiles (JSON) here at the end");
  app.add_option("--seed", o.seed, "sensor noise seed")->check(IntegerIn(0, kMaxSeed, ""));
  app.add_option("--command-timeout", o.command_timeout, "wall time without a valid command before braking [s]")
      ->check(Within(1e-3, 3600.0, "s"));
  app.add_option("--startup-timeout", o.startup_timeout, "wait for peers [s]")->check(Within(0.1, 3600.0, "s"));
  app.add_option("--brake-damping", o.brake_damping, "fault brake b in τ = −b θ̇ [N·m·s/rad] (> 0: it must brake)")
      ->check(Within(0.1, 1e4, "N*m*s/rad"));
  app.add_option("--accuracy", o.accuracy, "Simbody integrator accuracy")
      ->check(Within(1e-14, 1e-2, ""))
      ->capture_default_str();
  app.add_option("--integrator", o.integrator,
                 "rk-merson | rk3 | rk2 | semi-explicit-euler2 (rk2 --accuracy 1e-4: >= 50x real time, "
                 "3e-6 rad; see plant/include/cdi/plant/simbody_chain.h)")
      ->check([](const std::string& v) {
        try {
          ParsePlantIntegrator(v);
          return std::string();
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
      })
      ->capture_default_str();
  app.add_option("--lockstep-speed", o.lockstep_speed,
                 "lockstep: at most this multiple of real time (0 = as fast as possible)")
      ->check(ZeroOrWithin(1e-3, 1e6, ""));
  app.add_option("--wait-for", o.wait_for,
                 "processes whose READY starts the run (none: empty string; --mode realtime: at least 'reaction')");
  // The checks across options, in the parse (exit 64, and --check-options runs them).
  app.callback([&o] {
    o.wait_for.erase(std::remove(o.wait_for.begin(), o.wait_for.end(), ""), o.wait_for.end());
    if (o.duration * o.rate > 1e8) {
      throw CLI::ValidationError("--duration", NumberText(o.duration) + " s at --rate " + NumberText(o.rate) +
                                                   " Hz: " + NumberText(o.duration * o.rate) +
                                                   " steps: expected at most 1e8 steps per run");
    }
    // The real-time plant steps on the wall clock from its first step: it
    // starts only once its controller is ready, so that no option runs it
    // without one (its command watchdog then brakes a controller gone silent).
    if (o.mode == "realtime" && std::find(o.wait_for.begin(), o.wait_for.end(), kController) == o.wait_for.end()) {
      throw CLI::ValidationError("--wait-for", "--mode realtime: expected the controller '" + std::string(kController) +
                                                   "' among the peers the run waits for");
    }
  });
  CDI_PARSE(app, argc, argv);
  return RunMain("cdi-plant", [&] {
    ApplyRealtimeOptions(o.realtime);
    if (!o.latency_out.empty()) {
      // Refused before the run: an input as the output, or an output that cannot be written.
      std::vector<std::string> inputs = ArmFiles(o.arm, LoadArm(o.arm));
      inputs.insert(inputs.end(), {o.scenario, o.sensor, o.faults, o.security.key_file, o.security.permissions});
      RefuseSameFiles(o.latency_out, inputs);
      AtomicFile probe(o.latency_out);
    }
    PlantProcess p(o);
    return p.Run();
  });
}
