// Validation at the edge: bad messages are rejected with the right reason
// and leave the output untouched.
#include "cdi/messages/translate.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <limits>

#include "cdi/health_t.hpp"

// largest_allocation.cc: the largest single operator new since the last reset.
std::size_t LargestAllocation();
void ResetLargestAllocation();

namespace cdi::messages {

using model::JointVector;
using model::kMaxJoints;
using model::MeasuredState;
namespace {

cdi::arm_command_t Command(std::int64_t step, std::vector<double> tau) {
  cdi::arm_command_t m;
  m.step = step;
  m.num_joints = static_cast<std::int32_t>(tau.size());
  m.tau = std::move(tau);
  return m;
}

TEST(ReadCommand, AcceptsOnlyTheExpectedStepSizeAndFiniteValues) {
  JointVector tau = JointVector::Constant(2, 7.0);
  EXPECT_EQ(ReadCommand(Command(5, {1.0, 2.0, 3.0}), 2, 5, &tau), Rejection::kSize);
  EXPECT_EQ(ReadCommand(Command(5, {1.0, std::numeric_limits<double>::quiet_NaN()}), 2, 5, &tau),
            Rejection::kNonFinite);
  EXPECT_EQ(ReadCommand(Command(5, {1.0, std::numeric_limits<double>::infinity()}), 2, 5, &tau), Rejection::kNonFinite);
  EXPECT_EQ(ReadCommand(Command(4, {1.0, 2.0}), 2, 5, &tau), Rejection::kSequence);
  EXPECT_EQ(tau, JointVector::Constant(2, 7.0));  // nothing applied
  EXPECT_EQ(ReadCommand(Command(5, {1.0, 2.0}), 2, 5, &tau), Rejection::kNone);
  EXPECT_EQ(tau[1], 2.0);
}

TEST(ReadCommand, GarbageBytesFailToDecode) {
  std::uint8_t junk[12 + kTrailerBytes] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  cdi::arm_command_t m;
  EXPECT_EQ(Decode(junk, 12, &m), Rejection::kDecode);                      // not a command
  EXPECT_EQ(DecodeRecorded(junk, sizeof(junk), &m), Rejection::kChecksum);  // no trailer
  // A state encoded is not a command (different fingerprint).
  MeasuredState x;
  x.q = x.qd = x.theta = x.thetad = x.tau_motor = x.tau_elastic = JointVector::Zero(2);
  cdi::arm_state_t s;
  WriteState(x, 1e-3, false, cdi::arm_state_t::PLANT_RUNNING, &s);
  std::vector<std::uint8_t> buf;
  EncodeSealed(s, &buf);
  EXPECT_EQ(Decode(buf.data(), static_cast<std::uint32_t>(SealedSize(s) - kTrailerBytes), &m), Rejection::kDecode);
}

TEST(Wire, DecodeTakesExactlyOneMessage) {
  cdi::arm_command_t c;
  WriteCommand(17, 0.017, 0, (JointVector(2) << 1.5, -2.25).finished(), &c);
  std::vector<std::uint8_t> bytes;
  EncodeSealed(c, &bytes);
  const auto n = static_cast<std::uint32_t>(SealedSize(c) - kTrailerBytes);
  cdi::arm_command_t out;
  ASSERT_EQ(Decode(bytes.data(), n, &out), Rejection::kNone);
  EXPECT_EQ(out.step, 17);
  // Cut short, or with a byte appended: never a command.
  EXPECT_NE(Decode(bytes.data(), n - 1, &out), Rejection::kNone);
  EXPECT_NE(Decode(bytes.data(), n + 1, &out), Rejection::kNone);
}

// Found by fuzz_lcm_decode: a HEALTH datagram (with its trailer) whose
// string length is 0 made LCM's generated decoder throw std::length_error.
TEST(Wire, MalformedStringLengthIsADecodeRejectionNotAnException) {
  const std::vector<std::uint8_t> bytes = {
      0x7f, 0xce, 0x5a, 0x15, 0xa8, 0xbb, 0x8e, 0x39, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x2b, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x20, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x43, 0x44, 0x49, 0x01, 0x00,
      0x00, 0x00, 0x01, 0x70, 0x6c, 0x61, 0x6e, 0x74, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x57,
      0x12, 0xa8, 0xdc, 0x20, 0xb3, 0xd1, 0x12, 0x5e, 0xc8, 0x92, 0x92, 0x24, 0x85, 0x06, 0x30, 0x30, 0x84, 0x73,
      0x1c, 0x09, 0xf9, 0x99, 0x68, 0x1d, 0x3e, 0xcf, 0x72, 0x1f, 0x76, 0x60, 0x0f};
  cdi::health_t h{};
  EXPECT_EQ(DecodeRecorded(bytes.data(), static_cast<std::uint32_t>(bytes.size()), &h), Rejection::kDecode);
}

template <typename T>
std::vector<std::uint8_t> Encoding(const T& m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  return bytes;
}

void PutInt32(std::int32_t value, std::size_t at, std::vector<std::uint8_t>* bytes) {
  const auto raw = static_cast<std::uint32_t>(value);
  for (std::size_t i = 0; i < 4; ++i) (*bytes)[at + i] = static_cast<std::uint8_t>(raw >> (24 - 8 * i));
}

// Found by fuzz_lcm_decode: a HEALTH encoding whose process length is
// INT32_MIN; LCM's decoder computes `length - 1` (a signed overflow) before
// it compares the length with the bytes left. Each string length is checked
// first: at least 1 (the NUL) and within the encoding.
TEST(Wire, AStringLengthOutsideOneToTheBytesLeftIsADecodeRejection) {
  cdi::health_t h{};
  h.process = "plant";
  h.fault_text = "state timeout";
  const std::vector<std::uint8_t> ok = Encoding(h);
  cdi::health_t out{};
  ASSERT_EQ(Decode(ok.data(), static_cast<std::uint32_t>(ok.size()), &out), Rejection::kNone);
  EXPECT_EQ(out.process, "plant");
  EXPECT_EQ(out.fault_text, "state timeout");
  // The process length follows the fingerprint and utime; the fault text's
  // follows the process, state, 25 counters, insecure and fault_code.
  const std::size_t process_at = 8 + 8;
  const std::size_t fault_text_at = process_at + 4 + h.process.size() + 1 + 1 + 25 * 8 + 1 + 4;
  ASSERT_EQ(fault_text_at + 4 + h.fault_text.size() + 1, ok.size());
  for (const std::size_t at : {process_at, fault_text_at}) {
    for (const std::int32_t length :
         {std::numeric_limits<std::int32_t>::min(), -1, 0, static_cast<std::int32_t>(ok.size())}) {
      std::vector<std::uint8_t> bad = ok;
      PutInt32(length, at, &bad);
      cdi::health_t fresh{};
      EXPECT_EQ(Decode(bad.data(), static_cast<std::uint32_t>(bad.size()), &fresh), Rejection::kDecode)
          << "length " << length << " at byte " << at;
    }
  }
}

// Messages of every type with arrays, `n` joints (and `forces` forces).
cdi::arm_command_t CommandOf(int n) {
  cdi::arm_command_t m{};
  m.num_joints = n;
  m.tau.assign(static_cast<std::size_t>(n), 0.5);
  return m;
}
cdi::arm_state_t StateOf(int n) {
  cdi::arm_state_t m{};
  m.num_joints = n;
  for (auto* v : {&m.q, &m.qd, &m.theta, &m.thetad, &m.tau_motor, &m.tau_elastic}) {
    v->assign(static_cast<std::size_t>(n), 0.25);
  }
  return m;
}
cdi::collision_event_t EventOf(int n) {
  cdi::collision_event_t m{};
  m.num_joints = n;
  for (auto* v : {&m.residual, &m.band_lower, &m.band_upper, &m.first_exit_time}) {
    v->assign(static_cast<std::size_t>(n), 1.0);
  }
  return m;
}
cdi::ground_truth_t TruthOf(int n, int forces) {
  cdi::ground_truth_t m{};
  m.num_joints = n;
  for (auto* v : {&m.q, &m.qd, &m.theta, &m.thetad, &m.tau_motor, &m.tau_elastic, &m.tau_ext}) {
    v->assign(static_cast<std::size_t>(n), 0.125);
  }
  m.num_forces = forces;
  m.forces.resize(static_cast<std::size_t>(forces));
  return m;
}
cdi::observer_status_t StatusOf(int n) {
  cdi::observer_status_t m{};
  m.num_joints = n;
  for (auto* v : {&m.residual, &m.band_lower, &m.band_upper, &m.r0}) v->assign(static_cast<std::size_t>(n), 2.0);
  m.outside.assign(static_cast<std::size_t>(n), 1);
  return m;
}
cdi::reaction_status_t ReactionOf(int n) {
  cdi::reaction_status_t m{};
  m.num_joints = n;
  m.q_desired.assign(static_cast<std::size_t>(n), 0.5);
  m.qd_desired.assign(static_cast<std::size_t>(n), 0.0);
  return m;
}

// `huge` declares a count of 10⁵ (LCM's own encoding of it) and is cut to
// the size of `small`'s encoding: a datagram whose count it cannot hold.
template <typename T>
void ExpectCountBeyondTheDatagramRejected(const T& small, const T& huge, const char* what) {
  const std::vector<std::uint8_t> ok = Encoding(small);
  T out{};
  ASSERT_EQ(Decode(ok.data(), static_cast<std::uint32_t>(ok.size()), &out), Rejection::kNone) << what;
  std::vector<std::uint8_t> bad = Encoding(huge);
  bad.resize(ok.size());
  T fresh{};
  ResetLargestAllocation();
  EXPECT_EQ(Decode(bad.data(), static_cast<std::uint32_t>(bad.size()), &fresh), Rejection::kDecode) << what;
  EXPECT_LE(LargestAllocation(), bad.size()) << what << ": decoding allocated more than the datagram holds";
}

TEST(Wire, ACountTheDatagramCannotHoldIsRejectedBeforeAnyAllocation) {
  constexpr int kHuge = 100000;
  ExpectCountBeyondTheDatagramRejected(CommandOf(3), CommandOf(kHuge), "arm_command_t");
  ExpectCountBeyondTheDatagramRejected(StateOf(3), StateOf(kHuge), "arm_state_t");
  ExpectCountBeyondTheDatagramRejected(EventOf(3), EventOf(kHuge), "collision_event_t");
  ExpectCountBeyondTheDatagramRejected(TruthOf(3, 2), TruthOf(kHuge, 2), "ground_truth_t joints");
  ExpectCountBeyondTheDatagramRejected(TruthOf(3, 2), TruthOf(3, kHuge), "ground_truth_t forces");
  ExpectCountBeyondTheDatagramRejected(StatusOf(3), StatusOf(kHuge), "observer_status_t");
  ExpectCountBeyondTheDatagramRejected(ReactionOf(3), ReactionOf(kHuge), "reaction_status_t");
}

// A well-formed message (its arrays all there) for more joints than any arm has.
template <typename T>
void ExpectJointCountBounded(const T& at_most, const T& above, const char* what) {
  const std::vector<std::uint8_t> ok = Encoding(at_most);
  const std::vector<std::uint8_t> bad = Encoding(above);
  T out{};
  EXPECT_EQ(Decode(ok.data(), static_cast<std::uint32_t>(ok.size()), &out), Rejection::kNone) << what;
  EXPECT_EQ(out.num_joints, kMaxJoints) << what;
  T fresh{};
  EXPECT_EQ(Decode(bad.data(), static_cast<std::uint32_t>(bad.size()), &fresh), Rejection::kSize) << what;
}

TEST(Wire, AJointCountAboveTheMaximumIsASizeRejection) {
  constexpr int kMax = kMaxJoints;
  ExpectJointCountBounded(CommandOf(kMax), CommandOf(kMax + 1), "arm_command_t");
  ExpectJointCountBounded(StateOf(kMax), StateOf(kMax + 1), "arm_state_t");
  ExpectJointCountBounded(EventOf(kMax), EventOf(kMax + 1), "collision_event_t");
  ExpectJointCountBounded(TruthOf(kMax, 1), TruthOf(kMax + 1, 1), "ground_truth_t");
  ExpectJointCountBounded(StatusOf(kMax), StatusOf(kMax + 1), "observer_status_t");
  ExpectJointCountBounded(ReactionOf(kMax), ReactionOf(kMax + 1), "reaction_status_t");
  // A negative count (num_joints at byte 42 of an arm_state_t encoding).
  std::vector<std::uint8_t> bytes = Encoding(StateOf(2));
  for (std::size_t i = 42; i < 46; ++i) bytes[i] = 0xff;  // num_joints = -1
  cdi::arm_state_t s{};
  EXPECT_EQ(Decode(bytes.data(), static_cast<std::uint32_t>(bytes.size()), &s), Rejection::kDecode);
}

// Found by fuzz_lcm_decode: an ARM_STATE datagram with its trailer, as a log
// reader reads it, whose num_joints is 1649267441: LCM's decoder allocated
// its six arrays (13 GB) before finding the datagram 222 bytes long.
TEST(Wire, HugeJointCountFromTheFuzzerIsRejectedWithoutAllocating) {
  const std::vector<std::uint8_t> bytes = {
      0xd3, 0x81, 0x1e, 0x8e, 0x9c, 0x90, 0x92, 0xa8, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x0b, 0xb8, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x03, 0xc2, 0x2e, 0x00, 0x00, 0x20, 0x61, 0x00, 0x00, 0x3f, 0x68, 0x93, 0x74, 0xbc, 0x6a,
      0x7e, 0xfa, 0x3f, 0x50, 0x62, 0x4d, 0xd2, 0xf1, 0xa9, 0xfc, 0x00, 0x00, 0x00, 0x00, 0x00, 0x02, 0x3f, 0xd3, 0x33,
      0x33, 0x33, 0x33, 0x33, 0x34, 0x3f, 0xd3, 0x33, 0x33, 0x33, 0x33, 0x33, 0x34, 0x3f, 0xc9, 0x99, 0x99, 0x99, 0x99,
      0x99, 0x9a, 0x3f, 0xc9, 0x99, 0x99, 0x99, 0x99, 0x99, 0x9a, 0x3f, 0xc9, 0x99, 0x99, 0x99, 0x99, 0x99, 0x9a, 0x3f,
      0xc9, 0x99, 0x99, 0x99, 0x99, 0x99, 0x9a, 0x3f, 0xc9, 0x99, 0x99, 0x99, 0x99, 0x99, 0x9a, 0x3f, 0xc9, 0x99, 0x99,
      0x99, 0x99, 0x99, 0x9a, 0x3f, 0xc9, 0x99, 0x99, 0x99, 0x99, 0x99, 0x9a, 0x3f, 0xc9, 0x99, 0x99, 0x99, 0x99, 0x99,
      0x9a, 0x3f, 0xc9, 0x99, 0x99, 0x99, 0x99, 0x99, 0x9a, 0x3f, 0xc9, 0x99, 0x99, 0x99, 0x99, 0x99, 0x9a, 0x43, 0x44,
      0x49, 0x01, 0x00, 0x00, 0x00, 0x01, 0x70, 0x6c, 0x61, 0x6e, 0x74, 0x00, 0x00, 0xfc, 0xff, 0xff, 0xff, 0xff, 0xff,
      0xff, 0xff, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01,
      0x68, 0x8c, 0xf4, 0x31, 0xfb, 0xc4, 0xc2, 0xec, 0xec, 0x04, 0x39, 0xad, 0xf3, 0xe7, 0xbb, 0x06, 0xa7, 0x9a, 0x55,
      0x68, 0xc4, 0x63, 0x7b, 0x4c, 0xad, 0x7a, 0xd5, 0x8e, 0x6f, 0x6c, 0xbb, 0x8b};
  cdi::arm_state_t m{};
  ResetLargestAllocation();
  EXPECT_EQ(DecodeRecorded(bytes.data(), static_cast<std::uint32_t>(bytes.size()), &m), Rejection::kDecode);
  EXPECT_LE(LargestAllocation(), bytes.size());
  EXPECT_TRUE(m.q.empty());
}

TEST(ReadState, RejectsStaleAndBackwardsSteps) {
  MeasuredState x;
  x.step = 10;
  x.time = 0.01;
  x.q = x.qd = x.theta = x.thetad = x.tau_motor = x.tau_elastic = JointVector::Zero(2);
  cdi::arm_state_t m;
  WriteState(x, 1e-3, false, cdi::arm_state_t::PLANT_RUNNING, &m);
  MeasuredState out;
  out.step = -1;
  EXPECT_EQ(ReadState(m, 2, 10, &out), Rejection::kSequence);
  EXPECT_EQ(ReadState(m, 2, 11, &out), Rejection::kSequence);
  EXPECT_EQ(ReadState(m, 3, 9, &out), Rejection::kSize);
  EXPECT_EQ(out.step, -1);
  EXPECT_EQ(ReadState(m, 2, 9, &out), Rejection::kNone);
  EXPECT_EQ(out.step, 10);
  m.qd[0] = std::numeric_limits<double>::quiet_NaN();
  m.step = 12;
  EXPECT_EQ(ReadState(m, 2, 10, &out), Rejection::kNonFinite);
  EXPECT_EQ(out.step, 10);
}

TEST(CheckResentState, OnlyAValidCopyOfTheLastStepIsADuplicate) {
  MeasuredState x, scratch;
  x.step = 10;
  x.time = 0.01;
  x.q = x.qd = x.theta = x.thetad = x.tau_motor = x.tau_elastic = JointVector::Zero(2);
  cdi::arm_state_t m;
  WriteState(x, 1e-3, false, cdi::arm_state_t::PLANT_RUNNING, &m);
  EXPECT_EQ(CheckResentState(m, 2, 10, &scratch), Rejection::kDuplicate);
  EXPECT_EQ(CheckResentState(m, 2, 9, &scratch), Rejection::kNone);   // the next step: not a re-send
  EXPECT_EQ(CheckResentState(m, 2, -1, &scratch), Rejection::kNone);  // nothing handled yet
  EXPECT_EQ(CheckResentState(m, 3, 10, &scratch), Rejection::kSize);  // the step, but malformed
  m.q[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(CheckResentState(m, 2, 10, &scratch), Rejection::kNonFinite);
}

TEST(RejectCounts, CountsByReason) {
  RejectCounts c;
  c.Count(Rejection::kDecode);
  c.Count(Rejection::kSize);
  c.Count(Rejection::kSize);
  c.Count(Rejection::kNone);
  EXPECT_EQ(c.decode, 1);
  EXPECT_EQ(c.size, 2);
  EXPECT_EQ(c.total(), 3);
}

}  // namespace
}  // namespace cdi::messages
