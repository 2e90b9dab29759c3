/// cdi-observer — momentum observers, dynamic threshold, collision detection
/// and isolation as an LCM process.
///
/// For every valid ARM_STATE it updates each configured observer (one or
/// more, side by side on the same data) and publishes, per observer named N,
/// OBSERVER_STATUS_N every step and COLLISION_EVENT_N when a collision
/// latches. A gap in the state's step sequence is counted as lost and the
/// update uses the true elapsed time; a state that fails to decode, has the
/// wrong joint count, non-finite values, or a step not after the last one is
/// rejected and counted (HEALTH), never integrated. OPERATOR RESET_COLLISION
/// clears the latch. Once the plant reports PLANT_BRAKING (its fault brake),
/// detection is disarmed for the rest of the run: the brake's own
/// acceleration, seen through the model's mass error, would read as a hit.
///
/// Replay: read states from an lcm-logger log with LCM's file provider and
/// write the output to a new log, e.g.
///   cdi-observer --input-url 'file:///run.lcm?speed=0' --lcm-url 'file:///replay.lcm?mode=w' ...
/// Replaying a live run reproduces its OBSERVER_STATUS stream bit for bit.
/// A replayed log is checked whole first (messages/log_check.h): if it is
/// truncated or corrupt, the states before the damage are replayed and the
/// process then says where the log ends and exits with code 4. With the
/// run's --key-file every event's MAC is verified: a tampered or spliced
/// event is named by its byte offset the same way.
/// The run ends with the plant's final state (plant_mode PLANT_DONE); silence
/// for --state-timeout after the start is a fault (exit 3).
/// A replay checks every state's identity (arm kind, joint count) against
/// --arm. The detectors are made for the nominal period of the replayed
/// log: the first state's control period (a recording imported at 94 Hz
/// replays at 94 Hz), or 1/--rate when given, which every state must then
/// carry; a state with another control period is an error (exit 1) saying
/// what was expected and found. Samples are integrated over their true
/// intervals (sim_time); an interval longer than --max-gap [s] restarts
/// the observers with a --restart-settle hold-off, a shorter one is bridged.
/// Armed time: per observer, the fraction of the samples after the
/// threshold's settle on which it could detect (no hold-off, every band
/// finite: CollisionDetector's Detection::armed; samples after the plant's
/// brake are not counted) is printed at the end of a replay; below
/// --min-armed-fraction it is a warning on stderr and exit 7
/// (ExitCode::kNotArmed), with the output written. A replay that accepted no state, or rejected more than
/// --max-rejected-fraction of them, exits 5 with the counts. A file://
/// output (mode=w) is written beside the target and renamed over it when the
/// run ends with exit 0 or 4, after checking it holds every event published
/// (apps/common/file_output.h); after any other exit the target is untouched.
/// It may not be the input file nor any other file the run reads (--arm and
/// a robot's URDF, --observer, --threshold, --faults, --key-file,
/// --permissions).
///
/// Loss and restarts: a second copy of the state last handled (the plant
/// re-sends it when its command is overdue) is a duplicate: counted, never
/// integrated again, and answered by re-sending the statuses published for
/// it, which the reaction may have lost. A first state after step 0 means
/// this process joined a run in progress (it was restarted): the observers
/// start from that state and detection is held off for --restart-settle, as
/// after a long gap; `restarts` in OBSERVER_STATUS and `first_step` in
/// HEALTH say so.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

#include "app_main.h"
#include "cdi/collision_event_t.hpp"
#include "cdi/common/exit_codes.h"
#include "cdi/common/input_file.h"
#include "cdi/messages/channels.h"
#include "cdi/messages/lcm_node.h"
#include "cdi/messages/log_check.h"
#include "cdi/observer/monitor.h"
#include "cdi/observer/observer_config.h"
#include "cdi/observer/threshold.h"
#include "cdi/observer/threshold_identity.h"
#include "cdi/observer_status_t.hpp"
#include "file_output.h"
#include "inputs.h"
#include "log_prefix.h"
#include "security_options.h"

