/// cdi-import — turns a CSV recording of a real (or any) two-link arm into an
/// LCM log in cdi's message set, so that replay (cdi-observer --input-url
/// file://...), calibration and plots (cdi-plot) work on it unchanged.
///
/// The CSV: optional '#' comment lines, then a header naming every column
/// with its unit in brackets, then one row per sample:
///   t [s|ms]                              sample time, strictly increasing
///   q1..qn [rad|deg]                      link angles
///   qd1..qn [rad/s|deg/s]                 link velocities
///   tau1..taun [N*m|N.m|Nm]               motor torque applied over the previous period
///   theta1..thetan, thetad1..thetadn      motor angles/velocities, link side
///                                         (required for a flexible arm, refused for a rigid one)
///   fx [N], fy [N]                        optional: measured contact force on the robot,
///                                         world frame (ground truth); its link and point
///                                         are --force-link and --force-point
/// Columns may come in any order; extra columns are an error (a typo would
/// otherwise pass silently). Each row becomes ARM_STATE (and, with a force,
/// GROUND_TRUTH with τ_e = Jᵀ(q) F from the arm model) at step
/// k = round((t − t₀)/Δt) and time t − t₀, validated by exactly the checks a
/// live message gets (cdi::ReadState after an encode/decode round trip);
/// the last row is marked PLANT_DONE. Any error names the file, the row
/// (1-based line number) and the column, and nothing is written: the log
/// is streamed row by row into a temporary file beside --out (memory
/// independent of the number of rows) that replaces --out only when every
/// row passed (cdi/common/atomic_file.h; an existing --out is replaced and
/// the tool says so). Every event is signed as it is written (sender
/// "import", --key-file; --insecure writes bare encodings). Cells are plain
/// decimal numbers ('0x1A', 'inf', 'nan' are refused); the separator is ','
/// (a ';' or tab separator and a byte-order mark are named in the error).
///   cdi-import rec.csv --arm config/arms/rigid_2link.yaml --out rec.lcm --key-file K [--rate 1000]
///              [--force-link 2 --force-point 0.4 0] [--contact-threshold 0.5] [--prefix P]
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "app_main.h"
#include "cdi/common/atomic_file.h"
#include "cdi/common/exit_codes.h"
#include "cdi/messages/auth.h"
#include "cdi/messages/channels.h"
#include "cdi/messages/log_writer.h"
#include "cdi/messages/translate.h"
#include "cdi/model/arm_dynamics.h"

namespace {

using namespace cdi;

struct Column {
  std::string name;
  double scale = 1.0;  // to SI
  int index = -1;      // position in the row
};

struct ImportError : std::runtime_error {
  using std::runtime_error::runtime_error;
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

// Units each kind of column accepts, with their factor to SI.
const std::map<std::string, std::map<std::string, double>> kUnits = {
    {"time", {{"s", 1.0}, {"ms", 1e-3}}},
    {"angle", {{"rad", 1.0}, {"deg", M_PI / 180.0}}},
    {"velocity", {{"rad/s", 1.0}, {"deg/s", M_PI / 180.0}}},
    {"torque", {{"N*m", 1.0}, {"N.m", 1.0}, {"Nm", 1.0}, {"N·m", 1.0}}},
    {"force", {{"N", 1.0}}},
};

class Importer {
 public:
  Importer(std::string path, const ArmModel& arm, double rate) : path_(std::move(path)), arm_(arm), dt_(1.0 / rate) {}

  [[noreturn]] void Fail(int line, const std::string& column, const std::string& value, const std::string& expected) const {
    throw ImportError(path_ + ": row " + std::to_string(line) + (column.empty() ? "" : ", column '" + column + "'") +
                      ": value '" + value + "': expected " + expected);
  }

