// A CSV recording into a log, in process (no LCM network: the log is a file
// in the test's temporary folder): the states and their steps, the sample
// times found, units and motor currents, the ground truth of a measured
// force, signing, and the errors that name the row and the column.
#include "cdi/recording/csv_import.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cdi/common/atomic_file.h"
#include "cdi/messages/channels.h"
#include "cdi/messages/log_check.h"
#include "cdi/messages/translate.h"
#include "test_arms.h"
#include "test_files.h"

namespace cdi::recording {
namespace {

using test::SourcePath;
using test::WriteTempFile;

const model::Arm& Rigid() {
  static const model::Arm arm = model::LoadArm(SourcePath("config/arms/rigid_2link.yaml"));
  return arm;
}

constexpr char kHeader[] = "t [s],q1 [rad],q2 [rad],qd1 [rad/s],qd2 [rad/s],tau1 [N*m],tau2 [N*m]\n";

// Rows of the rigid arm at `times` [s], every other cell the same.
std::string Rows(const std::vector<double>& times) {
  std::ostringstream o;
  o.precision(17);
  for (const double t : times) o << t << ",0.1,-0.2,0.3,-0.4,1.5,-2.5\n";
  return o.str();
}

std::string Times(int count, double period) {
  std::vector<double> t;
  for (int k = 0; k < count; ++k) t.push_back(k * period);
  return Rows(t);
}

bool Exists(const std::string& path) { return std::ifstream(path).good(); }

// The log's events on `channel`, decoded; `signed_log`: each ends in its trailer.
template <typename T>
std::vector<T> Events(const std::string& path, const char* channel, bool signed_log = false) {
  lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << path;
  std::vector<T> out;
  for (const lcm::LogEvent* e = log.readNextEvent(); e != nullptr; e = log.readNextEvent()) {
    if (e->channel != messages::channels::Name("", channel)) continue;
    T msg{};
    const auto size = static_cast<std::uint32_t>(e->datalen);
    const messages::Rejection r =
        signed_log ? messages::DecodeRecorded(e->data, size, &msg) : messages::Decode(e->data, size, &msg);
    EXPECT_EQ(r, messages::Rejection::kNone) << e->eventnum;
    out.push_back(msg);
  }
  return out;
}

class CsvImport : public ::testing::Test {
 protected:
  // Imports `text` (written as NAME.csv) into NAME.lcm.
  ImportSummary Import(const std::string& text, const ImportOptions& options = {}, const model::Arm& arm = Rigid(),
                       messages::Signer* signer = nullptr) {
    csv_ = WriteTempFile(text, Name() + ".csv");
    log_ = ::testing::TempDir() + Name() + ".lcm";
    std::remove(log_.c_str());
    return ImportCsv(csv_, arm, options, LogOutput{log_, "", signer, ""});
  }
  // The message of the ImportError that importing `text` throws.
  std::string Refusal(const std::string& text, const ImportOptions& options = {}) {
    try {
      Import(text, options);
    } catch (const ImportError& e) {
      EXPECT_FALSE(Exists(log_)) << "a refused recording wrote " << log_;
      return e.what();
    }
    ADD_FAILURE() << "imported";
    return "";
  }
  static std::string Name() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    return std::string("cdi-recording-") + info->name();
  }
  std::string csv_, log_;
};

TEST_F(CsvImport, ARegularRecordingBecomesOneStateARowAtItsRate) {
  const ImportSummary s = Import("# a recording\n" + std::string(kHeader) + Times(50, 2e-3));
  EXPECT_EQ(s.rows, 50);
  EXPECT_EQ(s.rate, 500.0);  // exactly: the whole number of Hz
  EXPECT_FALSE(s.rate_given);
  EXPECT_NEAR(s.duration, 49 * 2e-3, 1e-15);
  EXPECT_EQ(s.gaps, 0);
  EXPECT_EQ(s.bursts, 0);
  EXPECT_FALSE(s.has_force);
  EXPECT_FALSE(GapsMatter(s));
  const auto states = Events<cdi::arm_state_t>(log_, messages::channels::kArmState);
  ASSERT_EQ(states.size(), 50u);
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_EQ(states[k].step, static_cast<std::int64_t>(k));
    EXPECT_EQ(states[k].control_period, 1.0 / 500.0);
    EXPECT_EQ(int{states[k].arm_kind}, int{cdi::arm_state_t::RIGID});
    EXPECT_EQ(int{states[k].plant_mode},
              k + 1 < states.size() ? int{cdi::arm_state_t::PLANT_RUNNING} : int{cdi::arm_state_t::PLANT_DONE});
  }
  EXPECT_EQ(states[3].q, (std::vector<double>{0.1, -0.2}));
  EXPECT_EQ(states[3].qd, (std::vector<double>{0.3, -0.4}));
  EXPECT_EQ(states[3].tau_motor, (std::vector<double>{1.5, -2.5}));
  EXPECT_EQ(states[3].theta, states[3].q);  // a rigid arm: motor = link
  EXPECT_EQ(states[3].tau_elastic, states[3].tau_motor);
  EXPECT_TRUE(Events<cdi::ground_truth_t>(log_, messages::channels::kGroundTruth).empty());
}

