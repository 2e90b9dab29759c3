/// cdi-import — turns a CSV recording of any arm cdi loads (a planar arm
/// file or a robot YAML with its URDF, cdi::model::LoadArm) into an LCM log in
/// cdi's message set, so that replay (cdi-observer --input-url file://...),
/// calibration (cdi-calibrate --log) and plots (cdi-plot) work on it unchanged.
///
/// The CSV: optional '#' comment lines, then a header naming every column
/// with its unit in brackets, then one row per sample (n = the arm's joints):
///   t [s|ms]                              sample time, strictly increasing
///   q1..qn [rad|deg]                      link angles
///   qd1..qn [rad/s|deg/s]                 link velocities
///   tau1..taun [N*m|N.m|Nm]               motor torque, link side, applied over the previous period
///   i1..in [A|mA]                         or, per joint instead of tau_j: motor current, with
///                                         tau_j = gear_ratio_j * torque_constant_j * i_j
///                                         (--torque-constant, --gear-ratio)
///   theta1..thetan, thetad1..thetadn      motor angles/velocities, link side
///                                         (required for a flexible arm, refused for a rigid one)
///   fx, fy [N] (planar arm), fx, fy, fz [N] (spatial arm)
///                                         optional: measured contact force on the robot,
///                                         world frame (ground truth); its link and point
///                                         are --force-link and --force-point
/// Columns may come in any order; an unknown column is an error (a typo would
/// otherwise pass silently) unless --ignore-column names it, and the tool
/// lists the columns it ignored. Sample times are taken as the recording has
/// them: any strictly increasing times, with jitter, gaps (lost cycles) and
/// bursts. A first pass over the time column finds the nominal period Δ̄:
/// the mean of the intervals within 25 % of the median interval (a
/// log-spaced histogram of 2000 bins per decade, memory independent of the
/// rows; timestamps rounded to a microsecond, or jittered, average out, and
/// gaps and bursts are left out; a regular recording gives its period
/// exactly), and a rate within 1 ppm of a whole number of Hz is taken as
/// that number.
/// --rate R sets Δ̄ = 1/R instead, and is refused if the median interval is
/// not within [0.5, 1.5]/R. Each row becomes ARM_STATE with its true time
/// t − t₀ (sim_time), control_period Δ̄ (the nominal period cdi-observer and
/// cdi-calibrate --log take from the log), and step
/// k = max(k_prev + 1, round((t − t₀)/Δ̄)): one step per nominal period,
/// a gap skips steps, a burst (rows closer than Δ̄) takes the next step.
/// With a force, GROUND_TRUTH carries τ_e = Jᵀ(q) F from the arm model at
/// the same step and time. Every state is validated by exactly the checks a
/// live message gets (cdi::messages::ReadState after an encode/decode round trip);
/// the last row is marked PLANT_DONE. The tool says what it found: the rate,
/// the intervals' 1st, 50th and 99th percentiles and largest, the gaps
/// (intervals > 1.5 Δ̄; the longest named by row and time) and the bursts
/// (intervals < 0.5 Δ̄); a recording whose gaps are more than 1 % of its
/// intervals, or with a gap longer than kLongGap, is a warning on stderr.
/// A row at the same time as the previous one, or before it, is an error
/// naming both rows. Any error names the file, the row
/// (1-based line number) and the column, and nothing is written: the log
/// is streamed row by row into a temporary file beside --out (memory
/// independent of the number of rows) that replaces --out only when every
/// row passed (cdi/common/atomic_file.h; an existing --out is replaced and
/// the tool says so). Every event is signed as it is written (sender
/// "import", --key-file; --insecure writes bare encodings). Cells are plain
/// decimal numbers ('0x1A', 'inf', 'nan' are refused); the separator is ','
/// (a ';' or tab separator and a byte-order mark are named in the error).
/// A line holds at most 65536 bytes and no NUL byte (either is refused naming
/// the row); the CSV is a regular file (a FIFO or a device is refused unopened).
/// A CSV with fewer than two rows after its header is read but gives nothing
/// to import: exit 5 (ExitCode::kRejected) with the counts. --out may be
/// none of the inputs (the CSV, the arm file, a robot's URDF, the key file).
/// Each --force-point coordinate is a finite number in [-10, 10] m (exit 64).
///   cdi-import rec.csv --arm config/arms/rigid_2link.yaml --out rec.lcm --key-file K [--rate R]
///              [--force-link 2 --force-point 0.4 0] [--contact-threshold 0.5] [--prefix P]
///              [--torque-constant KT... --gear-ratio N...] [--ignore-column NAME...]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "app_main.h"
#include "cdi/common/exit_codes.h"
#include "cdi/messages/auth.h"
#include "cdi/model/arm.h"
#include "cdi/recording/csv_import.h"
#include "inputs.h"