namespace {

using namespace cdi::apps;
using namespace cdi::common;
using namespace cdi::messages;
using namespace cdi::model;
using namespace cdi::observer;

// A replay input with no event: nothing to accept (ExitCode::kRejected).
struct EmptyInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string arm = "config/arms/rigid_2link.yaml";
  std::vector<std::string> observers{"config/observers/second_order.yaml"};
  std::vector<std::string> thresholds;
  std::string url = channels::kDefaultUrl;
  std::string input_url;  // default: url
  std::string prefix;
  std::string faults;
  std::string traffic = "by-need";
  RealtimeOptions realtime;
  BusSecurity security;
  double rate = 1000.0;
  bool rate_given = false;  // --rate on the command line (a replay takes the log's otherwise)
  double state_timeout = 1.0;
  double startup_timeout = 30.0;
  double max_gap = 0.05;  // [s]
  double min_armed_fraction = 0.95;
  double restart_settle = 1.5;
  IsolationOptions isolation;
  double max_rejected_fraction = 0.01;
};

struct Channel {
  ObserverConfig config;
  Threshold threshold;
  Monitor monitor;  // the detector, the threshold's band and the collision logic
  std::string status_channel, event_channel;
  cdi::observer_status_t status;
  cdi::collision_event_t event;
  std::vector<std::uint8_t> status_bytes;  // the last status as sent, to re-send
  std::size_t status_size = 0;
  std::int64_t after_settle = 0, armed = 0;  // samples after the threshold's settle, and those armed
  std::string threshold_path;
};

void Assign(const JointVector& v, std::vector<double>* out) { out->assign(v.data(), v.data() + v.size()); }

class ObserverProcess {
 public:
  explicit ObserverProcess(const Options& o)
      : o_(o), arm_(LoadArm(o.arm)), node_(o.url, o.prefix, "observer", o.faults, o.traffic == "by-need", o.security) {
    if (o.thresholds.size() != o.observers.size()) {
      throw std::invalid_argument("expected one --threshold per --observer (got " +
                                  std::to_string(o.thresholds.size()) + " for " + std::to_string(o.observers.size()) +
                                  ")");
    }
    const int n = arm_.num_joints();
    for (std::size_t i = 0; i < o.observers.size(); ++i) {
      Threshold th = LoadThreshold(o.thresholds[i], n);
      // A calibrated threshold may carry a model-error compensation.
      ObserverConfig c = LoadObserverConfig(o.observers[i], n);
      CheckThresholdIdentity(th, o.thresholds[i], c, arm_);  // its own detector's and arm's, or none
      for (const auto& other : channels_) {
        if (other->config.name == c.name) {  // both would publish on one channel, interleaved
          throw std::invalid_argument(o.observers[i] + ": observer name '" + c.name +
                                      "' is taken by another --observer: expected a name of its own per observer");
        }
      }
      c = c.Identified(th.model_parameters);
      Monitor monitor(c, th, arm_, 1.0 / o.rate, o.isolation);
      auto ch = std::make_unique<Channel>(Channel{c,
                                                  std::move(th),
                                                  std::move(monitor),
                                                  node_.Channel(channels::kObserverStatus) + "_" + c.name,
                                                  node_.Channel(channels::kCollisionEvent) + "_" + c.name,
                                                  {},
                                                  {},
                                                  {},
                                                  0,
                                                  0,
                                                  0,
                                                  o.thresholds[i]});
      channels_.push_back(std::move(ch));
    }
    if (!o.input_url.empty() && o.input_url != o.url) {
      std::string input_url = o.input_url;
      if (o.input_url.rfind("file://", 0) == 0) {
        // LCM's file provider stops quietly at a truncated event and skips
        // damage: check the whole file first, say where it ends at the end.
        const std::string file = o.input_url.substr(7, o.input_url.find('?') - 7);
        // A FIFO or a device has no end and LCM's reader would block on it.
        cdi::common::RequireRegularFile(file, "an LCM log to replay");
        // With the key (--key-file) every event's tag is verified too.
        // --insecure accepts unsigned datagrams, so a log without trailers too (cdi-import --insecure).
        input_check_ = CheckLogFile(file, !o.security.insecure, node_.verifier().keys(), LoadPermissions(o.security));
        input_check_.problem = file + ": " + input_check_.problem;
        if (input_check_.ok && input_check_.events == 0) {  // liblcm cannot open it ("Failed to read first event")
          throw EmptyInput(file + ": an empty log (0 events, " + std::to_string(input_check_.file_bytes) +
                           " bytes): expected a recording of ARM_STATE to replay; nothing written");
        }
        if (!input_check_.ok) {  // replay the events before the damage, and nothing after it
          whole_part_ = std::make_unique<LogPrefixCopy>(file, input_check_.valid_bytes);
          input_url = "file://" + whole_part_->path() +
                      o.input_url.substr(o.input_url.find('?') == std::string::npos ? o.input_url.size()
                                                                                    : o.input_url.find('?'));
        }
      }
      input_ = std::make_unique<lcm::LCM>(input_url);
      if (!input_->good()) throw std::runtime_error("LCM could not open input URL '" + o.input_url + "'");
    }
    if (!input_ || o.rate_given) {
      period_ = 1.0 / o.rate;
      period_known_ = true;
      for (const auto& c : channels_) CheckThresholdPeriod(c->threshold, c->threshold_path, period_, "--rate");
    }
    if (input_) {
      node_.Subscribe(*input_, node_.Channel(channels::kArmState), &ObserverProcess::OnState, this);
    } else {
      node_.Subscribe(node_.Channel(channels::kArmState), &ObserverProcess::OnState, this);
    }
    node_.SetOperatorHandler([this](std::int8_t action) {
      if (action == cdi::operator_command_t::RESET_COLLISION) {
        for (auto& c : channels_) c->monitor.ClearCollision();
      }
    });
  }