TEST_F(CsvImport, AJitteredTimeColumnGivesItsNominalRate) {
  std::vector<double> t;
  for (int k = 0; k < 400; ++k) t.push_back(1.0 + k * 1e-3 + ((k * 7) % 5 - 2) * 4e-5);  // ±0.08 ms off the grid
  const ImportSummary s = Import(kHeader + Rows(t));
  EXPECT_NEAR(s.rate, 1000.0, 0.5);
  EXPECT_NEAR(s.median_interval, 1e-3, 5e-7);
  EXPECT_LT(s.interval_p1, 0.9e-3);  // the intervals vary by ±0.1 ms; the nominal period does not
  EXPECT_GT(s.interval_p99, 1.05e-3);
  EXPECT_EQ(s.gaps + s.bursts, 0);
  const auto states = Events<cdi::arm_state_t>(log_, messages::channels::kArmState);
  ASSERT_EQ(states.size(), 400u);
  EXPECT_EQ(states.front().sim_time, 0.0);  // times since the first row
  EXPECT_NEAR(states[10].sim_time, t[10] - t[0], 1e-12);
  EXPECT_EQ(states[10].control_period, 1.0 / s.rate);
}

TEST_F(CsvImport, AGapSkipsStepsAndABurstTakesTheNextStep) {
  // 1 kHz; rows 100..159 lost (60 ms); a row 0.1 ms after row 200's.
  std::vector<double> t;
  for (int k = 0; k < 300; ++k) {
    if (k < 100 || k >= 160) t.push_back(k * 1e-3);
    if (k == 200) t.push_back(k * 1e-3 + 1e-4);
  }
  ImportOptions options;
  options.rate = 1000.0;  // the burst's remaining 0.9 ms counts in the nominal interval: 1000.4 Hz
  const ImportSummary s = Import(kHeader + Rows(t), options);
  EXPECT_EQ(s.gaps, 1);
  EXPECT_EQ(s.bursts, 1);
  EXPECT_NEAR(s.longest_gap, 61e-3, 1e-12);
  EXPECT_EQ(s.longest_gap_row, 2 + 100);  // the header is line 1, time 0 line 2: the row at 160 ms
  EXPECT_NEAR(s.longest_gap_time, 0.160, 1e-12);
  EXPECT_NEAR(s.interval_max, 61e-3, 1e-4);
  EXPECT_TRUE(GapsMatter(s));  // longer than kLongGap
  const auto states = Events<cdi::arm_state_t>(log_, messages::channels::kArmState);
  ASSERT_EQ(states.size(), t.size());
  EXPECT_EQ(states[99].step, 99);
  EXPECT_EQ(states[100].step, 160);  // the lost cycles' steps are skipped
  EXPECT_EQ(states[140].step, 200);
  EXPECT_EQ(states[141].step, 201);    // the burst takes the next step, ahead of its time
  EXPECT_EQ(states[142].step, 202);    // the row at 201 ms: its own step was taken
  EXPECT_EQ(states.back().step, 300);  // one step ahead of its time from the burst on
}

