#include "cdi/recording/csv_import.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <istream>
#include <map>
#include <memory>
#include <sstream>
#include <utility>

#include "cdi/common/atomic_file.h"
#include "cdi/common/input_file.h"
#include "cdi/messages/channels.h"
#include "cdi/messages/log_writer.h"
#include "cdi/messages/translate.h"
#include "cdi/messages/wire.h"
#include "cdi/model/arm_dynamics.h"
#include "cdi/model/chain_dynamics.h"
#include "cdi/recording/sample_times.h"

namespace cdi::recording {
namespace {

using namespace cdi::common;
using namespace cdi::messages;
using namespace cdi::model;

struct Column {
  std::string name;
  double scale = 1.0;  // to SI
  int index = -1;      // position in the row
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

class Importer {
 public:
  Importer(std::string path, const Arm& arm, const ImportOptions& options)
      : path_(std::move(path)),
        arm_(arm),
        given_rate_(options.rate),
        torque_per_ampere_(options.torque_per_ampere),
        ignore_(options.ignore_columns),
        force_(options.force) {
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
        if (!torque_per_ampere_) {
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
      v[i] = from_current_[static_cast<std::size_t>(i)] ? (*torque_per_ampere_)[i] * Cell(line, cells, "i" + j)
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
    s.x.step = StepOf(last_row_step_, s.x.time, dt_);
    last_row_step_ = s.x.step;
    if (rows_ > 0) {
      const double interval = t - last_t_;
      switch (ClassifyInterval(interval, dt_)) {
        case IntervalKind::kGap:
          ++gaps_;
          if (interval > longest_gap_) {
            longest_gap_ = interval;
            longest_gap_line_ = line;
            longest_gap_time_ = s.x.time;
          }
          break;
        case IntervalKind::kBurst:
          ++bursts_;
          break;
        case IntervalKind::kRegular:
          break;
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
  // (the median interval, or the given rate) and the intervals' percentiles.
  // Errors in the time column are found here, before anything is written.
  void ScanTimes() {
    std::ifstream f(path_, std::ios::binary);
    if (!f) throw ImportError(path_ + ": cannot open: expected a readable CSV file");
    ReadRows(
        f, [] {},
        [&](int line, const std::vector<std::string>& cells) {
          const double time = RowTime(line, cells);
          if (rows_ > 0) intervals_.Add(time - last_t_);
          last_t_ = time;
          last_t_line_ = line;
          ++rows_;
        });
    median_interval_ = NominalInterval(intervals_);
    if (given_rate_ > 0.0) {
      rate_ = given_rate_;
      if (!(median_interval_ * rate_ >= 0.5 && median_interval_ * rate_ <= 1.5)) {
        throw ImportError(path_ + ": rows " + Number(median_interval_) + " s apart (median; " +
                          Number(1.0 / median_interval_) + " Hz): expected a median interval within [0.5, 1.5] / " +
                          "--rate " + Number(rate_) + " Hz; leave --rate out to take the recording's rate");
      }
    } else {
      rate_ = NominalRate(median_interval_);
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

  // One pass over the CSV in `f`: comments and blank lines skipped, the
  // first other line the header (ReadHeader, then `on_header()`), each line
  // after it a row (`on_row(line, cells)`, which counts it in rows_); then
  // the file was read whole, had a header and at least two rows.
  template <typename OnHeader, typename OnRow>
  void ReadRows(std::istream& f, OnHeader on_header, OnRow on_row) {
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
        on_header();
        continue;
      }
      on_row(line, Split(t));
    }
    if (f.bad()) throw ImportError(path_ + ": read error after line " + std::to_string(line));
    if (!header) throw ImportError(path_ + ": no header row: expected 't [s], q1 [rad], ...'");
    if (rows_ < 2) {
      throw NothingToImport(path_ + ": " + std::to_string(rows_) + " row" + (rows_ == 1 ? "" : "s") +
                            " accepted after the header, 0 rejected (" + std::to_string(line) +
                            " lines): expected at least 2 rows; nothing written");
    }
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
  // is marked PLANT_DONE). Nothing replaces the log unless every row passed.
  ImportSummary Run(const LogOutput& output) {
    signer_ = output.signer;
    prefix_ = output.prefix;
    RequireRegularFile(path_, "a CSV recording");  // a FIFO or a device has no end: refused before it is opened
    std::ifstream f(path_, std::ios::binary);
    if (!f) throw ImportError(path_ + ": cannot open: expected a readable CSV file");
    RefuseSameFile(output.path, path_);
    ScanTimes();
    std::unique_ptr<LogWriter> log;
    Sample pending;
    ReadRows(
        f,
        [&] {
          if (has_force_ && !force_.unknown.empty()) throw ImportError(path_ + ": " + force_.unknown);
          log = std::make_unique<LogWriter>(output.path, output.tool);
        },
        [&](int line, const std::vector<std::string>& cells) {
          Sample s = ReadRow(line, cells);
          if (rows_ > 1) Emit(*log, pending, false);
          pending = std::move(s);
        });
    Emit(*log, pending, true);
    log->Commit();
    return Summary(pending.x.time);
  }

 private:
  ImportSummary Summary(double duration) const {
    ImportSummary s;
    s.rows = rows_;
    s.duration = duration;
    s.has_force = has_force_;
    s.rate = rate_;
    s.rate_given = given_rate_ > 0.0;
    s.median_interval = median_interval_;
    s.interval_p1 = intervals_.Quantile(0.01);
    s.interval_p50 = intervals_.Quantile(0.5);
    s.interval_p99 = intervals_.Quantile(0.99);
    s.interval_max = intervals_.largest();
    s.gaps = gaps_;
    s.bursts = bursts_;
    s.longest_gap = longest_gap_;
    s.longest_gap_row = longest_gap_line_;
    s.longest_gap_time = longest_gap_time_;
    for (std::size_t i = 0; i < from_current_.size(); ++i) {
      if (from_current_[i]) s.torque_from_current.push_back(static_cast<int>(i + 1));
    }
    s.ignored_columns = ignored_;
    return s;
  }

  // Encodes one sample exactly as cdi-plant would, validates it as
  // cdi-observer does, signs it (or strips the trailer) and appends it to
  // the log.
  void Emit(LogWriter& log, const Sample& s, bool last) {
    WriteState(s.x, dt_, arm_.flexible(), last ? cdi::arm_state_t::PLANT_DONE : cdi::arm_state_t::PLANT_RUNNING, &msg_);
    EncodeSealed(msg_, &bytes_);  // as cdi-plant sends it (messages/wire.h); the buffer only grows
    const std::size_t size = SealedSize(msg_);
    Rejection r = Decode(bytes_.data(), static_cast<std::uint32_t>(size - kTrailerBytes), &check_);
    if (r == Rejection::kNone) r = ReadState(check_, arm_.num_joints(), last_step_, &back_);
    if (r != Rejection::kNone) Fail(s.line, "", "row", "a state cdi-observer accepts");
    last_step_ = s.x.step;
    WriteSigned(log, channels::Name(prefix_, channels::kArmState), SimUtime(s.x.time), size);
    if (!has_force_) return;
    cdi::ground_truth_t& truth = truth_;
    const bool contact = s.force.norm() > force_.contact_threshold;
    const Eigen::Vector3d f = contact ? s.force : Eigen::Vector3d::Zero();
    const JointVector tau_ext = ExternalTorque(s.x.q, force_.link, force_.point, f);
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
      e.link = force_.link + 1;
      e.source = cdi::external_force_t::OBSTACLE;
      const int dims = arm_.is_planar() ? 2 : 3;  // a planar arm's z stays 0
      const Eigen::Vector3d pw = PointWorld(s.x.q, force_.link, force_.point);
      for (int d = 0; d < dims; ++d) {
        e.point_body[d] = force_.point[d];
        e.point_world[d] = pw[d];
        e.force_world[d] = f[d];
      }
    }
    EncodeSealed(truth, &bytes_);
    WriteSigned(log, channels::Name(prefix_, channels::kGroundTruth), SimUtime(s.x.time), SealedSize(truth));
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
  double given_rate_;                      // ImportOptions::rate [Hz], or 0
  double rate_ = 0.0, dt_ = 0.0;           // the nominal rate [Hz] and period [s]
  double median_interval_ = 0.0;           // [s]
  IntervalHistogram intervals_;            // every interval between rows (ScanTimes)
  std::optional<JointVector> torque_per_ampere_;
  std::set<std::string> ignore_;
  ForceSite force_;
  std::string prefix_;
  std::vector<std::string> ignored_;  // header cells skipped (ImportOptions::ignore_columns)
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

}  // namespace

bool GapsMatter(const ImportSummary& summary) {
  const double gap_fraction =
      summary.rows > 1 ? static_cast<double>(summary.gaps) / static_cast<double>(summary.rows - 1) : 0.0;
  return gap_fraction > kGapFractionWarning || summary.longest_gap > kLongGap;
}

ImportSummary ImportCsv(const std::string& csv, const model::Arm& arm, const ImportOptions& options,
                        const LogOutput& output) {
  const int n = arm.num_joints();
  if (!(std::isfinite(options.rate) && options.rate >= 0.0)) {
    throw std::invalid_argument("rate " + Number(options.rate) + " Hz: expected a finite rate > 0, or 0");
  }
  if (options.torque_per_ampere && options.torque_per_ampere->size() != n) {
    throw std::invalid_argument("torque per ampere of " + std::to_string(options.torque_per_ampere->size()) +
                                " joints: expected " + std::to_string(n) + " (" + arm.name() + ")");
  }
  if (options.force.unknown.empty() && !(options.force.link >= 0 && options.force.link < n)) {
    throw std::invalid_argument("force link " + std::to_string(options.force.link) + " (0-based): expected 0.." +
                                std::to_string(n - 1) + " (" + arm.name() + ")");
  }
  Importer importer(csv, arm, options);
  return importer.Run(output);
}

}  // namespace cdi::recording