  int Run() {
    InstallStopHandler();
    const double start = MonotonicSeconds();
    node_.PublishHealth(cdi::health_t::READY);
    while (!done_ && !node_.StopRequested()) {
      // Silence is judged only on an empty queue: after this process was
      // descheduled, the states that arrived meanwhile are handled first
      // (seen in a main job on a loaded VM: it faulted at step 5554 of 10000
      // while the plant, not waiting for it, ran to the end).
      int rc = input_ ? input_->handleTimeout(0) : node_.Handle(0.0);
      if (rc == 0) {
        const double now = MonotonicSeconds();
        const double silence = started_ ? now - last_state_wall_ : now - start;
        const double limit = started_ ? o_.state_timeout : o_.startup_timeout;
        if (!(silence <= limit)) {  // a limit that is no number expires
          node_.health().fault_code = cdi::health_t::FAULT_STATE_TIMEOUT;
          node_.health().fault_text = "no ARM_STATE for " + std::to_string(limit) + " s";
          std::fprintf(stderr, "cdi-observer: %s\n", node_.health().fault_text.c_str());
          node_.SetRejects(rejects_);
          node_.PublishHealth(cdi::health_t::FAULT);
          return started_ ? 3 : 2;
        }
        rc = input_ ? input_->handleTimeout(static_cast<int>(100)) : node_.Handle(0.1);
      }
      if (input_) node_.Handle(0.0);  // operator messages, peers
      if (rc < 0) break;              // end of a replayed log, or an LCM error
      node_.SetRejects(rejects_);
      node_.MaybePublishHealth();
    }
    node_.SetRejects(rejects_);
    if (InterruptSignal() != 0) return ToInt(ExitCode::kInterrupted);  // no result: RunMain reports it
    if (!mismatch_.empty()) {
      node_.health().fault_code = cdi::health_t::FAULT_INTERNAL;
      node_.health().fault_text = "replay input is not this run's: " + mismatch_;
      node_.PublishHealth(cdi::health_t::FAULT);
      std::fprintf(stderr, "cdi-observer: %s: %s\n", o_.input_url.c_str(), mismatch_.c_str());
      return ToInt(ExitCode::kError);
    }
    if (!input_check_.ok) {
      // The states before the damage were replayed; the output is complete
      // for them. The run is not: say where the input ends, exit non-zero.
      node_.health().fault_code = cdi::health_t::FAULT_INTERNAL;
      node_.health().fault_text = "replay input damaged: " + input_check_.problem;
      node_.PublishHealth(cdi::health_t::FAULT);
      std::fprintf(stderr, "cdi-observer: replay input damaged: %s\n", input_check_.problem.c_str());
      return ToInt(ExitCode::kDamagedLog);
    }
    if (input_) {
      // A replay that applied nothing (a wrong --prefix, a log without
      // ARM_STATE, another arm's states) or rejected many is no result.
      const std::int64_t rejected = rejects_.total();
      const double fraction =
          static_cast<double>(rejected) / static_cast<double>(std::max<std::int64_t>(1, accepted_ + rejected));
      if (accepted_ == 0 || fraction > o_.max_rejected_fraction) {
        const std::string counts =
            std::to_string(accepted_) + " ARM_STATE accepted on '" + node_.Channel(channels::kArmState) + "', " +
            std::to_string(rejected) + " rejected (decode " + std::to_string(rejects_.decode) + ", size " +
            std::to_string(rejects_.size) + ", nonfinite " + std::to_string(rejects_.nonfinite) + ", sequence " +
            std::to_string(rejects_.sequence) + ", checksum " + std::to_string(rejects_.checksum) + ")";
        node_.health().fault_code = cdi::health_t::FAULT_INTERNAL;
        node_.health().fault_text = "replay rejected: " + counts;
        node_.PublishHealth(cdi::health_t::FAULT);
        std::fprintf(stderr, "cdi-observer: replay of %s: %s: expected %s (check --prefix and --arm)\n",
                     o_.input_url.c_str(), counts.c_str(),
                     accepted_ == 0
                         ? "at least one accepted state"
                         : ("at most " + std::to_string(o_.max_rejected_fraction) + " of them rejected").c_str());
        return ToInt(ExitCode::kRejected);
      }
    }
    const bool armed_enough = ReportArmed();
    node_.PublishHealth(cdi::health_t::DONE);
    return ToInt(armed_enough ? ExitCode::kOk : ExitCode::kNotArmed);
  }