namespace {

using namespace cdi::apps;
using namespace cdi::common;
using namespace cdi::messages;
using namespace cdi::model;
using namespace cdi::recording;

// One value for every joint, or one per joint; each finite and > 0.
JointVector PerJoint(const std::vector<double>& values, const std::string& option, int n) {
  if (values.size() != 1 && values.size() != static_cast<std::size_t>(n)) {
    throw std::invalid_argument(option + ": " + std::to_string(values.size()) +
                                " values: expected 1 (every joint) or " + std::to_string(n) + " (one per joint)");
  }
  JointVector v(n);
  for (int i = 0; i < n; ++i) {
    const double x = values.size() == 1 ? values[0] : values[static_cast<std::size_t>(i)];
    if (!(std::isfinite(x) && x > 0.0)) {
      throw std::invalid_argument(option + ": value '" + std::to_string(x) + "' for joint " + std::to_string(i + 1) +
                                  ": expected a finite number > 0");
    }
    v[i] = x;
  }
  return v;
}

// What the import found, as the tool says it: the rows on stdout, the sample
// times, a warning on stderr where the gaps matter to the detectors, the
// joints whose torque came from the current, the columns ignored.
void Report(const std::string& csv, const std::string& out, const Arm& arm, const ImportSummary& s) {
  std::printf("cdi-import: %s: %ld rows (%.3f s, %s arm, %d joints%s) -> %s\n", csv.c_str(), s.rows, s.duration,
              arm.flexible() ? "flexible" : "rigid", arm.num_joints(), s.has_force ? ", with ground-truth force" : "",
              out.c_str());
  char source[96], longest[160] = "";
  if (s.rate_given) {
    std::snprintf(source, sizeof source, "--rate");
  } else {
    std::snprintf(source, sizeof source, "the median interval, %g s", s.median_interval);
  }
  if (s.gaps > 0) {
    std::snprintf(longest, sizeof longest, ", the longest %g s before row %d (t = %g s)", s.longest_gap,
                  s.longest_gap_row, s.longest_gap_time);
  }
  const double ms = 1e3;
  std::printf(
      "cdi-import: sample times: %g Hz nominal (%s); intervals p1 %.4g, p50 %.4g, p99 %.4g, max %.4g ms; %ld gaps "
      "(> 1.5 periods)%s, %ld bursts (< 0.5 periods)\n",
      s.rate, source, ms * s.interval_p1, ms * s.interval_p50, ms * s.interval_p99, ms * s.interval_max, s.gaps,
      longest, s.bursts);
  // Many gaps, or a long one, matter to the detectors: said where a user sees it.
  if (GapsMatter(s)) {
    std::fprintf(stderr,
                 "cdi-import: WARNING: %s: %ld of %ld intervals are gaps (> 1.5 periods of %g Hz), the longest %g s "
                 "(row %d): the detectors bridge gaps up to their max_gap and restart after longer ones\n",
                 csv.c_str(), s.gaps, s.rows - 1, s.rate, s.longest_gap, s.longest_gap_row);
  }
  std::string from_current;
  for (const int j : s.torque_from_current) from_current += (from_current.empty() ? "" : ", ") + std::to_string(j);
  if (!from_current.empty()) {
    std::printf("cdi-import: motor torque from current (gear ratio x torque constant) on joints %s\n",
                from_current.c_str());
  }
  for (const std::string& c : s.ignored_columns) {
    std::printf("cdi-import: ignored column '%s' (--ignore-column)\n", c.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string csv, arm_path, out, prefix;
  double rate = 0.0, contact_threshold = 0.0;
  int force_link = 0;
  std::vector<double> force_point, torque_constant, gear_ratio;
  std::vector<std::string> ignore_columns;
  CLI::App app{"cdi-import: a CSV recording -> an LCM log in cdi's message set"};
  app.footer(cdi::common::ExitCodeHelp());
  app.set_version_flag("--version", std::string("cdi-import ") + CDI_VERSION);
  app.add_option("csv", csv, "the recording (see the header comment of apps/cdi-import/main.cc)")->required();
  app.add_option("--arm", arm_path,
                 "arm file: a planar arm or a robot YAML (joint count, kind; the model for tau_e of a measured force)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", out, "LCM log to write")->required();
  app.add_option("--rate", rate,
                 "the recording's nominal rate [Hz] (default: 1/the median interval between rows): control_period "
                 "= 1/rate in every state, step = max(previous + 1, round((t - t0) * rate))")
      ->check(cdi::apps::Within(1.0, 1e6, "Hz"));
  app.add_option("--force-link", force_link, "1-based link the measured force acts on")
      ->check(cdi::apps::IntegerIn(1, cdi::model::kMaxJoints, ""));
  app.add_option("--force-point", force_point, "its point in the link frame [m] (x y: planar arm; x y z: spatial arm)")
      ->expected(2, 3)
      ->check(cdi::apps::Within(-10.0, 10.0, "m"));
  app.add_option("--contact-threshold", contact_threshold, "|F| above this is contact [N]")
      ->check(cdi::apps::Within(0.0, 1e6, "N"));
  app.add_option("--torque-constant", torque_constant,
                 "motor torque constant KT [N*m/A] for current columns i1..in: one value, or one per joint")
      ->check(cdi::apps::Within(1e-6, 100.0, "N*m/A"));
  app.add_option("--gear-ratio", gear_ratio,
                 "gear ratio N (motor turns per joint turn) for current columns: one value, or one per joint; "
                 "tau = N * KT * i")
      ->check(cdi::apps::Within(1e-2, 1e4, ""));
  app.add_option("--ignore-column", ignore_columns, "a header column (its name before '[unit]') to skip (repeat)");
  app.add_option("--prefix", prefix, "channel prefix");
  std::string key_file;
  bool insecure = false;
  app.add_option("--key-file", key_file, "sign every event with this bus key file (docs/guides/security.md)")
      ->check(CLI::ExistingFile);
  app.add_flag("--insecure", insecure, "write unsigned events (for third-party LCM tools only)");
  CDI_PARSE(app, argc, argv);
  return RunMain("cdi-import", [&] {
    if (key_file.empty() && !insecure) {
      throw std::invalid_argument("expected --key-file FILE (the key the log is signed with), or --insecure");
    }
    const Arm arm = LoadArm(arm_path);
    // The output may be none of the inputs: the CSV (ImportCsv), the arm
    // file and a robot's URDF, the key file.
    std::vector<std::string> inputs = ArmFiles(arm_path, arm);
    inputs.push_back(key_file);
    RefuseSameFiles(out, inputs);
    std::unique_ptr<Signer> signer;
    if (!key_file.empty()) signer = std::make_unique<Signer>(LoadKeyFile(key_file), "import", NewSessionId());
    if (insecure && !signer) std::fprintf(stderr, "cdi-import: WARNING: INSECURE: the log is not signed\n");
    const int n = arm.num_joints();
    ImportOptions options;
    options.rate = rate;
    if (torque_constant.empty() != gear_ratio.empty()) {
      throw std::invalid_argument(std::string(torque_constant.empty() ? "--gear-ratio" : "--torque-constant") +
                                  " without " + (torque_constant.empty() ? "--torque-constant" : "--gear-ratio") +
                                  ": expected both (tau = N * KT * i) or neither");
    }
    if (!torque_constant.empty()) {
      const JointVector kt = PerJoint(torque_constant, "--torque-constant", n);
      const JointVector ratio = PerJoint(gear_ratio, "--gear-ratio", n);
      options.torque_per_ampere = ratio.cwiseProduct(kt);
    }
    options.ignore_columns.insert(ignore_columns.begin(), ignore_columns.end());
    const std::size_t dims = arm.is_planar() ? 2 : 3;
    if (force_link < 1 || force_point.size() != dims || force_link > n) {
      options.force.unknown = arm.is_planar() ? "has fx, fy: expected --force-link (1.." + std::to_string(n) +
                                                    ") and --force-point X Y for its point"
                                              : "has fx, fy, fz: expected --force-link (1.." + std::to_string(n) +
                                                    ") and --force-point X Y Z for its point (link frame, spatial arm)";
    }
    options.force.link = std::max(0, force_link - 1);
    for (std::size_t d = 0; d < force_point.size() && d < dims; ++d) {
      options.force.point[static_cast<Eigen::Index>(d)] = force_point[d];
    }
    options.force.contact_threshold = contact_threshold;
    try {
      Report(csv, out, arm, ImportCsv(csv, arm, options, LogOutput{out, prefix, signer.get(), "cdi-import"}));
    } catch (const NothingToImport& e) {
      std::fprintf(stderr, "cdi-import: %s\n", e.what());
      return ToInt(ExitCode::kRejected);
    }
    return ToInt(ExitCode::kOk);
  });
}
