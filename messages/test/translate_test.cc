// Validation at the edge: bad messages are rejected with the right reason
// and leave the output untouched.
#include "cdi/messages/translate.h"

#include <gtest/gtest.h>

#include <limits>

#include "cdi/health_t.hpp"

namespace cdi {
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
  EXPECT_EQ(ReadCommand(Command(5, {1.0, std::numeric_limits<double>::infinity()}), 2, 5, &tau),
            Rejection::kNonFinite);
  EXPECT_EQ(ReadCommand(Command(4, {1.0, 2.0}), 2, 5, &tau), Rejection::kSequence);
  EXPECT_EQ(tau, JointVector::Constant(2, 7.0));  // nothing applied
  EXPECT_EQ(ReadCommand(Command(5, {1.0, 2.0}), 2, 5, &tau), Rejection::kNone);
  EXPECT_EQ(tau[1], 2.0);
}

TEST(ReadCommand, GarbageBytesFailToDecode) {
  std::uint8_t junk[12 + kTrailerBytes] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  cdi::arm_command_t m;
  EXPECT_EQ(Decode(junk, 12, &m), Rejection::kDecode);  // not a command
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
      0x7f, 0xce, 0x5a, 0x15, 0xa8, 0xbb, 0x8e, 0x39, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x2b, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x20, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x43, 0x44, 0x49, 0x01, 0x00,
      0x00, 0x00, 0x01, 0x70, 0x6c, 0x61, 0x6e, 0x74, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x57,
      0x12, 0xa8, 0xdc, 0x20, 0xb3, 0xd1, 0x12, 0x5e, 0xc8, 0x92, 0x92, 0x24,
      0x85, 0x06, 0x30, 0x30, 0x84, 0x73, 0x1c, 0x09, 0xf9, 0x99, 0x68, 0x1d,
      0x3e, 0xcf, 0x72, 0x1f, 0x76, 0x60, 0x0f};
  cdi::health_t h{};
  EXPECT_EQ(DecodeRecorded(bytes.data(), static_cast<std::uint32_t>(bytes.size()), &h), Rejection::kDecode);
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
}  // namespace cdi