  std::int64_t published() const { return node_.published(); }
  std::int64_t publish_failures() const { return node_.publish_failures(); }

 private:
  // The detectors' nominal period: the replayed log's (its first state's
  // control period) when --rate is not given.
  void UseNominalPeriod(double period) {
    if (!(period >= 1e-5 && period <= 1.0)) {
      mismatch_ = "control period " + std::to_string(period) + " s in the log's first state: expected [1e-5, 1] s";
      return;
    }
    period_ = period;
    period_known_ = true;
    for (const auto& c : channels_) {
      try {
        CheckThresholdPeriod(c->threshold, c->threshold_path, period, "the replayed log's control period");
      } catch (const std::exception& e) {
        mismatch_ = e.what();
        return;
      }
    }
    if (period == 1.0 / o_.rate) return;  // the detectors were made for it
    for (auto& c : channels_) c->monitor = Monitor(c->config, c->threshold, arm_, period, o_.isolation);
  }

  // A replay's armed time per observer, printed; false if one is below
  // --min-armed-fraction (said on stderr). A live run only prints it.
  bool ReportArmed() const {
    bool enough = true;
    for (const auto& c : channels_) {
      const double fraction =
          c->after_settle > 0 ? static_cast<double>(c->armed) / static_cast<double>(c->after_settle) : 0.0;
      std::printf("cdi-observer: %s: armed on %.2f %% of %lld samples after the settle (%.3g s)\n",
                  c->config.name.c_str(), 100.0 * fraction, static_cast<long long>(c->after_settle),
                  c->threshold.active_after);
      if (input_ && c->after_settle == 0 && o_.min_armed_fraction > 0.0) {
        std::fprintf(stderr,
                     "cdi-observer: WARNING: %s: no sample after the threshold's settle (%.3g s): the log ends "
                     "before it, and nothing was tested (--min-armed-fraction 0 accepts it)\n",
                     c->config.name.c_str(), c->threshold.active_after);
        enough = false;
      } else if (input_ && fraction < o_.min_armed_fraction) {
        std::fprintf(stderr,
                     "cdi-observer: WARNING: %s: armed on %.2f %% of the %lld samples after the settle: expected at "
                     "least --min-armed-fraction %.3g (gaps longer than --max-gap, or than a GLR's max_gap, "
                     "restart the detectors; see docs/guides/recording.md)\n",
                     c->config.name.c_str(), 100.0 * fraction, static_cast<long long>(c->after_settle),
                     o_.min_armed_fraction);
        enough = false;
      }
    }
    std::fflush(stdout);
    return enough;
  }

