/// cdi-calibrate — writes a dynamic-threshold file (paper eq. 15) from
/// collision-free closed-loop runs of the real Simbody plant and tracking
/// controller, in process, at several speeds and noise seeds
/// (see cdi/sim/calibration.h for the fit). First it identifies the
/// observer's link parameters from the same runs (--no-identify: keep the
/// config's model); the file carries that model. From --log recordings,
/// with --identify-recordings, it identifies from the recordings themselves
/// (IdentifyFromRecordings: the last third of each held out), prints the
/// held-out residual torque per joint before and after, and refuses a fit
/// that does not lower it (exit code 5); without it the recordings keep the
/// config's model. Use seeds that differ from the evaluation's.
///   cdi-calibrate --arm A --observer O --sensor S --out th.yaml
///                 [--speeds 0.5 1 2 3] [--seeds 101 102] [--table-speed 2] [--target-rate 1]
/// Or from recordings instead of simulation (a lab's collision-free runs,
/// e.g. imported by cdi-import): every ARM_STATE of each log, validated as
/// cdi-observer validates it, runs through the observer (constant r0) over
/// its true sample times. The detector is made for the recordings' nominal
/// period: their control period (every state of every log the same), or
/// 1/--rate when given, which they must then carry:
///   cdi-calibrate --arm A --observer O --log free1.lcm --log free2.lcm --out th.yaml [--rate R]
/// It prints the detector's armed time (the fraction of the samples after
/// the settle on which it could detect); below kMinArmedFraction
/// (cdi/sim/calibration.h) nothing is written and it exits 7.
/// A recording with fewer than two ARM_STATE on its channel (a wrong
/// --prefix, a log of other messages) exits 5 with the counts, as a replay
/// that accepted nothing. --out may be none of the inputs (configs, a
/// robot's URDF, recordings, --key-file).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <optional>
#include <sstream>

#include "app_main.h"
#include "cdi/common/atomic_file.h"
#include "cdi/common/input_file.h"
#include "cdi/common/interrupt.h"
#include "cdi/messages/channels.h"
#include "cdi/messages/log_check.h"
#include "cdi/messages/translate.h"
#include "cdi/observer/threshold_identity.h"
#include "cdi/sim/calibration.h"
#include "identity.h"
#include "inputs.h"