TEST_F(CsvImport, AGivenRateIsTakenOrRefusedAgainstTheRecording) {
  ImportOptions options;
  options.rate = 1000.0;
  const ImportSummary s = Import(kHeader + Times(20, 1.1e-3), options);
  EXPECT_TRUE(s.rate_given);
  EXPECT_EQ(s.rate, 1000.0);
  EXPECT_EQ(Events<cdi::arm_state_t>(log_, messages::channels::kArmState).at(10).control_period, 1e-3);
  options.rate = 100.0;
  const std::string e = Refusal(kHeader + Times(20, 1.1e-3), options);
  EXPECT_NE(e.find("0.0011 s apart (median"), std::string::npos) << e;
  EXPECT_NE(e.find("--rate 100 Hz"), std::string::npos) << e;
}

TEST_F(CsvImport, ARepeatedAndABackwardsTimeAreDistinctErrorsNamingBothRows) {
  // Lines: 1 header, 2..4 the rows at 0, 1, 2 ms; line 5 the bad one.
  const std::string repeated = Refusal(kHeader + Rows({0.0, 1e-3, 2e-3, 2e-3, 3e-3}));
  EXPECT_NE(repeated.find(csv_ + ": row 5, column 't [s]': value '0.002'"), std::string::npos) << repeated;
  EXPECT_NE(repeated.find("(row 4, 0.002 s)"), std::string::npos) << repeated;
  EXPECT_NE(repeated.find("the same time twice"), std::string::npos) << repeated;
  const std::string backwards = Refusal(kHeader + Rows({0.0, 1e-3, 2e-3, 1.5e-3, 3e-3}));
  EXPECT_NE(backwards.find(csv_ + ": row 5, column 't [s]': value '0.0015'"), std::string::npos) << backwards;
  EXPECT_NE(backwards.find("(row 4, 0.002 s)"), std::string::npos) << backwards;
  EXPECT_NE(backwards.find("time goes backwards"), std::string::npos) << backwards;
  EXPECT_EQ(backwards.find("the same time twice"), std::string::npos) << backwards;
}

TEST_F(CsvImport, HeaderErrorsNameTheColumn) {
  const std::string unknown =
      Refusal("t [s],q1 [rad],q2 [rad],q3 [rad],qd1 [rad/s],qd2 [rad/s],tau1 [N*m],tau2 [N*m]\n0,0,0,0,0,0,0,0\n");
  EXPECT_NE(unknown.find("row 1, column 'q3 [rad]': value 'q3'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("rigid_2link has 2 joints"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("--ignore-column 'q3'"), std::string::npos) << unknown;
  const std::string unit = Refusal(test::ReplaceOnce(kHeader, "q2 [rad]", "q2 [grad]") + Times(3, 1e-3));
  EXPECT_NE(unit.find("row 1, column 'q2 [grad]': value 'grad': expected a unit of angle: one of deg, rad"),
            std::string::npos)
      << unit;
  const std::string missing = Refusal(test::ReplaceOnce(kHeader, ",qd2 [rad/s]", "") + "0,0,0,0,0,0\n");
  EXPECT_NE(missing.find("row 1, column 'qd2': value '<missing>'"), std::string::npos) << missing;
  const std::string twice = Refusal(test::ReplaceOnce(kHeader, "qd2 [rad/s]", "q1 [deg]") + Times(3, 1e-3));
  EXPECT_NE(twice.find("column 'q1 [deg]': value 'q1': expected each column once"), std::string::npos) << twice;
  const std::string separator = Refusal("t [s];q1 [rad]\n");
  EXPECT_NE(separator.find("row 1: value 'separator ';''"), std::string::npos) << separator;
}

TEST_F(CsvImport, ACellErrorNamesRowColumnAndValue) {
  const std::string hex = Refusal(kHeader + Times(3, 1e-3) + "0.003,0.1,-0.2,0x1A,-0.4,1.5,-2.5\n");
  EXPECT_NE(hex.find("row 5, column 'qd1 [rad/s]': value '0x1A': expected a finite number"), std::string::npos) << hex;
  const std::string cells = Refusal(kHeader + Times(3, 1e-3) + "0.003,0.1\n");
  EXPECT_NE(cells.find("row 5: value '2 cells': expected 7 cells as in the header"), std::string::npos) << cells;
}

TEST_F(CsvImport, AnExistingLogIsReplacedOnlyByAWholeImport) {
  const std::string good = kHeader + Times(5, 1e-3);
  Import(good);
  std::ifstream before(log_, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(before)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(bytes.empty());
  const std::string bad = WriteTempFile(good + "0.004,nan,0,0,0,0,0\n", Name() + "-bad.csv");
  EXPECT_THROW(ImportCsv(bad, Rigid(), {}, LogOutput{log_, "", nullptr, ""}), ImportError);
  std::ifstream after(log_, std::ios::binary);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(after)), std::istreambuf_iterator<char>()), bytes);
  EXPECT_THROW(ImportCsv(csv_, Rigid(), {}, LogOutput{csv_, "", nullptr, ""}),
               common::FileError);  // not over its input
}