  void OnState(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    Rejection r = Decode(rbuf->data, rbuf->data_size, &state_msg_);
    if (r == Rejection::kNone && input_) {
      mismatch_ = ArmIdentityMismatch(state_msg_, arm_.flexible(), arm_.num_joints(), arm_.name());
      // The detectors are made for one nominal period: the log's first, or --rate's.
      if (mismatch_.empty() && !period_known_) UseNominalPeriod(state_msg_.control_period);
      if (mismatch_.empty() && !(std::abs(state_msg_.control_period / period_ - 1.0) <= 1e-9)) {
        char text[200];
        std::snprintf(text, sizeof text, "control period %g s (%g Hz) at step %lld: expected %g s (%s%g%s)",
                      state_msg_.control_period, 1.0 / state_msg_.control_period,
                      static_cast<long long>(state_msg_.step), period_,
                      o_.rate_given ? "--rate " : "the log's first state's, ", 1.0 / period_,
                      o_.rate_given ? " Hz" : " Hz; or give --rate");
        mismatch_ = text;
      }
      if (!mismatch_.empty()) {
        done_ = true;  // nothing of another arm's log is applied
        return;
      }
    }
    if (r == Rejection::kNone && started_) r = CheckResentState(state_msg_, arm_.num_joints(), last_step_, &copy_);
    if (r == Rejection::kDuplicate) {
      // The plant re-sent it: the reaction may have lost what we answered.
      // The plant is alive (it waits for a command), so this is no silence.
      rejects_.Count(r);
      last_state_wall_ = MonotonicSeconds();
      for (auto& c : channels_) {
        node_.PublishBytes(c->status_channel, c->status_bytes.data(), c->status_size);
        ++node_.health().resent;
      }
      return;
    }
    if (r == Rejection::kNone) r = ReadState(state_msg_, arm_.num_joints(), last_step_, &x_);
    if (r != Rejection::kNone) {
      rejects_.Count(r);
      return;
    }
    if (!started_) {
      node_.health().first_step = x_.step;
      node_.PublishHealth(cdi::health_t::RUNNING);
    }
    const std::int64_t gap = last_step_ >= 0 ? x_.step - last_step_ - 1 : 0;
    node_.health().lost_messages += gap;
    // An interval longer than --max-gap is a restart, as is joining a run in progress.
    const bool restart = (started_ && x_.time - last_time_ > o_.max_gap) || (!started_ && x_.step > 0);
    if (restart) ++restarts_;
    if (state_msg_.plant_mode == cdi::arm_state_t::PLANT_BRAKING && !plant_braking_) {
      // The plant's fault brake (τ = −b θ̇: tens of N·m from one step to the
      // next) accelerates the arm far outside the calibrated motion, and the
      // model's mass error times that acceleration reads as ~1 N·m of τ_e:
      // without this, every observer would latch a "collision" in every brake.
      // Detection stays disarmed to the end of the run; a collision latched
      // before stays latched.
      plant_braking_ = true;
      for (auto& c : channels_) c->monitor.HoldOff(std::numeric_limits<double>::infinity());
    }
    last_step_ = x_.step;
    last_time_ = x_.time;
    ++accepted_;
    started_ = true;
    last_state_wall_ = MonotonicSeconds();
    for (auto& c : channels_) Process(*c, restart);
    node_.health().steps = x_.step + 1;
    if (state_msg_.plant_mode == cdi::arm_state_t::PLANT_DONE) done_ = true;
  }

