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
#include <cmath>
#include <cstdio>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app_main.h"
#include "cdi/common/atomic_file.h"
#include "cdi/common/exit_codes.h"
#include "cdi/common/input_file.h"
#include "cdi/messages/auth.h"
#include "cdi/messages/channels.h"
#include "cdi/messages/log_writer.h"
#include "cdi/messages/translate.h"
#include "cdi/model/arm.h"
#include "cdi/model/arm_dynamics.h"
#include "cdi/model/chain_dynamics.h"
#include "inputs.h"

namespace {

using namespace cdi::apps;
using namespace cdi::common;
using namespace cdi::messages;
using namespace cdi::model;

struct Column {
  std::string name;
  double scale = 1.0;  // to SI
  int index = -1;      // position in the row
};

// The longest line a CSV may hold [bytes]: a header or a row of every column
// of kMaxJoints joints at 17 significant digits each needs a few kilobytes.
constexpr std::size_t kMaxLineBytes = 65536;

// The fraction of intervals that are gaps (> 1.5 nominal periods) above
// which the import warns on stderr: a lossy recording, or bursts of rows
// around a slower rate.
constexpr double kGapFractionWarning = 0.01;
// A gap longer than this [s] is a warning too: the detectors bridge gaps up
// to their own documented length (the GLR's max_gap, 0.05 s by default) and
// restart after a longer one.
constexpr double kLongGap = 0.05;

struct ImportError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A CSV that was read whole but holds fewer than two rows: nothing to import
// (ExitCode::kRejected, as a replay that accepted no state).
struct NothingAccepted : ImportError {
  using ImportError::ImportError;
};

std::string Trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  const auto b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(Trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

std::string Number(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

// Units each kind of column accepts, with their factor to SI.
const std::map<std::string, std::map<std::string, double>> kUnits = {
    {"time", {{"s", 1.0}, {"ms", 1e-3}}},
    {"angle", {{"rad", 1.0}, {"deg", M_PI / 180.0}}},
    {"velocity", {{"rad/s", 1.0}, {"deg/s", M_PI / 180.0}}},
    {"torque", {{"N*m", 1.0}, {"N.m", 1.0}, {"Nm", 1.0}, {"N·m", 1.0}}},
    {"current", {{"A", 1.0}, {"mA", 1e-3}}},
    {"force", {{"N", 1.0}}},
};

// The intervals between a recording's rows, in a log-spaced histogram
// (memory independent of the number of rows): kBinsPerDecade bins per decade
// from kMinInterval to kMaxInterval, each with its count and the sum of its
// intervals, so that a quantile is the mean of the intervals in its bin
// (within 0.12 % of the exact quantile; exact when they are all equal).
class IntervalHistogram {
 public:
  static constexpr int kBinsPerDecade = 2000;
  static constexpr double kMinInterval = 1e-7, kMaxInterval = 1e5;  // [s]

  IntervalHistogram()
      : count_(static_cast<std::size_t>(kBinsPerDecade * std::log10(kMaxInterval / kMinInterval)) + 1, 0),
        sum_(count_.size(), 0.0) {}

  /// @param dt an interval [s] > 0 (clamped into the histogram's range)
  void Add(double dt) {
    const double x = std::log10(std::max(dt, kMinInterval) / kMinInterval) * kBinsPerDecade;
    const std::size_t b = std::min(count_.size() - 1, static_cast<std::size_t>(x));
    ++count_[b];
    sum_[b] += dt;
    ++total_;
    largest_ = std::max(largest_, dt);
  }
  /// The p-quantile (0 < p ≤ 1) [s]: the mean interval of the bin holding it.
  double Quantile(double p) const {
    const long rank = std::max<long>(1, static_cast<long>(std::ceil(p * static_cast<double>(total_))));
    long seen = 0;
    for (std::size_t b = 0; b < count_.size(); ++b) {
      seen += count_[b];
      if (seen >= rank) return sum_[b] / static_cast<double>(count_[b]);
    }
    return largest_;
  }
  /// The mean of the intervals within [1 − rel, 1 + rel] × center [s] (bins
  /// whose mean lies there; center if none).
  double MeanNear(double center, double rel) const {
    long n = 0;
    double sum = 0.0;
    for (std::size_t b = 0; b < count_.size(); ++b) {
      if (count_[b] == 0) continue;
      const double mean = sum_[b] / static_cast<double>(count_[b]);
      if (mean >= (1.0 - rel) * center && mean <= (1.0 + rel) * center) {
        n += count_[b];
        sum += sum_[b];
      }
    }
    return n > 0 ? sum / static_cast<double>(n) : center;
  }
  long total() const { return total_; }
  double largest() const { return largest_; }

 private:
  std::vector<long> count_;
  std::vector<double> sum_;
  long total_ = 0;
  double largest_ = 0.0;
};

// Per joint: link-side torque per ampere of motor current,
// gear_ratio · torque_constant [N·m/A] (empty: no current columns allowed).
struct CurrentScale {
  JointVector torque_per_ampere;
  bool given = false;
};

class Importer {
 public:
  /// @param rate the nominal rate [Hz] (--rate), or 0: the recording's (the median interval)
  Importer(std::string path, const Arm& arm, double rate, CurrentScale currents, std::set<std::string> ignore)
      : path_(std::move(path)),
        arm_(arm),
        given_rate_(rate),
        currents_(std::move(currents)),
        ignore_(std::move(ignore)) {
    if (!arm_.is_planar()) {  // a planar arm's terms are its closed forms (arm_dynamics.h)
      dyn_.emplace(arm_);
      chain_data_ = std::make_unique<ChainData>(dyn_->model());
    }
  }

  [[noreturn]] void Fail(int line, const std::string& column, const std::string& value,
                         const std::string& expected) const {
    throw ImportError(path_ + ": row " + std::to_string(line) + (column.empty() ? "" : ", column '" + column + "'") +
                      ": value '" + value + "': expected " + expected);
  }

  void ReadHeader(int line, const std::vector<std::string>& cells) {
    const int n = arm_.num_joints();
    columns_.clear();  // read once per pass
    ignored_.clear();
    std::map<std::string, std::string> kind_of;
    kind_of["t"] = "time";
    for (int i = 1; i <= n; ++i) {
      const std::string j = std::to_string(i);
      kind_of["q" + j] = kind_of["theta" + j] = "angle";
      kind_of["qd" + j] = kind_of["thetad" + j] = "velocity";
      kind_of["tau" + j] = "torque";
      kind_of["i" + j] = "current";
    }
    kind_of["fx"] = kind_of["fy"] = kind_of["fz"] = "force";
    std::set<std::string> unused_ignores = ignore_;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string& h = cells[c];
      const auto open = h.find('['), close = h.rfind(']');
      const bool bracketed = open != std::string::npos && close != std::string::npos && close > open;
      if (ignore_.count(Trim(bracketed ? h.substr(0, open) : h))) {  // the user's choice: listed, not read
        const std::string name = Trim(bracketed ? h.substr(0, open) : h);
        unused_ignores.erase(name);
        ignored_.push_back(h);
        continue;
      }
      if (!bracketed) Fail(line, h, h, "a header cell 'name [unit]', e.g. 'q1 [rad]'");
      const std::string name = Trim(h.substr(0, open)), unit = Trim(h.substr(open + 1, close - open - 1));
      const auto k = kind_of.find(name);
      if (k == kind_of.end()) {
        Fail(line, h, name,
             "one of t, q1..q" + std::to_string(n) + ", qd.., tau.. or i.., theta.., thetad.., fx, fy" +
                 (arm_.is_planar() ? "" : ", fz") + " (" + arm_.name() + " has " + std::to_string(n) +
                 " joints), or --ignore-column '" + name + "' to skip it");
      }
      const auto& units = kUnits.at(k->second);
      const auto u = units.find(unit);
      if (u == units.end()) {
        std::string list;
        for (const auto& [un, f] : units) list += (list.empty() ? "" : ", ") + un;
        Fail(line, h, unit, "a unit of " + k->second + ": one of " + list);
      }
      if (columns_.count(name)) Fail(line, h, name, "each column once");
      columns_[name] = Column{h, u->second, static_cast<int>(c)};
    }
    if (!unused_ignores.empty()) {
      Fail(line, "", *unused_ignores.begin(),
           "a column of the header for --ignore-column (a name before its '[unit]')");
    }
    width_ = cells.size();
    std::vector<std::string> required{"t"};
    for (int i = 1; i <= n; ++i) {
      for (const char* p : {"q", "qd"}) required.push_back(p + std::to_string(i));
      if (arm_.flexible()) {
        for (const char* p : {"theta", "thetad"}) required.push_back(p + std::to_string(i));
      }
    }
    for (const std::string& r : required) {
      if (!columns_.count(r)) Fail(line, r, "<missing>", "a column '" + r + " [unit]' in the header");
    }
    from_current_.assign(static_cast<std::size_t>(n), false);
    for (int i = 1; i <= n; ++i) {
      const std::string tau = "tau" + std::to_string(i), cur = "i" + std::to_string(i);
      if (columns_.count(tau) && columns_.count(cur)) {
        Fail(line, cur, "both " + tau + " and " + cur,
             "one torque source per joint: '" + tau + " [N*m]' or '" + cur + " [A]' (--ignore-column the other)");
      }
      if (!columns_.count(tau) && !columns_.count(cur)) {
        Fail(line, tau, "<missing>", "a column '" + tau + " [N*m]' or '" + cur + " [A]' in the header");
      }
      if (columns_.count(cur)) {
        if (!currents_.given) {
          Fail(line, columns_.at(cur).name, "a motor current",
               "--torque-constant KT [N*m/A] and --gear-ratio N (one value, or one per joint) to turn it into "
               "the link-side torque N * KT * i");
        }
        from_current_[static_cast<std::size_t>(i - 1)] = true;
      }
    }
    if (!arm_.flexible() && (columns_.count("theta1") || columns_.count("thetad1"))) {
      Fail(line, "theta1", "present", "no motor columns for a rigid arm (" + arm_.name() + ")");
    }
    const int forces = static_cast<int>(columns_.count("fx") + columns_.count("fy") + columns_.count("fz"));
    if (arm_.is_planar()) {
      if (columns_.count("fz")) {
        Fail(line, columns_.at("fz").name, "fz",
             "fx, fy only: " + arm_.name() +
                 " is a planar arm (x-y plane), a force along z cannot act on it "
                 "(--ignore-column fz to drop it)");
      }
      if (columns_.count("fx") != columns_.count("fy")) Fail(line, "fx", "one of fx, fy", "both fx and fy, or neither");
    } else if (forces != 0 && forces != 3) {
      Fail(line, columns_.count("fx") ? "fx" : "fy", std::to_string(forces) + " of fx, fy, fz",
           "all three (a force on a spatial arm is a 3-D vector, world frame), or none");
    }
    has_force_ = forces > 0;
  }

  double Cell(int line, const std::vector<std::string>& cells, const std::string& name) const {
    const Column& c = columns_.at(name);
    const std::string& s = cells[static_cast<std::size_t>(c.index)];
    // strtod also reads hexadecimal ("0x1A" = 26), "inf" and "nan": a
    // recording's cell is a plain decimal number.
    const bool decimal = !s.empty() && s.find_first_not_of("0123456789+-.eE") == std::string::npos;
    char* end = nullptr;
    const double v = decimal ? std::strtod(s.c_str(), &end) : 0.0;
    if (!decimal || end != s.c_str() + s.size() || !std::isfinite(v)) {
      Fail(line, c.name, s, "a finite number (plain decimal: no hexadecimal, inf or nan)");
    }
    return v * c.scale;
  }

  JointVector Joints(int line, const std::vector<std::string>& cells, const std::string& prefix) const {
    JointVector v(arm_.num_joints());
    for (int i = 0; i < arm_.num_joints(); ++i) v[i] = Cell(line, cells, prefix + std::to_string(i + 1));
    return v;
  }

  // Motor torque, link side: the tau column, or N · KT · i from the current.
  JointVector MotorTorque(int line, const std::vector<std::string>& cells) const {
    JointVector v(arm_.num_joints());
    for (int i = 0; i < arm_.num_joints(); ++i) {
      const std::string j = std::to_string(i + 1);
      v[i] = from_current_[static_cast<std::size_t>(i)] ? currents_.torque_per_ampere[i] * Cell(line, cells, "i" + j)
                                                        : Cell(line, cells, "tau" + j);
    }
    return v;
  }

  struct Sample {
    int line;
    MeasuredState x;
    Eigen::Vector3d force{0, 0, 0};
  };

  Sample ReadRow(int line, const std::vector<std::string>& cells) {
    Sample s;
    s.line = line;
    const double t = RowTime(line, cells);
    s.x.time = t - t0_;
    // One step per nominal period: a gap skips steps, a burst takes the next.
    s.x.step = std::max<std::int64_t>(last_row_step_ + 1, std::llround(s.x.time / dt_));
    last_row_step_ = s.x.step;
    if (rows_ > 0) {
      const double interval = t - last_t_;
      if (interval > 1.5 * dt_) {
        ++gaps_;
        if (interval > longest_gap_) {
          longest_gap_ = interval;
          longest_gap_line_ = line;
          longest_gap_time_ = s.x.time;
        }
      } else if (interval < 0.5 * dt_) {
        ++bursts_;
      }
    }
    last_t_ = t;
    last_t_line_ = line;
    s.x.q = Joints(line, cells, "q");
    s.x.qd = Joints(line, cells, "qd");
    s.x.tau_motor = MotorTorque(line, cells);
    if (arm_.flexible()) {
      s.x.theta = Joints(line, cells, "theta");
      s.x.thetad = Joints(line, cells, "thetad");
      s.x.tau_elastic = ElasticTorque(s.x.q, s.x.theta);
    } else {
      s.x.theta = s.x.q;
      s.x.thetad = s.x.qd;
      s.x.tau_elastic = s.x.tau_motor;
    }
    if (has_force_) {
      s.force = {Cell(line, cells, "fx"), Cell(line, cells, "fy"), arm_.is_planar() ? 0.0 : Cell(line, cells, "fz")};
    }
    ++rows_;
    return s;
  }

  // The row's time [s], after the previous row's: a time repeated or going
  // backwards is an error naming both rows.
  double RowTime(int line, const std::vector<std::string>& cells) {
    if (cells.size() != width_) {
      Fail(line, "", std::to_string(cells.size()) + " cells", std::to_string(width_) + " cells as in the header");
    }
    const double t = Cell(line, cells, "t");
    if (rows_ == 0) t0_ = t;
    if (rows_ > 0 && !(t > last_t_)) {
      const std::string previous =
          "the previous row's (row " + std::to_string(last_t_line_) + ", " + Number(last_t_) + " s)";
      Fail(line, columns_.at("t").name, cells[static_cast<std::size_t>(columns_.at("t").index)],
           t == last_t_ ? "a time after " + previous + ": the same time twice (a duplicated row?)"
                        : "a time after " + previous + ": time goes backwards (time must increase)");
    }
    return t;
  }

  // The first pass: the header and every row's time, for the nominal period
  // (the median interval, or --rate) and the intervals' percentiles. Errors
  // in the time column are found here, before anything is written.
  void ScanTimes() {
    std::ifstream f(path_, std::ios::binary);
    if (!f) throw ImportError(path_ + ": cannot open: expected a readable CSV file");
    std::string text;
    int line = 0;
    bool header = false;
    while (ReadLine(f, line + 1, &text)) {
      ++line;
      if (!header) CheckHeaderText(line, text);
      const std::string t = Trim(text);
      if (t.empty() || t[0] == '#') continue;
      if (!header) {
        ReadHeader(line, Split(t));
        header = true;
        continue;
      }
      const double time = RowTime(line, Split(t));
      if (rows_ > 0) intervals_.Add(time - last_t_);
      last_t_ = time;
      last_t_line_ = line;
      ++rows_;
    }
    if (f.bad()) throw ImportError(path_ + ": read error after line " + std::to_string(line));
    if (!header) throw ImportError(path_ + ": no header row: expected 't [s], q1 [rad], ...'");
    if (rows_ < 2) {
      throw NothingAccepted(path_ + ": " + std::to_string(rows_) + " row" + (rows_ == 1 ? "" : "s") +
                            " accepted after the header, 0 rejected (" + std::to_string(line) +
                            " lines): expected at least 2 rows; nothing written");
    }
    // The nominal period: the mean of the intervals within 25 % of the
    // median (timestamps rounded to a microsecond or jittered average out;
    // gaps and bursts are left out).
    median_interval_ = intervals_.MeanNear(intervals_.Quantile(0.5), 0.25);
    if (given_rate_ > 0.0) {
      rate_ = given_rate_;
      if (!(median_interval_ * rate_ >= 0.5 && median_interval_ * rate_ <= 1.5)) {
        throw ImportError(path_ + ": rows " + Number(median_interval_) + " s apart (median; " +
                          Number(1.0 / median_interval_) + " Hz): expected a median interval within [0.5, 1.5] / " +
                          "--rate " + Number(rate_) + " Hz; leave --rate out to take the recording's rate");
      }
    } else {
      rate_ = 1.0 / median_interval_;
      const double whole = std::round(rate_);
      if (whole >= 1.0 && std::abs(rate_ - whole) <= 1e-6 * rate_) rate_ = whole;  // a regular recording's rate
    }
    dt_ = 1.0 / rate_;
    // Steps are 64-bit and exact in a double: a duration of at most 2^52 periods.
    if (!((last_t_ - t0_) / dt_ < 4.5e15)) {
      throw ImportError(path_ + ": " + Number(last_t_ - t0_) + " s of rows at " + Number(rate_) +
                        " Hz: expected a recording of at most 2^52 periods");
    }
    rows_ = 0;
    last_t_ = 0.0;
  }

  // One line of the CSV into `text` (without its '\n'); false at the end of
  // the file. A line holds at most kMaxLineBytes bytes and no NUL byte: a
  // file of NUL bytes (a disk image, /dev/zero copied) or without line ends
  // is refused at its first bad byte, in memory bounded by the limit.
  bool ReadLine(std::istream& in, int line, std::string* text) const {
    text->clear();
    std::streambuf* buf = in.rdbuf();
    using Traits = std::char_traits<char>;
    for (Traits::int_type c = buf->sbumpc();; c = buf->sbumpc()) {
      if (Traits::eq_int_type(c, Traits::eof())) {
        in.setstate(std::ios::eofbit);
        return !text->empty();
      }
      const char ch = Traits::to_char_type(c);
      if (ch == '\n') return true;
      if (ch == '\0') {
        Fail(line, "", "NUL byte at byte " + std::to_string(text->size() + 1) + " of the line",
             "a text file (no NUL bytes): a CSV recording");
      }
      if (text->size() >= kMaxLineBytes) {
        Fail(line, "", "a line longer than " + std::to_string(kMaxLineBytes) + " bytes",
             "lines of at most " + std::to_string(kMaxLineBytes) + " bytes (kMaxLineBytes: a row of " +
                 std::to_string(kMaxJoints) + " joints' columns needs a few kilobytes)");
      }
      text->push_back(ch);
    }
  }

  // The header names the separator and the encoding it was written in.
  void CheckHeaderText(int line, const std::string& text) const {
    if (text.rfind("\xEF\xBB\xBF", 0) == 0) {
      Fail(line, "", "UTF-8 byte-order mark (BOM)",
           "a file without a BOM (plain ASCII or UTF-8): save it without the BOM");
    }
    if (text.rfind("\xFF\xFE", 0) == 0 || text.rfind("\xFE\xFF", 0) == 0) {
      Fail(line, "", "UTF-16 byte-order mark", "an ASCII or UTF-8 file (this one is UTF-16)");
    }
    if (text.find(',') == std::string::npos) {
      if (text.find(';') != std::string::npos) Fail(line, "", "separator ';'", "',' between cells");
      if (text.find('\t') != std::string::npos) Fail(line, "", "separator tab", "',' between cells");
    }
  }

  // Reads the header, then validates and writes each row as it is read
  // (the row before the last is sent on when the next one arrives: the last
  // is marked PLANT_DONE). Nothing replaces `out` unless every row passed.
  // `signer`: signs every event as sender "import" as it is written (null:
  // --insecure, bare encodings). `point`: the force's point in its link's
  // frame [m] (z = 0 for a planar arm).
  void Run(const std::string& out, const std::string& prefix, int force_link, const Eigen::Vector3d& point,
           double contact_threshold, const std::string& force_point_problem, Signer* signer) {
    signer_ = signer;
    RequireRegularFile(path_, "a CSV recording");  // a FIFO or a device has no end: refused before it is opened
    std::ifstream f(path_, std::ios::binary);
    if (!f) throw ImportError(path_ + ": cannot open: expected a readable CSV file");
    RefuseSameFile(out, path_);
    ScanTimes();
    std::string text;
    int line = 0;
    bool header = false;
    std::unique_ptr<LogWriter> log;
    Sample pending;
    while (ReadLine(f, line + 1, &text)) {
      ++line;
      if (!header) CheckHeaderText(line, text);
      const std::string t = Trim(text);
      if (t.empty() || t[0] == '#') continue;
      if (!header) {
        ReadHeader(line, Split(t));
        header = true;
        if (has_force_ && !force_point_problem.empty()) throw ImportError(path_ + ": " + force_point_problem);
        log = std::make_unique<LogWriter>(out, "cdi-import");
        continue;
      }
      Sample s = ReadRow(line, Split(t));
      if (rows_ > 1) Emit(*log, pending, false, prefix, force_link, point, contact_threshold);
      pending = std::move(s);
    }
    if (f.bad()) throw ImportError(path_ + ": read error after line " + std::to_string(line));
    if (!header) throw ImportError(path_ + ": no header row: expected 't [s], q1 [rad], ...'");
    if (rows_ < 2) {
      throw NothingAccepted(path_ + ": " + std::to_string(rows_) + " row" + (rows_ == 1 ? "" : "s") +
                            " accepted after the header, 0 rejected (" + std::to_string(line) +
                            " lines): expected at least 2 rows; nothing written");
    }
    Emit(*log, pending, true, prefix, force_link, point, contact_threshold);
    log->Commit();
    std::printf("cdi-import: %s: %ld rows (%.3f s, %s arm, %d joints%s) -> %s\n", path_.c_str(), rows_, pending.x.time,
                arm_.flexible() ? "flexible" : "rigid", arm_.num_joints(),
                has_force_ ? ", with ground-truth force" : "", out.c_str());
    const double ms = 1e3;
    std::printf(
        "cdi-import: sample times: %s Hz nominal (%s); intervals p1 %.4g, p50 %.4g, p99 %.4g, max %.4g ms; %ld gaps "
        "(> 1.5 periods)%s, %ld bursts (< 0.5 periods)\n",
        Number(rate_).c_str(),
        given_rate_ > 0.0 ? "--rate" : ("the median interval, " + Number(median_interval_) + " s").c_str(),
        ms * intervals_.Quantile(0.01), ms * intervals_.Quantile(0.5), ms * intervals_.Quantile(0.99),
        ms * intervals_.largest(), gaps_,
        gaps_ > 0 ? (", the longest " + Number(longest_gap_) + " s before row " + std::to_string(longest_gap_line_) +
                     " (t = " + Number(longest_gap_time_) + " s)")
                        .c_str()
                  : "",
        bursts_);
    // Many gaps, or a long one, matter to the detectors: said where a user sees it.
    const double gap_fraction = static_cast<double>(gaps_) / static_cast<double>(rows_ - 1);
    if (gap_fraction > kGapFractionWarning || longest_gap_ > kLongGap) {
      std::fprintf(stderr,
                   "cdi-import: WARNING: %s: %ld of %ld intervals are gaps (> 1.5 periods of %s Hz), the longest %s s "
                   "(row %d): the detectors bridge gaps up to their max_gap and restart after longer ones\n",
                   path_.c_str(), gaps_, rows_ - 1, Number(rate_).c_str(), Number(longest_gap_).c_str(),
                   longest_gap_line_);
    }
    std::string from_current;
    for (std::size_t i = 0; i < from_current_.size(); ++i) {
      if (from_current_[i]) from_current += (from_current.empty() ? "" : ", ") + std::to_string(i + 1);
    }
    if (!from_current.empty()) {
      std::printf("cdi-import: motor torque from current (gear ratio x torque constant) on joints %s\n",
                  from_current.c_str());
    }
    for (const std::string& c : ignored_) std::printf("cdi-import: ignored column '%s' (--ignore-column)\n", c.c_str());
  }

  // Encodes one sample exactly as cdi-plant would, validates it as
  // cdi-observer does, signs it (or strips the trailer) and appends it to
  // the log.
  void Emit(LogWriter& log, const Sample& s, bool last, const std::string& prefix, int force_link,
            const Eigen::Vector3d& point, double contact_threshold) {
    WriteState(s.x, dt_, arm_.flexible(), last ? cdi::arm_state_t::PLANT_DONE : cdi::arm_state_t::PLANT_RUNNING, &msg_);
    EncodeSealed(msg_, &bytes_);  // as cdi-plant sends it (messages/wire.h); the buffer only grows
    const std::size_t size = SealedSize(msg_);
    Rejection r = Decode(bytes_.data(), static_cast<std::uint32_t>(size - kTrailerBytes), &check_);
    if (r == Rejection::kNone) r = ReadState(check_, arm_.num_joints(), last_step_, &back_);
    if (r != Rejection::kNone) Fail(s.line, "", "row", "a state cdi-observer accepts");
    last_step_ = s.x.step;
    WriteSigned(log, channels::Name(prefix, channels::kArmState), SimUtime(s.x.time), size);
    if (!has_force_) return;
    cdi::ground_truth_t& truth = truth_;
    const bool contact = s.force.norm() > contact_threshold;
    const Eigen::Vector3d f = contact ? s.force : Eigen::Vector3d::Zero();
    const JointVector tau_ext = ExternalTorque(s.x.q, force_link, point, f);
    truth.utime = SimUtime(s.x.time);
    truth.step = s.x.step;
    truth.sim_time = s.x.time;
    truth.num_joints = arm_.num_joints();
    auto assign = [](const JointVector& v, std::vector<double>* o) { o->assign(v.data(), v.data() + v.size()); };
    assign(s.x.q, &truth.q);  // the lab's best knowledge of the state: the measurement
    assign(s.x.qd, &truth.qd);
    assign(s.x.theta, &truth.theta);
    assign(s.x.thetad, &truth.thetad);
    assign(s.x.tau_motor, &truth.tau_motor);
    assign(s.x.tau_elastic, &truth.tau_elastic);
    assign(tau_ext, &truth.tau_ext);
    truth.energy = Energy(s.x);
    truth.in_contact = contact;
    truth.num_forces = contact ? 1 : 0;
    truth.forces.resize(static_cast<std::size_t>(truth.num_forces));
    if (contact) {
      cdi::external_force_t& e = truth.forces[0];
      e = cdi::external_force_t{};
      e.link = force_link + 1;
      e.source = cdi::external_force_t::OBSTACLE;
      const int dims = arm_.is_planar() ? 2 : 3;  // a planar arm's z stays 0
      const Eigen::Vector3d pw = PointWorld(s.x.q, force_link, point);
      for (int d = 0; d < dims; ++d) {
        e.point_body[d] = point[d];
        e.point_world[d] = pw[d];
        e.force_world[d] = f[d];
      }
    }
    EncodeSealed(truth, &bytes_);
    WriteSigned(log, channels::Name(prefix, channels::kGroundTruth), SimUtime(s.x.time), SealedSize(truth));
  }

  // Appends bytes_[0, size) (an encoding and room for its trailer) to the
  // log: signed with the next counter, or bare without a signer.
  void WriteSigned(LogWriter& log, const std::string& channel, std::int64_t utime, std::size_t size) {
    if (signer_ != nullptr) {
      signer_->Sign(channel, bytes_.data(), size);
    } else {
      size -= kTrailerBytes;
    }
    log.Write(channel, utime, bytes_.data(), size);
  }

 private:
  // K(θ − q) from the measured encoders, as cdi-plant's sensors compute it.
  JointVector ElasticTorque(const JointVector& q, const JointVector& theta) const {
    if (arm_.is_planar()) return cdi::model::ElasticTorque(*arm_.planar, q, theta);
    JointVector t = JointVector::Zero(arm_.num_joints());
    for (int i = 0; i < arm_.num_joints(); ++i) t[i] = arm_.flexibility(i).stiffness * (theta[i] - q[i]);
    return t;
  }

  // τ_e = Jᵀ(q) F for F [N] (world) at `point` of link `link` (0-based).
  JointVector ExternalTorque(const JointVector& q, int link, const Eigen::Vector3d& point, const Eigen::Vector3d& f) {
    if (arm_.is_planar()) {
      return PointJacobian(*arm_.planar, q, link, Eigen::Vector2d(point.x(), point.y())).transpose() *
             Eigen::Vector2d(f.x(), f.y());
    }
    return dyn_->PointJacobian(q, link, point).transpose() * f;
  }

  Eigen::Vector3d PointWorld(const JointVector& q, int link, const Eigen::Vector3d& point) {
    if (arm_.is_planar()) {
      const Eigen::Vector2d p = PointPosition(*arm_.planar, q, link, Eigen::Vector2d(point.x(), point.y()));
      return {p.x(), p.y(), 0.0};
    }
    return dyn_->PointPosition(q, link, point);
  }

  // Total energy [J] at the measured state: links' kinetic and potential,
  // and for flexible joints the rotors' kinetic and the springs' energy.
  double Energy(const MeasuredState& x) {
    if (arm_.is_planar()) return TotalEnergy(*arm_.planar, x.q, x.qd, x.theta, x.thetad);
    const ChainModel& model = dyn_->model();
    double e = KineticEnergy(model, *chain_data_, x.q, x.qd) + PotentialEnergy(model, *chain_data_, x.q);
    for (int i = 0; i < arm_.num_joints() && arm_.flexible(); ++i) {
      const JointFlexibility& fl = arm_.flexibility(i);
      const double dq = x.theta[i] - x.q[i];
      e += 0.5 * fl.rotor_inertia * x.thetad[i] * x.thetad[i] + 0.5 * fl.stiffness * dq * dq;
    }
    return e;
  }

  std::string path_;
  Arm arm_;
  std::optional<ChainDynamics> dyn_;       // spatial arms only: Pinocchio
  std::unique_ptr<ChainData> chain_data_;  // spatial arms: the energy's workspace
  double given_rate_;                      // --rate [Hz], or 0
  double rate_ = 0.0, dt_ = 0.0;           // the nominal rate [Hz] and period [s]
  double median_interval_ = 0.0;           // [s]
  IntervalHistogram intervals_;            // every interval between rows (ScanTimes)
  CurrentScale currents_;
  std::set<std::string> ignore_;
  std::vector<std::string> ignored_;  // header cells skipped by --ignore-column
  std::vector<bool> from_current_;    // per joint: torque from i_j
  std::map<std::string, Column> columns_;
  std::size_t width_ = 0;
  bool has_force_ = false;
  double t0_ = 0.0, last_t_ = 0.0;
  int last_t_line_ = 0;
  long rows_ = 0, gaps_ = 0, bursts_ = 0;
  double longest_gap_ = 0.0, longest_gap_time_ = 0.0;  // [s]
  int longest_gap_line_ = 0;
  std::int64_t last_step_ = -1, last_row_step_ = -1;
  cdi::arm_state_t msg_{}, check_{};
  cdi::ground_truth_t truth_{};
  MeasuredState back_;
  std::vector<std::uint8_t> bytes_;
  Signer* signer_ = nullptr;
};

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
    // The output may be none of the inputs: the CSV (Importer::Run), the arm
    // file and a robot's URDF, the key file.
    std::vector<std::string> inputs = ArmFiles(arm_path, arm);
    inputs.push_back(key_file);
    RefuseSameFiles(out, inputs);
    std::unique_ptr<Signer> signer;
    if (!key_file.empty()) signer = std::make_unique<Signer>(LoadKeyFile(key_file), "import", NewSessionId());
    if (insecure && !signer) std::fprintf(stderr, "cdi-import: WARNING: INSECURE: the log is not signed\n");
    const int n = arm.num_joints();
    CurrentScale currents;
    if (torque_constant.empty() != gear_ratio.empty()) {
      throw std::invalid_argument(std::string(torque_constant.empty() ? "--gear-ratio" : "--torque-constant") +
                                  " without " + (torque_constant.empty() ? "--torque-constant" : "--gear-ratio") +
                                  ": expected both (tau = N * KT * i) or neither");
    }
    if (!torque_constant.empty()) {
      const JointVector kt = PerJoint(torque_constant, "--torque-constant", n);
      const JointVector ratio = PerJoint(gear_ratio, "--gear-ratio", n);
      currents.torque_per_ampere = ratio.cwiseProduct(kt);
      currents.given = true;
    }
    Importer im(csv, arm, rate, currents, std::set<std::string>(ignore_columns.begin(), ignore_columns.end()));
    const std::size_t dims = arm.is_planar() ? 2 : 3;
    std::string force_point_problem;
    if (force_link < 1 || force_point.size() != dims || force_link > n) {
      force_point_problem = arm.is_planar() ? "has fx, fy: expected --force-link (1.." + std::to_string(n) +
                                                  ") and --force-point X Y for its point"
                                            : "has fx, fy, fz: expected --force-link (1.." + std::to_string(n) +
                                                  ") and --force-point X Y Z for its point (link frame, spatial arm)";
    }
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    for (std::size_t d = 0; d < force_point.size() && d < dims; ++d) {
      point[static_cast<Eigen::Index>(d)] = force_point[d];
    }
    try {
      im.Run(out, prefix, std::max(0, force_link - 1), point, contact_threshold, force_point_problem, signer.get());
    } catch (const NothingAccepted& e) {
      std::fprintf(stderr, "cdi-import: %s\n", e.what());
      return ToInt(ExitCode::kRejected);
    }
    return ToInt(ExitCode::kOk);
  });
}
