#pragma once
/// @file
/// A CSV recording of any arm cdi loads (cdi::model::LoadArm) into an LCM
/// log in cdi's message set: the reader behind cdi-import, whose header
/// comment (apps/cdi-import/main.cc, docs/reference/apps.md#cdi-import) and
/// docs/guides/recording.md describe the CSV. In short: optional '#' comment
/// lines, a header naming every column with its unit in brackets ("t [s]",
/// "q1 [rad]", "qd1 [rad/s]", "tau1 [N*m]" or "i1 [A]", for a flexible arm
/// "theta1", "thetad1", optionally "fx [N]", "fy [N]"[, "fz [N]"]), then one
/// row per sample. Each row becomes an ARM_STATE at its true time since the
/// first row, stepped by the nominal period (cdi/recording/sample_times.h),
/// validated by exactly the checks a live state gets
/// (cdi::messages::ReadState after an encode/decode round trip); with force
/// columns a GROUND_TRUTH with τ_e = Jᵀ(q) F beside it. The log is written
/// row by row into a temporary file beside its path (memory independent of
/// the number of rows) that replaces it only when every row passed
/// (cdi/messages/log_writer.h). Errors name the file, the row (1-based line
/// number), the column, the value and what was expected; the expectations
/// name cdi-import's options where one would fix the input.

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "cdi/messages/auth.h"
#include "cdi/model/arm.h"
#include "cdi/model/types.h"

namespace cdi::recording {

/// The longest line a CSV may hold [bytes]: a header or a row of every
/// column of kMaxJoints joints at 17 significant digits each needs a few
/// kilobytes.
inline constexpr std::size_t kMaxLineBytes = 65536;

/// The fraction of intervals that are gaps (> 1.5 nominal periods) above
/// which a recording's gaps matter (GapsMatter): a lossy recording, or
/// bursts of rows around a slower rate.
inline constexpr double kGapFractionWarning = 0.01;
/// A gap longer than this [s] matters too: the detectors bridge gaps up to
/// their own documented length (the GLR's max_gap, 0.05 s by default) and
/// restart after a longer one.
inline constexpr double kLongGap = 0.05;

/// A recording that cannot be imported: the message names the file, and
/// where the recording is at fault its row, column, value and what was expected.
struct ImportError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A CSV that was read whole but holds fewer than two rows after its
/// header: nothing to import (cdi-import exits ExitCode::kRejected, as a
/// replay that accepted no state).
struct NothingToImport : ImportError {
  using ImportError::ImportError;
};

/// Where a recording's measured force (its fx, fy[, fz] columns, world
/// frame) acts, for the ground truth τ_e = Jᵀ(q) F.
struct ForceSite {
  int link = 0;                                     ///< the link it acts on, 0-based
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< its point in the link's frame [m] (z = 0 on a planar arm)
  double contact_threshold = 0.0;                   ///< |F| above this is contact [N]; at or below, no force
  /// Non-empty: the link and point are not known, and a header with force
  /// columns is the ImportError "PATH: <unknown>" (cdi-import: which options
  /// the force needs).
  std::string unknown;
};

/// How the rows are read.
struct ImportOptions {
  /// The nominal rate [Hz] (cdi-import --rate), or 0: the recording's own
  /// (NominalRate of NominalInterval). A given rate is refused unless the
  /// recording's nominal interval is within [0.5, 1.5] / rate.
  double rate = 0.0;
  /// Per joint, the link-side torque per ampere of motor current,
  /// gear_ratio · torque_constant [N·m/A]: a joint's column i_j [A | mA]
  /// then gives τ_j = torque_per_ampere_j · i_j. Absent: current columns are refused.
  std::optional<model::JointVector> torque_per_ampere;
  /// Header columns (a cell's name before its "[unit]", or the whole cell)
  /// that are skipped unread; each must be in the header.
  std::set<std::string> ignore_columns;
  ForceSite force;  ///< where force columns act
};

/// Where the log goes.
struct LogOutput {
  std::string path;    ///< the LCM log; none of the inputs (the CSV is checked here)
  std::string prefix;  ///< the channel prefix (cdi/messages/channels.h)
  /// Signs every event as it is written (sender "import"); null: bare
  /// encodings, no trailer (cdi-import --insecure). Not owned.
  messages::Signer* signer = nullptr;
  std::string tool;  ///< the program's name for the `replacing PATH` notice on stderr; empty: none
};

/// What an import found.
struct ImportSummary {
  long rows = 0;            ///< rows after the header, each one ARM_STATE
  double duration = 0.0;    ///< the last row's time since the first row's [s]
  bool has_force = false;   ///< force columns: a GROUND_TRUTH beside every state
  double rate = 0.0;        ///< the nominal rate [Hz]: ImportOptions::rate, or the recording's
  bool rate_given = false;  ///< true if the rate is ImportOptions::rate
  /// The recording's nominal interval Δ̄ [s] (NominalInterval: the mean of
  /// the intervals within 25 % of the median), also with a given rate.
  double median_interval = 0.0;
  double interval_p1 = 0.0;                  ///< the intervals' 1st percentile [s] (IntervalHistogram::Quantile)
  double interval_p50 = 0.0;                 ///< their median [s]
  double interval_p99 = 0.0;                 ///< their 99th percentile [s]
  double interval_max = 0.0;                 ///< the longest interval [s]
  long gaps = 0;                             ///< intervals > 1.5 nominal periods
  long bursts = 0;                           ///< intervals < 0.5 nominal periods
  double longest_gap = 0.0;                  ///< the longest gap [s] (0 without gaps)
  int longest_gap_row = 0;                   ///< the row (1-based line) after the longest gap
  double longest_gap_time = 0.0;             ///< that row's time since the first row's [s]
  std::vector<int> torque_from_current;      ///< the joints (1-based) whose torque is N · KT · i
  std::vector<std::string> ignored_columns;  ///< the header cells skipped (ImportOptions::ignore_columns), as written
};

/// Whether a recording's gaps matter to the detectors: more than
/// kGapFractionWarning of its intervals are gaps, or one is longer than kLongGap.
/// @param summary what an import found
/// @returns true if cdi-import warns of the gaps
bool GapsMatter(const ImportSummary& summary);

/// Imports a CSV recording into an LCM log. Two passes over the file: the
/// header and every row's time first (the nominal period, and every error
/// of the time column, before anything is written), then every row,
/// validated and written as it is read; the last state is marked
/// PLANT_DONE. Nothing replaces `output.path` unless every row passed.
/// @param csv the recording: a regular file (a FIFO or a device is refused unopened)
/// @param arm the arm it recorded (joint count, rigid or flexible; the
///   model for τ_e and the energy of the ground truth)
/// @param options how its rows are read
/// @param output where the log goes
/// @returns what it found: rows, sample times, torque sources, ignored columns
/// @throws NothingToImport if the CSV holds a header and fewer than two rows
/// @throws ImportError if any line, header cell or row is refused (each
///   names the file, the row and, where one is at fault, the column)
/// @throws common::InputFileError if the CSV is no regular file
/// @throws common::FileError if `output.path` is the CSV, or the log cannot be written
/// @throws std::invalid_argument if `options` do not fit `arm` (a rate
///   below 0, torque_per_ampere of another size, a known force site's link
///   out of range)
ImportSummary ImportCsv(const std::string& csv, const model::Arm& arm, const ImportOptions& options,
                        const LogOutput& output);

}  // namespace cdi::recording