  void Process(Channel& c, bool restarted) {
    // A restart (the detector from this sample on) holds the band off while it settles.
    const bool latched = restarted ? c.monitor.Restart(x_, o_.restart_settle) : c.monitor.Update(x_);
    const Detection& d = c.monitor.detection();
    const JointVector& r = c.monitor.residual();
    if (x_.time >= c.threshold.active_after && !plant_braking_) {
      ++c.after_settle;
      c.armed += d.armed ? 1 : 0;
    }
    cdi::observer_status_t& s = c.status;
    s.utime = SimUtime(x_.time);
    s.step = x_.step;
    s.sim_time = x_.time;
    s.observer_kind = static_cast<std::int8_t>(c.config.gains.kind);
    s.band_mode = static_cast<std::int8_t>(c.threshold.mode);
    s.num_joints = arm_.num_joints();
    Assign(r, &s.residual);
    Assign(c.monitor.evaluator().lower(), &s.band_lower);
    Assign(c.monitor.evaluator().upper(), &s.band_upper);
    Assign(c.threshold.R0(x_.time), &s.r0);
    s.outside.assign(d.outside.data(), d.outside.data() + d.outside.size());
    s.contact = d.contact;
    s.contact_link = d.contact_link.value_or(-1) + 1;  // the message's 0: none
    s.collision = d.collision;
    s.collision_link = d.collision_link.value_or(-1) + 1;
    s.collision_time = d.collision_time.value_or(-1.0);  // the message's −1: none
    s.steps_lost = node_.health().lost_messages;
    s.restarts = restarts_;
    EncodeSealed(s, &c.status_bytes);
    c.status_size = SealedSize(s);
    node_.PublishBytes(c.status_channel, c.status_bytes.data(), c.status_size);
    if (!latched) return;
    cdi::collision_event_t& e = c.event;
    e.utime = s.utime;
    e.step = s.step;
    e.sim_time = s.sim_time;
    e.observer_kind = s.observer_kind;
    e.link = *d.collision_link + 1;
    e.num_joints = s.num_joints;
    e.residual = s.residual;
    e.band_lower = s.band_lower;
    e.band_upper = s.band_upper;
    Assign(d.first_exit_time, &e.first_exit_time);
    e.force_estimate_world[0] = d.force_estimate.x();
    e.force_estimate_world[1] = d.force_estimate.y();
    e.force_estimate_world[2] = d.force_estimate.z();
    node_.Publish(c.event_channel, e);
  }