namespace {

// A recording read whole that holds no usable state on its channel
// (ExitCode::kRejected, as a replay that accepted no state).
struct NothingAccepted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A recorded datagram: with its trailer (a signed log), or bare where
// unsigned events are accepted (--insecure, a log of cdi-import --insecure).
template <typename T>
cdi::messages::Rejection DecodeEvent(const lcm::LogEvent& e, bool accept_unsigned, T* msg) {
  const auto size = static_cast<std::uint32_t>(e.datalen);
  if (accept_unsigned && !cdi::messages::HasTrailer(static_cast<const std::uint8_t*>(e.data), size)) {
    return cdi::messages::Decode(e.data, size, msg);
  }
  return cdi::messages::DecodeRecorded(e.data, size, msg);
}

// Every valid ARM_STATE of an lcm-logger log, in order; a rejected one is an error.
// `accept_unsigned` (--insecure): events without a trailer are read too.
std::vector<cdi::model::MeasuredState> ReadRecording(const std::string& path, const std::string& prefix,
                                                     const cdi::model::Arm& arm,
                                                     const std::optional<cdi::messages::KeyRing>& keys, double* period,
                                                     bool given_rate, bool accept_unsigned) {
  const int joints = arm.num_joints();
  // A FIFO or a device has no end and LCM's reader would block on it.
  cdi::common::RequireRegularFile(path, "an LCM log (--log)");
  const cdi::messages::LogCheck check = cdi::messages::CheckLogFile(path, !accept_unsigned, keys);
  if (!check.ok) throw std::runtime_error(path + ": " + check.problem + ": expected a whole log");
  lcm::LogFile log(path, "r");
  if (!log.good()) throw std::runtime_error(path + ": cannot open: expected an LCM log");
  std::vector<cdi::model::MeasuredState> out;
  cdi::arm_state_t msg{};
  std::int64_t last = -1;
  const std::string channel = cdi::messages::channels::Name(prefix, cdi::messages::channels::kArmState);
  const std::string truth_channel = cdi::messages::channels::Name(prefix, cdi::messages::channels::kGroundTruth);
  cdi::ground_truth_t truth{};
  std::int64_t other_events = 0;
  std::vector<std::string> other_channels;  // the first few, to name in the error
  for (const lcm::LogEvent* e = log.readNextEvent(); e != nullptr; e = log.readNextEvent()) {
    if (e->channel != channel) {
      ++other_events;
      if (other_channels.size() < 8 &&
          std::find(other_channels.begin(), other_channels.end(), e->channel) == other_channels.end()) {
        other_channels.push_back(e->channel);
      }
    }
    if (e->channel == truth_channel && DecodeEvent(*e, accept_unsigned, &truth) == cdi::messages::Rejection::kNone &&
        truth.in_contact) {
      // The band would be fitted on a collision's residual.
      throw std::runtime_error(path + ": event " + std::to_string(e->eventnum) + " on " + truth_channel +
                               ": ground truth reports contact at t = " + std::to_string(truth.sim_time) +
                               " s: expected a collision-free recording (cut it before the contact)");
    }
    if (e->channel != channel) continue;
    cdi::model::MeasuredState x;
    cdi::messages::Rejection r = DecodeEvent(*e, accept_unsigned, &msg);
    if (r == cdi::messages::Rejection::kNone) {
      const std::string mismatch = cdi::messages::ArmIdentityMismatch(msg, arm.flexible(), joints, arm.name());
      if (!mismatch.empty()) throw std::runtime_error(path + ": " + mismatch);
      // One nominal period for every state of every recording: --rate's, or the first state's.
      if (*period <= 0.0) *period = msg.control_period;
      if (!(std::abs(msg.control_period / *period - 1.0) <= 1e-9)) {
        char text[200];
        std::snprintf(text, sizeof text, ": control period %g s (%g Hz): expected %g s (%g Hz; %s)", msg.control_period,
                      1.0 / msg.control_period, *period, 1.0 / *period,
                      given_rate ? "--rate" : "the first recording's first state's, or give --rate");
        throw std::runtime_error(path + ": event " + std::to_string(e->eventnum) + " on " + channel + text);
      }
    }
    if (r == cdi::messages::Rejection::kNone && msg.step == last) continue;  // a re-sent copy (lockstep loss recovery)
    if (r == cdi::messages::Rejection::kNone) r = cdi::messages::ReadState(msg, joints, last, &x);
    if (r != cdi::messages::Rejection::kNone) {
      throw std::runtime_error(path + ": event " + std::to_string(e->eventnum) + " on " + channel + ": rejected (" +
                               std::to_string(static_cast<int>(r)) + "): expected states with increasing steps and " +
                               std::to_string(joints) + " joints");
    }
    last = x.step;
    out.push_back(x);
  }
  if (out.size() < 2) {
    std::string names;
    for (const std::string& c : other_channels) names += (names.empty() ? "" : ", ") + c;
    throw NothingAccepted(path + ": " + std::to_string(out.size()) + " ARM_STATE accepted on '" + channel + "', " +
                          std::to_string(other_events) + " events on other channels" +
                          (names.empty() ? "" : " (" + names + ")") +
                          ": expected a recording of at least 2 states (check --prefix); nothing written");
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cdi::apps;
  using namespace cdi::common;
  using namespace cdi::messages;
  using namespace cdi::model;
  using namespace cdi::observer;
  using namespace cdi::plant;
  using namespace cdi::reaction;
  using namespace cdi::sim;
  std::string arm_path = "config/arms/rigid_2link.yaml", observer = "config/observers/second_order.yaml";
  std::string sensor = "config/sensors/ideal.yaml", controller = "config/controllers/tracking.yaml", out;
  std::string mode = "widened";
  CalibrationSpec spec;
  CLI::App app{"cdi-calibrate: dynamic threshold from collision-free runs"};
  app.footer(ExitCodeHelp());
  app.set_version_flag("--version", std::string("cdi-calibrate ") + CDI_VERSION);
  app.add_option("--arm", arm_path, "arm YAML")->check(CLI::ExistingFile);
  app.add_option("--observer", observer, "observer YAML")->check(CLI::ExistingFile);
  app.add_option("--sensor", sensor, "sensor profile YAML")->check(CLI::ExistingFile);
  app.add_option("--controller", controller, "controller YAML")->check(CLI::ExistingFile);
  app.add_option("--out", out, "threshold file to write")->required();
  app.add_option("--mode", mode, "band: widened | shifted")->check(CLI::IsMember({"widened", "shifted"}));
  app.add_option("--speeds", spec.speeds, "joint speeds of the runs [rad/s]")->check(Within(1e-2, 50.0, "rad/s"));
  app.add_option("--seeds", spec.seeds, "sensor noise seeds")->check(IntegerIn(0, kMaxSeed, ""));
  app.add_option("--duration", spec.duration, "per run [s]")->check(Within(1.0, 1e4, "s"));
  app.add_option("--settle", spec.settle, "start-up skipped [s]")->check(Within(0.0, 100.0, "s"));
  app.add_option("--margin", spec.margin, "relative margin on K5")->check(Within(0.0, 10.0, ""));
  app.add_option("--margin-abs", spec.margin_abs, "absolute margin on K5 [N·m]")->check(Within(0.0, 100.0, "N*m"));
  app.add_option("--table-speed", spec.table_speed,
                 "> 0: r0 table along the run at this speed [rad/s] (one of --speeds)")
      ->check(ZeroOrWithin(1e-2, 50.0, "rad/s"));
  std::vector<std::string> recordings;
  std::string prefix;
  double rate = 1000.0;
  app.add_option("--log", recordings, "calibrate from this collision-free LCM log instead (repeat)")
      ->check(CLI::ExistingFile);
  app.add_option("--prefix", prefix, "channel prefix of the logs");
  app.add_option("--rate", rate, "with --log: the logs' nominal rate [Hz] (default: their control period's)")
      ->check(Within(1.0, 1e6, "Hz"));
  app.add_option(
         "--target-rate", spec.target_rate_per_hour,
         "> 0: threshold for this false-alarm rate [1/h] (Gumbel fit of 1 s block maxima) instead of the margins")
      ->check(ZeroOrWithin(1e-9, 1e6, "1/h"));
  bool no_identify = false;
  app.add_flag("--no-identify", no_identify,
               "keep the observer's own model (default: identify its link parameters from the runs first, "
               "CalibrationSpec::identify_model)");
  bool identify_recordings = false;
  app.add_flag("--identify-recordings", identify_recordings,
               "with --log: identify the observer's link parameters from the recordings (their last third held out "
               "to score the fit; a fit that does not lower the held-out residual is refused, exit 5)");
  int moves = 3;
  std::uint64_t move_seed = 1000;
  app.add_option("--moves", moves,
                 "spatial arms: minimum-jerk moves between reachable configurations to calibrate on "
                 "(instead of constant speeds; ReachableCalibrationMoves)")
      ->check(IntegerIn(1, 1000, ""));
  app.add_option("--move-seed", move_seed, "spatial arms: seed of the first move (the i-th: + i)")
      ->check(IntegerIn(0, kMaxSeed, ""));
  CalibrationSinusoids sinusoids;
  sinusoids.count = 2;
  sinusoids.seed = 2000;
  app.add_option("--sinusoids", sinusoids.count,
                 "spatial arms: sinusoids about reachable configurations to calibrate on besides the moves (each "
                 "joint at its own frequency in [0.1, 0.8] Hz, 0.1 of its range; ReachableCalibrationSinusoids)")
      ->check(IntegerIn(0, 1000, ""));
  app.add_option("--sinusoid-seed", sinusoids.seed, "spatial arms: seed of the first sinusoid (the i-th: + i)")
      ->check(IntegerIn(0, kMaxSeed, ""));
  std::string key_file;
  CLI::Option* key_option =
      app.add_option("--key-file", key_file, "verify every event of the logs with this bus key file")
          ->check(CLI::ExistingFile);
  bool insecure = false;
  app.add_flag("--insecure", insecure,
               "with --log: calibrate from recordings that are not authenticated (loud on stderr); default: "
               "--log needs --key-file")
      ->excludes(key_option);  // a key given is a key used: every event verified
  CDI_PARSE(app, argc, argv);
  const bool given_rate = app.count("--rate") > 0;
  double period = given_rate ? 1.0 / rate : 0.0;  // [s]; 0: the recordings' (ReadRecording)
  cdi::common::InstallInterruptHandler("cdi-calibrate");
  spec.identify_model = !no_identify && (recordings.empty() || identify_recordings);
  spec.mode = mode == "shifted" ? BandMode::kShifted : BandMode::kWidened;
  try {
    if (recordings.empty() && spec.table_speed > 0.0 &&
        std::none_of(spec.speeds.begin(), spec.speeds.end(),
                     [&](double v) { return std::abs(v - spec.table_speed) <= 1e-12; })) {
      std::ostringstream sp;
      for (double v : spec.speeds) sp << " " << v;
      throw std::invalid_argument("--table-speed " + std::to_string(spec.table_speed) +
                                  ": no run at that speed (--speeds" + sp.str() + "): expected one of the --speeds");
    }
    ClosedLoopSetup s;
    s.arm = LoadArm(arm_path);
    // The output may be none of the inputs (a robot's URDF and the key file too).
    RefuseSameFiles(out, recordings);
    for (std::size_t i = 0; i < recordings.size(); ++i) {  // one recording counted twice would weigh double
      for (std::size_t k = 0; k < i; ++k) {
        if (SameFile(recordings[i], recordings[k])) {
          throw std::invalid_argument("--log " + recordings[i] + ": the same file as --log " + recordings[k] +
                                      ": expected each recording once");
        }
      }
    }
    RefuseSameFiles(out, ArmFiles(arm_path, s.arm));
    RefuseSameFiles(out, {observer, sensor, controller, key_file});
    if (!s.arm.is_planar() && recordings.empty()) {
      // A spatial arm calibrates (and is identified) on reachable moves and sinusoids.
      spec.speeds.clear();
      spec.reversal_motions = ReachableCalibrationMoves(s.arm, moves, move_seed);
      for (Trajectory& t : ReachableCalibrationSinusoids(s.arm, sinusoids))
        spec.reversal_motions.push_back(std::move(t));
    }
    if (recordings.empty()) {  // simulation needs the sensor and the controller; recordings bring their own
      s.sensor = LoadSensorProfile(sensor);
      RequireCalibratableSensor(s.sensor, sensor);
      s.tracking = LoadTrackingGains(controller, s.arm);
    }
    s.observers = {LoadObserverConfig(observer, s.arm.num_joints())};
    Threshold th;
    std::vector<std::string> warnings;  // the data check's (cdi/sim/calibration.h, kOutlierFactor)
    if (recordings.empty()) {
      th = Calibrate(s, 0, spec, &warnings);
    } else {
      // Recorded data shapes the threshold: it is authenticated, or the waiver is loud.
      if (key_file.empty() && !insecure) {
        throw std::invalid_argument(
            "--log: expected --key-file FILE (the key the recordings are signed with), or --insecure to "
            "calibrate from unauthenticated recordings");
      }
      if (key_file.empty()) {
        std::fprintf(stderr,
                     "cdi-calibrate: WARNING: --insecure: the recordings are not authenticated; anyone who could "
                     "write them shapes this threshold\n");
      }
      std::vector<std::vector<MeasuredState>> recs;
      const std::optional<KeyRing> keys =
          key_file.empty() ? std::nullopt : std::optional<KeyRing>(LoadKeyFile(key_file));
      try {
        for (const std::string& p : recordings) {
          recs.push_back(ReadRecording(p, prefix, s.arm, keys, &period, given_rate, insecure));
        }
      } catch (const NothingAccepted& e) {
        std::fprintf(stderr, "cdi-calibrate: %s\n", e.what());
        return ToInt(ExitCode::kRejected);
      }
      std::vector<RecordingIdentification> fits;
      try {
        std::vector<double> armed;
        th = CalibrateFromRecordings(s.arm, s.observers, recs, period, spec, &fits, &warnings, &armed)[0];
        std::printf(
            "cdi-calibrate: %s: armed on %.2f %% of the samples after the settle (%.3g s); nominal period "
            "%g s\n",
            s.observers[0].name.c_str(), 100.0 * armed[0], spec.settle, period);
      } catch (const IdentificationRefused& e) {
        std::fprintf(stderr, "cdi-calibrate: %s; nothing written\n", e.what());
        return ToInt(ExitCode::kRejected);
      } catch (const DetectorNotArmed& e) {
        std::fprintf(stderr, "cdi-calibrate: %s\n", e.what());
        return ToInt(ExitCode::kNotArmed);
      }
      for (const RecordingIdentification& f : fits) {
        std::printf(
            "cdi-calibrate: identified from %zu samples; held-out residual torque (%zu samples) per joint, "
            "configured -> identified model [N·m rms]:",
            f.fit_samples, f.held_out_samples);
        for (Eigen::Index j = 0; j < f.rms_before.size(); ++j) {
          std::printf(" %.4g -> %.4g", f.rms_before[j], f.rms_after[j]);
        }
        std::printf("\n");
      }
    }
    if (recordings.empty()) {
      th.identity = MakeThresholdIdentity(s.observers[0], s.arm, s.sensor.name, SensorParameterText(s.sensor),
                                          s.plant.control_period);
    } else {
      std::string names;
      for (const std::string& p : recordings) names += p + "\n";
      th.identity = MakeThresholdIdentity(s.observers[0], s.arm, "recording", names, period);
    }
    std::ostringstream c;
    c << "arm " << arm_path << ", observer " << observer << ", sensor " << sensor;
    for (const std::string& p : recordings) c << "\nrecording " << p;
    if (!s.arm.is_planar()) c << "\n" << spec.reversal_motions.size() << " reachable moves from seed " << move_seed;
    c << "\nspeeds";
    for (double v : spec.speeds) c << " " << v;
    c << " rad/s, seeds";
    for (auto sd : spec.seeds) c << " " << sd;
    c << ", " << spec.duration << " s each, settle " << spec.settle << " s, margin " << spec.margin << " + "
      << spec.margin_abs << " N·m, table speed " << spec.table_speed
      << (!spec.identify_model ? ", the observer's own model"
          : recordings.empty() ? ", model identified from the runs"
                               : ", model identified from the recordings (last third held out)");
    // Loud: on stderr and in the file, beside the numbers they put in doubt;
    // "recording k" (the k-th --log) with its path.
    for (std::string& w : warnings) {
      for (std::size_t k = recordings.size(); k-- > 0;) {
        const std::string tag = "recording " + std::to_string(k + 1);
        const std::size_t at = w.find(tag), end = at + tag.size();
        if (at != std::string::npos && (end == w.size() || std::isdigit(static_cast<unsigned char>(w[end])) == 0)) {
          w.insert(end, " (" + recordings[k] + ")");
        }
      }
    }
    for (const std::string& w : warnings) {
      std::fprintf(stderr, "cdi-calibrate: WARNING: %s\n", w.c_str());
      c << "\nWARNING: " << w;
    }
    SaveThreshold(th, out, c.str(), "cdi-calibrate");
    std::printf("cdi-calibrate: wrote %s (mode %s, K5 =", out.c_str(), BandModeName(th.mode));
    for (Eigen::Index i = 0; i < th.k5.size(); ++i) std::printf(" %.4g", th.k5[i]);
    std::printf(" N·m)\n");
    return ToInt(ExitCode::kOk);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdi-calibrate: %s\n", e.what());
    return ToInt(ExitCode::kError);
  }
}