  void ReadHeader(int line, const std::vector<std::string>& cells) {
    const int n = arm_.num_joints();
    std::map<std::string, std::string> kind_of;
    kind_of["t"] = "time";
    for (int i = 1; i <= n; ++i) {
      const std::string j = std::to_string(i);
      kind_of["q" + j] = kind_of["theta" + j] = "angle";
      kind_of["qd" + j] = kind_of["thetad" + j] = "velocity";
      kind_of["tau" + j] = "torque";
    }
    kind_of["fx"] = kind_of["fy"] = "force";
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string& h = cells[c];
      const auto open = h.find('['), close = h.rfind(']');
      if (open == std::string::npos || close == std::string::npos || close < open) {
        Fail(line, h, h, "a header cell 'name [unit]', e.g. 'q1 [rad]'");
      }
      const std::string name = Trim(h.substr(0, open)), unit = Trim(h.substr(open + 1, close - open - 1));
      const auto k = kind_of.find(name);
      if (k == kind_of.end()) {
        Fail(line, h, name, "one of t, q1..q" + std::to_string(n) + ", qd.., tau.., theta.., thetad.., fx, fy");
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
    width_ = cells.size();
    std::vector<std::string> required{"t"};
    for (int i = 1; i <= n; ++i) {
      for (const char* p : {"q", "qd", "tau"}) required.push_back(p + std::to_string(i));
      if (arm_.flexible) {
        for (const char* p : {"theta", "thetad"}) required.push_back(p + std::to_string(i));
      }
    }
    for (const std::string& r : required) {
      if (!columns_.count(r)) Fail(line, r, "<missing>", "a column '" + r + " [unit]' in the header");
    }
    if (!arm_.flexible && (columns_.count("theta1") || columns_.count("thetad1"))) {
      Fail(line, "theta1", "present", "no motor columns for a rigid arm (" + arm_.name + ")");
    }
    if (columns_.count("fx") != columns_.count("fy")) Fail(line, "fx", "one of fx, fy", "both fx and fy, or neither");
    has_force_ = columns_.count("fx") > 0;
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

  struct Sample {
    int line;
    MeasuredState x;
    Eigen::Vector2d force{0, 0};
  };

  Sample ReadRow(int line, const std::vector<std::string>& cells) {
    if (cells.size() != width_) {
      Fail(line, "", std::to_string(cells.size()) + " cells", std::to_string(width_) + " cells as in the header");
    }
    Sample s;
    s.line = line;
    const double t = Cell(line, cells, "t");
    if (rows_ == 0) t0_ = t;
    if (rows_ > 0 && !(t > last_t_)) {
      Fail(line, columns_.at("t").name, cells[static_cast<std::size_t>(columns_.at("t").index)],
           "a time after the previous row's (" + std::to_string(last_t_) + " s): time must increase");
    }
    last_t_ = t;
    s.x.time = t - t0_;
    s.x.step = std::lround(s.x.time / dt_);
    s.x.q = Joints(line, cells, "q");
    s.x.qd = Joints(line, cells, "qd");
    s.x.tau_motor = Joints(line, cells, "tau");
    if (arm_.flexible) {
      s.x.theta = Joints(line, cells, "theta");
      s.x.thetad = Joints(line, cells, "thetad");
      s.x.tau_elastic = ElasticTorque(arm_, s.x.q, s.x.theta);
    } else {
      s.x.theta = s.x.q;
      s.x.thetad = s.x.qd;
      s.x.tau_elastic = s.x.tau_motor;
    }
    if (has_force_) s.force = {Cell(line, cells, "fx"), Cell(line, cells, "fy")};
    ++rows_;
    return s;
  }

  // The header names the separator and the encoding it was written in.
  void CheckHeaderText(int line, const std::string& text) const {
    if (text.rfind("\xEF\xBB\xBF", 0) == 0) {
      Fail(line, "", "UTF-8 byte-order mark (BOM)", "a file without a BOM (plain ASCII or UTF-8): save it without the BOM");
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
  // --insecure, bare encodings).
  void Run(const std::string& out, const std::string& prefix, int force_link, const Eigen::Vector2d& point,
           double contact_threshold, bool need_force_point, Signer* signer) {
    signer_ = signer;
    std::ifstream f(path_);
    if (!f) throw ImportError(path_ + ": cannot open: expected a readable CSV file");
    RefuseSameFile(out, path_);
    std::string text;
    int line = 0;
    bool header = false;
    std::unique_ptr<LogWriter> log;
    Sample pending;
    while (std::getline(f, text)) {
      ++line;
      if (!header) CheckHeaderText(line, text);
      const std::string t = Trim(text);
      if (t.empty() || t[0] == '#') continue;
      if (!header) {
        ReadHeader(line, Split(t));
        header = true;
        if (has_force_ && need_force_point) {
          throw ImportError(path_ + ": has fx, fy: expected --force-link (1.." + std::to_string(arm_.num_joints()) +
                            ") and --force-point X Y for its point");
        }
        log = std::make_unique<LogWriter>(out, "cdi-import");
        continue;
      }
      Sample s = ReadRow(line, Split(t));
      if (rows_ > 1) Emit(*log, pending, false, prefix, force_link, point, contact_threshold);
      pending = std::move(s);
    }
    if (f.bad()) throw ImportError(path_ + ": read error after line " + std::to_string(line));
    if (!header) throw ImportError(path_ + ": no header row: expected 't [s], q1 [rad], ...'");
    if (rows_ < 2) throw ImportError(path_ + ": " + std::to_string(rows_) + " rows: expected at least 2");
    Emit(*log, pending, true, prefix, force_link, point, contact_threshold);
    log->Commit();
    std::printf("cdi-import: %s: %ld rows (%.3f s, %s arm, %d joints%s) -> %s\n", path_.c_str(), rows_,
                pending.x.time, arm_.flexible ? "flexible" : "rigid", arm_.num_joints(),
                has_force_ ? ", with ground-truth force" : "", out.c_str());
  }

  // Encodes one sample exactly as cdi-plant would, validates it as
  // cdi-observer does, signs it (or strips the trailer) and appends it to
  // the log.
  void Emit(LogWriter& log, const Sample& s, bool last, const std::string& prefix, int force_link,
            const Eigen::Vector2d& point, double contact_threshold) {
    WriteState(s.x, dt_, arm_.flexible, last ? cdi::arm_state_t::PLANT_DONE : cdi::arm_state_t::PLANT_RUNNING, &msg_);
    EncodeSealed(msg_, &bytes_);  // as cdi-plant sends it (messages/wire.h); the buffer only grows
    const std::size_t size = SealedSize(msg_);
    Rejection r = Decode(bytes_.data(), static_cast<std::uint32_t>(size - kTrailerBytes), &check_);
    if (r == Rejection::kNone) r = ReadState(check_, arm_.num_joints(), last_step_, &back_);
    if (r == Rejection::kSequence) {
      Fail(s.line, columns_.at("t").name, std::to_string(s.x.time + t0_),
           "at most one row per control period (" + std::to_string(dt_) + " s; step " + std::to_string(s.x.step) +
               " repeats): give --rate");
    }
    if (r != Rejection::kNone) Fail(s.line, "", "row", "a state cdi-observer accepts");
    last_step_ = s.x.step;
    WriteSigned(log, channels::Name(prefix, channels::kArmState), SimUtime(s.x.time), size);
    if (!has_force_) return;
    cdi::ground_truth_t& truth = truth_;
    const bool contact = s.force.norm() > contact_threshold;
    const Eigen::Vector2d f = contact ? s.force : Eigen::Vector2d::Zero();
    const JointVector tau_ext = PointJacobian(arm_, s.x.q, force_link, point).transpose() * f;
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
    truth.energy = TotalEnergy(arm_, s.x.q, s.x.qd, s.x.theta, s.x.thetad);
    truth.in_contact = contact;
    truth.num_forces = contact ? 1 : 0;
    truth.forces.resize(static_cast<std::size_t>(truth.num_forces));
    if (contact) {
      cdi::external_force_t& e = truth.forces[0];
      e = cdi::external_force_t{};
      e.link = force_link + 1;
      e.source = cdi::external_force_t::OBSTACLE;
      const Eigen::Vector2d pw = PointPosition(arm_, s.x.q, force_link, point);
      e.point_body[0] = point.x();
      e.point_body[1] = point.y();
      e.point_world[0] = pw.x();
      e.point_world[1] = pw.y();
      e.force_world[0] = f.x();
      e.force_world[1] = f.y();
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
  std::string path_;
  ArmModel arm_;
  double dt_;
  std::map<std::string, Column> columns_;
  std::size_t width_ = 0;
  bool has_force_ = false;
  double t0_ = 0.0, last_t_ = 0.0;
  long rows_ = 0;
  std::int64_t last_step_ = -1;
  cdi::arm_state_t msg_{}, check_{};
  cdi::ground_truth_t truth_{};
  MeasuredState back_;
  std::vector<std::uint8_t> bytes_;
  Signer* signer_ = nullptr;
};

}  // namespace

int main(int argc, char** argv) {
  std::string csv, arm_path, out, prefix;
  double rate = 1000.0, contact_threshold = 0.0;
  int force_link = 0;
  std::vector<double> force_point;
  CLI::App app{"cdi-import: a CSV recording -> an LCM log in cdi's message set"};
  app.footer(cdi::ExitCodeHelp());
  app.set_version_flag("--version", std::string("cdi-import ") + CDI_VERSION);
  app.add_option("csv", csv, "the recording (see the header comment of apps/cdi-import/main.cc)")->required();
  app.add_option("--arm", arm_path, "arm YAML (joint count, kind; the model for tau_e of a measured force)")
      ->required()->check(CLI::ExistingFile);
  app.add_option("--out", out, "LCM log to write")->required();
  app.add_option("--rate", rate, "control rate [Hz]: step = round((t - t0) * rate)")->check(CLI::Range(1.0, 1e6));
  app.add_option("--force-link", force_link, "1-based link the measured force acts on")->check(CLI::Range(1, 6));
  app.add_option("--force-point", force_point, "its point in the link frame [m] (x y)")->expected(2);
  app.add_option("--contact-threshold", contact_threshold, "|F| above this is contact [N]")->check(CLI::Range(0.0, 1e6));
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
    std::unique_ptr<Signer> signer;
    if (!key_file.empty()) signer = std::make_unique<Signer>(LoadKeyFile(key_file), "import", NewSessionId());
    if (insecure && !signer) std::fprintf(stderr, "cdi-import: WARNING: INSECURE: the log is not signed\n");
    const ArmModel arm = LoadArmModel(arm_path);
    RefuseSameFile(out, arm_path);
    Importer im(csv, arm, rate);
    const bool need_force_point = force_link < 1 || force_point.size() != 2 || force_link > arm.num_joints();
    const Eigen::Vector2d point = force_point.size() == 2 ? Eigen::Vector2d(force_point[0], force_point[1])
                                                          : Eigen::Vector2d::Zero();
    im.Run(out, prefix, std::max(0, force_link - 1), point, contact_threshold, need_force_point, signer.get());
    return ToInt(ExitCode::kOk);
  });
}