TEST_F(CsvImport, UnitsAreTakenToSi) {
  const std::string header = "t [ms],q1 [deg],q2 [rad],qd1 [deg/s],qd2 [rad/s],tau1 [N.m],tau2 [Nm]\n";
  Import(header + "0,180,0,90,0,1,2\n2,180,0,90,0,1,2\n4,180,0,90,0,1,2\n");
  const auto states = Events<cdi::arm_state_t>(log_, messages::channels::kArmState);
  ASSERT_EQ(states.size(), 3u);
  EXPECT_NEAR(states[1].sim_time, 2e-3, 1e-15);
  EXPECT_EQ(states[1].control_period, 2e-3);
  EXPECT_NEAR(states[1].q[0], M_PI, 1e-15);
  EXPECT_NEAR(states[1].qd[0], M_PI / 2, 1e-15);
  EXPECT_EQ(states[1].tau_motor, (std::vector<double>{1.0, 2.0}));
}

TEST_F(CsvImport, MotorCurrentsBecomeLinkTorqueWithTheirScale) {
  const std::string text = test::ReplaceOnce(kHeader, "tau2 [N*m]", "i2 [mA]") + Times(4, 1e-3);
  const std::string refused = Refusal(text);
  EXPECT_NE(refused.find("column 'i2 [mA]': value 'a motor current': expected --torque-constant"), std::string::npos)
      << refused;
  ImportOptions options;
  options.torque_per_ampere = model::JointVector::Constant(2, 100.0 * 0.2);  // N = 100, KT = 0.2 N·m/A
  const ImportSummary s = Import(text, options);
  EXPECT_EQ(s.torque_from_current, std::vector<int>{2});
  const auto states = Events<cdi::arm_state_t>(log_, messages::channels::kArmState);
  ASSERT_EQ(states.size(), 4u);
  EXPECT_EQ(states[2].tau_motor[0], 1.5);                      // tau1 as recorded
  EXPECT_NEAR(states[2].tau_motor[1], 20.0 * -2.5e-3, 1e-15);  // −2.5 mA × 20 N·m/A
  options.torque_per_ampere = model::JointVector::Constant(3, 20.0);
  EXPECT_THROW(Import(text, options), std::invalid_argument);  // not this arm's joints
}

TEST_F(CsvImport, IgnoredColumnsAreListedAndMustBeInTheHeader) {
  const std::string text =
      "note,t [s],q1 [rad],q2 [rad],qd1 [rad/s],qd2 [rad/s],tau1 [N*m],tau2 [N*m]\n"
      "a,0,0,0,0,0,0,0\nb,0.001,0,0,0,0,0,0\n";
  const std::string refused = Refusal(text);
  EXPECT_NE(refused.find("row 1, column 'note': value 'note': expected a header cell 'name [unit]'"), std::string::npos)
      << refused;
  ImportOptions options;
  options.ignore_columns = {"note"};
  EXPECT_EQ(Import(text, options).ignored_columns, std::vector<std::string>{"note"});
  options.ignore_columns = {"note", "temp1"};
  const std::string absent = Refusal(text, options);
  EXPECT_NE(absent.find("row 1: value 'temp1': expected a column of the header for --ignore-column"), std::string::npos)
      << absent;
}