  Options o_;
  Arm arm_;
  LcmNode node_;
  std::unique_ptr<LogPrefixCopy> whole_part_;  // a damaged input's whole part, which input_ reads
  std::unique_ptr<lcm::LCM> input_;
  LogCheck input_check_;
  std::vector<std::unique_ptr<Channel>> channels_;
  cdi::arm_state_t state_msg_{};
  MeasuredState x_;
  MeasuredState copy_;  // a re-sent state, checked but never integrated
  RejectCounts rejects_;
  std::int64_t last_step_ = -1;
  double last_time_ = 0.0;  // [s] of the last state integrated
  double period_ = 0.0;     // the detectors' nominal period [s]
  bool period_known_ = false;
  std::int64_t restarts_ = 0;
  std::int64_t accepted_ = 0;
  std::string mismatch_;
  bool plant_braking_ = false;
  double last_state_wall_ = 0.0;
  bool started_ = false;
  bool done_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"cdi-observer: momentum observers, threshold, detection and isolation over LCM"};
  app.footer(ExitCodeHelp());
  app.set_version_flag("--version", std::string("cdi-observer ") + CDI_VERSION);
  app.add_option("--arm", o.arm, "nominal arm YAML (each observer scales its masses)")->check(CLI::ExistingFile);
  app.add_option("--observer", o.observers, "observer YAML (repeat for several side by side)")
      ->check(CLI::ExistingFile);
  app.add_option("--threshold", o.thresholds, "threshold YAML, one per --observer (cdi-calibrate)")
      ->check(CLI::ExistingFile);
  AddLcmOptions(app, &o.url, &o.prefix, &o.faults, &o.traffic);
  AddSecurityOptions(app, &o.security);
  AddRealtimeOptions(app, &o.realtime);
  app.add_option("--input-url", o.input_url, "LCM URL to read ARM_STATE from (e.g. file:///log?speed=0)");
  app.add_option("--rate", o.rate,
                 "nominal control rate [Hz] (default: 1000 live; a replay takes its log's control period)")
      ->check(Within(10.0, 100000.0, "Hz"));
  app.add_option("--state-timeout", o.state_timeout, "silence after start before fault [s]")
      ->check(Within(1e-3, 3600.0, "s"));
  app.add_option("--startup-timeout", o.startup_timeout, "wait for the first state [s]")
      ->check(Within(0.1, 3600.0, "s"));
  app.add_option("--max-gap", o.max_gap,
                 "longest interval between states integrated over [s]; a longer one restarts the observers")
      ->check(Within(1e-4, 10.0, "s"))
      ->capture_default_str();
  app.add_option("--min-armed-fraction", o.min_armed_fraction,
                 "replay: exit 7 if an observer was armed on less than this fraction of the samples after the settle")
      ->check(Within(0.0, 1.0, ""))
      ->capture_default_str();
  app.add_option("--isolation-persistence", o.isolation.refine_persistence_samples,
                 "samples a joint must stay outside its band in a row to refine the isolated link "
                 "(IsolationOptions; 1: eq. 14 on every sample)")
      ->check(IntegerIn(1, 100000, "samples"));
  app.add_option("--episode-gap", o.isolation.episode_gap_samples,
                 "samples without contact in a row that end the contact episode (IsolationOptions)")
      ->check(IntegerIn(1, 100000, "samples"));
  app.add_option("--restart-settle", o.restart_settle, "detection hold-off after a restart [s]")
      ->check(Within(0.0, 100.0, "s"));
  app.add_option("--max-rejected-fraction", o.max_rejected_fraction,
                 "replay: exit 5 if more than this fraction of the states is rejected")
      ->check(Within(0.0, 1.0, ""))
      ->capture_default_str();
  CDI_PARSE(app, argc, argv);
  o.rate_given = app.count("--rate") > 0;
  return RunMain("cdi-observer", [&] {
    ApplyRealtimeOptions(o.realtime);
    // The output may be none of the files the run reads.
    std::vector<std::string> inputs = ArmFiles(o.arm, LoadArm(o.arm));
    inputs.insert(inputs.end(), o.observers.begin(), o.observers.end());
    inputs.insert(inputs.end(), o.thresholds.begin(), o.thresholds.end());
    inputs.insert(inputs.end(), {o.faults, o.security.key_file, o.security.permissions});
    FileUrlOutput output(o.url, o.input_url, "cdi-observer", inputs);
    o.url = output.url();
    int rc = 0;
    std::int64_t published = 0, failures = 0;
    try {
      ObserverProcess p(o);
      rc = p.Run();
      published = p.published();
      failures = p.publish_failures();
    } catch (const EmptyInput& e) {  // liblcm closes the output file when p is destroyed
      std::fprintf(stderr, "cdi-observer: %s\n", e.what());
      rc = ToInt(ExitCode::kRejected);
    }
    // The loop is over: a signal from here on exits at once (removing the
    // output's temporary file), and one that came during the loop is no result.
    SetGracefulStop(false);
    if (InterruptSignal() != 0) rc = ToInt(ExitCode::kInterrupted);
    // Written only for a result: a whole run (0, or 7: detectors armed too
    // little) or the states before a damaged input's damage (4); any other
    // failure leaves the target as it was.
    if (rc == ToInt(ExitCode::kOk) || rc == ToInt(ExitCode::kDamagedLog) || rc == ToInt(ExitCode::kNotArmed)) {
      output.Commit(published, failures);
    } else if (output.active()) {
      output.Discard();
      std::fprintf(stderr, "cdi-observer: %s: not written (exit %d)%s\n", output.target().c_str(), rc,
                   ::access(output.target().c_str(), F_OK) == 0 ? ", the existing file is untouched" : "");
    }
    return rc;
  });
}