TEST_F(CsvImport, AMeasuredForceGivesTheGroundTruthTorque) {
  // Both links along x (q = 0): 1 N along y at the tip of link 2 (0.4 m on
  // it, 0.9 m from the base) is 0.9 N·m on joint 1 and 0.4 N·m on joint 2.
  const std::string header = std::string(kHeader).insert(std::string(kHeader).size() - 1, ",fx [N],fy [N]");
  const std::string text = header + "0,0,0,0,0,0,0,0,1\n0.001,0,0,0,0,0,0,0,0.3\n0.002,0,0,0,0,0,0,0,1\n";
  ImportOptions options;
  options.force.unknown = "has fx, fy: expected --force-link";
  const std::string unknown = Refusal(text, options);
  EXPECT_EQ(unknown, csv_ + ": has fx, fy: expected --force-link");
  options.force = ForceSite{1, Eigen::Vector3d(0.4, 0.0, 0.0), 0.5, ""};
  EXPECT_TRUE(Import(text, options).has_force);
  const auto truth = Events<cdi::ground_truth_t>(log_, messages::channels::kGroundTruth);
  ASSERT_EQ(truth.size(), 3u);
  EXPECT_TRUE(truth[0].in_contact);
  ASSERT_EQ(truth[0].num_forces, 1);
  EXPECT_EQ(truth[0].forces[0].link, 2);  // 1-based in the message
  EXPECT_NEAR(truth[0].forces[0].point_world[0], 0.9, 1e-12);
  EXPECT_NEAR(truth[0].tau_ext[0], 0.9, 1e-12);
  EXPECT_NEAR(truth[0].tau_ext[1], 0.4, 1e-12);
  EXPECT_FALSE(truth[1].in_contact);  // 0.3 N, below the 0.5 N threshold
  EXPECT_EQ(truth[1].tau_ext, (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(truth[2].step, 2);
  options.force.link = 2;  // a two-link arm has links 0 and 1
  EXPECT_THROW(Import(text, options), std::invalid_argument);
}

TEST_F(CsvImport, ASignedLogPassesTheLogCheckWithItsKey) {
  messages::KeyRing keys;
  keys.current.id = 3;
  for (std::size_t i = 0; i < keys.current.bytes.size(); ++i)
    keys.current.bytes[i] = static_cast<std::uint8_t>(7 * i + 1);
  messages::Signer signer(keys, "import", 42);
  Import(kHeader + Times(10, 1e-3), {}, Rigid(), &signer);
  EXPECT_EQ(signer.counter(), 10u);
  const messages::LogCheck check = messages::CheckLogFile(log_, true, keys);
  EXPECT_TRUE(check.ok) << check.problem;
  EXPECT_EQ(check.events, 10);
  EXPECT_EQ(Events<cdi::arm_state_t>(log_, messages::channels::kArmState, true).back().step, 9);
  messages::KeyRing other = keys;
  other.current.bytes[0] ^= 1;
  EXPECT_FALSE(messages::CheckLogFile(log_, true, other).ok);
}

TEST_F(CsvImport, FewerThanTwoRowsIsNothingToImport) {
  try {
    Import(kHeader + Times(1, 1e-3));
    ADD_FAILURE() << "imported";
  } catch (const NothingToImport& e) {
    EXPECT_NE(std::string(e.what()).find(": 1 row accepted after the header"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(Exists(log_));
  const std::string none = Refusal("# only a comment\n");
  EXPECT_NE(none.find("no header row"), std::string::npos) << none;
}

TEST_F(CsvImport, AFlexibleArmReadsItsMotorColumns) {
  const model::Arm arm = model::LoadArm(SourcePath("config/arms/flexible_2link.yaml"));
  const std::string header = std::string(kHeader).insert(std::string(kHeader).size() - 1,
                                                         ",theta1 [rad],theta2 [rad],thetad1 [rad/s],thetad2 [rad/s]");
  const std::string text = header + "0,0.1,0.2,0,0,1,2,0.15,0.2,0,0\n0.001,0.1,0.2,0,0,1,2,0.15,0.2,0,0\n";
  Import(text, {}, arm);
  const auto states = Events<cdi::arm_state_t>(log_, messages::channels::kArmState);
  ASSERT_EQ(states.size(), 2u);
  EXPECT_EQ(int{states[0].arm_kind}, int{cdi::arm_state_t::FLEXIBLE});
  EXPECT_EQ(states[0].theta, (std::vector<double>{0.15, 0.2}));
  EXPECT_NEAR(states[0].tau_elastic[0], arm.flexibility(0).stiffness * 0.05, 1e-9);  // K (θ − q)
  EXPECT_EQ(states[0].tau_elastic[1], 0.0);
  EXPECT_THROW(Import(kHeader + Times(3, 1e-3), {}, arm), ImportError);  // no motor columns
}

}  // namespace
}  // namespace cdi::recording
