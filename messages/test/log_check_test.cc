#include "cdi/messages/log_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "cdi/messages/translate.h"
#include "cdi/messages/wire.h"

namespace cdi::messages {

using model::JointVector;
namespace {

KeyRing TestKey(std::uint8_t fill) {
  KeyRing k;
  k.current.id = 1;
  k.current.bytes.fill(fill);
  return k;
}

/// A log of `events` commands signed by "reaction" under TestKey(key_fill)
/// in session `session`.
std::string WriteLog(const std::string& name, int events, std::uint8_t key_fill = 7, std::uint64_t session = 1000) {
  const std::string path = ::testing::TempDir() + name;
  lcm::LogFile log(path, "w");
  cdi::arm_command_t c;
  Signer signer(TestKey(key_fill), "reaction", session);
  for (int k = 0; k < events; ++k) {
    WriteCommand(k, 1e-3 * k, 0, (JointVector(2) << 0.1 * k, -0.2).finished(), &c);
    std::vector<std::uint8_t> bytes;
    EncodeSealed(c, &bytes);
    signer.Sign("ARM_COMMAND", bytes.data(), SealedSize(c));
    lcm::LogEvent e;
    e.timestamp = 1000 * k;
    e.channel = "ARM_COMMAND";
    e.datalen = static_cast<std::int32_t>(SealedSize(c));
    e.data = bytes.data();
    log.writeEvent(&e);
  }
  return path;
}

std::vector<char> Bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void Put(const std::string& path, const std::vector<char>& b) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(b.data(), static_cast<std::streamsize>(b.size()));
}

TEST(LogCheck, AWholeLogIsWhole) {
  const LogCheck c = CheckLogFile(WriteLog("whole.lcm", 20));
  EXPECT_TRUE(c.ok) << c.problem;
  EXPECT_EQ(c.events, 20);
  EXPECT_EQ(c.valid_bytes, c.file_bytes);
  EXPECT_EQ(c.last_timestamp.value_or(-1), 19000);
}

TEST(LogCheck, AnotherKeyIsNamedAsAWrongKeyNotAsTampering) {
  const LogCheck c = CheckLogFile(WriteLog("other_key.lcm", 20), true, TestKey(8));
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.events, 0);
  EXPECT_EQ(c.problem.rfind("wrong key: event 0", 0), 0u) << c.problem;
  EXPECT_EQ(c.problem.find("tampered"), std::string::npos) << c.problem;
}

TEST(LogCheck, TruncationAnywhereIsFoundWithWhereTheLogEnds) {
  const std::string path = WriteLog("cut.lcm", 20);
  const std::vector<char> whole = Bytes(path);
  const std::size_t event = whole.size() / 20;  // all events have one size here
  // Cut inside every part of the last event: its header, channel, data, trailer.
  for (std::size_t cut = whole.size() - event + 1; cut < whole.size(); ++cut) {
    Put(path, std::vector<char>(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(cut)));
    const LogCheck c = CheckLogFile(path);
    ASSERT_FALSE(c.ok) << cut;
    EXPECT_EQ(c.events, 19) << cut;
    EXPECT_EQ(c.valid_bytes, static_cast<std::int64_t>(whole.size() - event)) << cut;
    EXPECT_NE(c.problem.find("truncated"), std::string::npos) << c.problem;
  }
}

TEST(LogCheck, CorruptionIsFound) {
  const std::string path = WriteLog("corrupt.lcm", 20);
  const std::vector<char> whole = Bytes(path);
  const std::size_t event = whole.size() / 20;
  std::vector<char> b = whole;
  b[5 * event + event - 10] ^= 0x10;  // in the data of event 5
  Put(path, b);
  LogCheck c = CheckLogFile(path);
  EXPECT_TRUE(c.ok) << "without the key only the structure is checked: " << c.problem;
  c = CheckLogFile(path, true, TestKey(7));
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.events, 5);
  EXPECT_NE(c.problem.find("bad MAC"), std::string::npos) << c.problem;
  EXPECT_NE(c.problem.find("at byte " + std::to_string(5 * event)), std::string::npos) << c.problem;
  b = whole;
  b[7 * event] ^= 0x01;  // the sync word of event 7
  Put(path, b);
  c = CheckLogFile(path, true, TestKey(7));
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.events, 7);
  EXPECT_NE(c.problem.find("sync"), std::string::npos) << c.problem;
}

TEST(LogCheck, HeaderCorruptionIsFound) {
  const std::string path = WriteLog("header.lcm", 20);
  const std::vector<char> whole = Bytes(path);
  const std::size_t event = whole.size() / 20;
  auto check = [&](std::size_t at, char flip, const char* expected) {
    std::vector<char> b = whole;
    b[at] = static_cast<char>(b[at] ^ flip);
    Put(path, b);
    const LogCheck c = CheckLogFile(path);
    EXPECT_FALSE(c.ok) << at;
    EXPECT_NE(c.problem.find(expected), std::string::npos) << c.problem;
  };
  // Header: sync 4, event number 8, timestamp 8, channel length 4, data length 4.
  check(6 * event + 4 + 7, 0x04, "event number");       // its lowest byte
  check(6 * event + 12 + 1, 0x40, "goes back");         // a high timestamp byte: the next goes back
  check(6 * event + 28 + 2, 0x20, "not one of cdi's");  // ARM_COMMAND -> ARm_COMMAND
}

TEST(LogCheck, EveryFlippedByteOfEveryEventFailsWithItsOffset) {
  const std::string path = WriteLog("flip.lcm", 6);
  const std::vector<char> whole = Bytes(path);
  const std::size_t event = whole.size() / 6;
  ASSERT_TRUE(CheckLogFile(path, true, TestKey(7)).ok);
  // Every byte of event 3 after its header's lengths (channel, data, trailer).
  for (std::size_t i = 3 * event + 28; i < 4 * event; ++i) {
    std::vector<char> b = whole;
    b[i] = static_cast<char>(b[i] ^ 0x01);
    Put(path, b);
    const LogCheck c = CheckLogFile(path, true, TestKey(7));
    ASSERT_FALSE(c.ok) << i;
    EXPECT_EQ(c.events, 3) << i;
    EXPECT_NE(c.problem.find("byte " + std::to_string(3 * event)), std::string::npos) << c.problem;
  }
}

TEST(LogCheck, AnEventSplicedInFromAnotherRunOrCopiedFails) {
  const std::string path = WriteLog("splice.lcm", 10);
  const std::vector<char> whole = Bytes(path);
  const std::size_t event = whole.size() / 10;
  // Event 4 replaced by event 4 of a run under another key (same layout).
  const std::vector<char> other = Bytes(WriteLog("other.lcm", 10, 9));
  std::vector<char> b = whole;
  std::copy(other.begin() + 4 * event + 28, other.begin() + 5 * event, b.begin() + 4 * event + 28);
  Put(path, b);
  LogCheck c = CheckLogFile(path, true, TestKey(7));
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.events, 4);
  EXPECT_NE(c.problem.find("bad MAC"), std::string::npos) << c.problem;
  EXPECT_NE(c.problem.find("byte " + std::to_string(4 * event)), std::string::npos) << c.problem;
  // Event 6's datagram in the place of event 7 (a replayed copy, same key).
  b = whole;
  std::copy(whole.begin() + 6 * event + 28, whole.begin() + 7 * event, b.begin() + 7 * event + 28);
  Put(path, b);
  c = CheckLogFile(path, true, TestKey(7));
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.events, 7);
  EXPECT_NE(c.problem.find("replay"), std::string::npos) << c.problem;
}

TEST(LogCheck, AnOlderSessionAfterANewerOneFails) {
  // A sender that restarts signs in a newer session; its log goes on whole.
  // A datagram of the earlier session after the newer one has been seen is
  // refused as a replay, as a live receiver refuses it.
  const std::vector<char> first = Bytes(WriteLog("session1.lcm", 10, 7, 1000));
  const std::vector<char> second = Bytes(WriteLog("session2.lcm", 10, 7, 2000));
  const std::size_t event = first.size() / 10;
  std::vector<char> b(first.begin(), first.begin() + 5 * event);  // events 0 .. 4 of session 1000
  b.insert(b.end(), second.begin() + 5 * event, second.end());    // events 5 .. 9 of session 2000
  const std::string path = ::testing::TempDir() + "sessions.lcm";
  Put(path, b);
  LogCheck c = CheckLogFile(path, true, TestKey(7));
  EXPECT_TRUE(c.ok) << c.problem;
  // Event 7 of session 1000 in the place of event 7: a counter that
  // session's stream has not had, but of an incarnation the sender left.
  std::copy(first.begin() + 7 * event + 28, first.begin() + 8 * event, b.begin() + 7 * event + 28);
  Put(path, b);
  c = CheckLogFile(path, true, TestKey(7));
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.events, 7);
  EXPECT_NE(c.problem.find("replay"), std::string::npos) << c.problem;
  EXPECT_NE(c.problem.find("byte " + std::to_string(7 * event)), std::string::npos) << c.problem;
}

TEST(LogCheck, TheDuplicateCheckKeepsAWindowPerStream) {
  // The keyed check keeps, per (sender, channel, session), the highest
  // counter and the kReplayWindow below it, as a live receiver does: a
  // reorder within the window is accepted, a copy within it refused, and a
  // counter kReplayWindow or more below the highest refused as too old.
  const int n = kReplayWindow + 100;
  const std::string path = WriteLog("window.lcm", n);
  const std::vector<char> whole = Bytes(path);
  const std::size_t event = whole.size() / static_cast<std::size_t>(n);
  auto swap = [&](std::vector<char>* b, std::size_t i, std::size_t j) {
    std::swap_ranges(b->begin() + static_cast<std::ptrdiff_t>(i * event + 28),
                     b->begin() + static_cast<std::ptrdiff_t>((i + 1) * event),
                     b->begin() + static_cast<std::ptrdiff_t>(j * event + 28));
  };
  ASSERT_TRUE(CheckLogFile(path, true, TestKey(7)).ok);
  // Events 10 and 10 + kReplayWindow - 1 swapped: the earlier counter comes
  // back just inside the window.
  std::vector<char> b = whole;
  swap(&b, 10, 10 + kReplayWindow - 1);
  Put(path, b);
  LogCheck c = CheckLogFile(path, true, TestKey(7));
  EXPECT_TRUE(c.ok) << c.problem;
  // Events 10 and 10 + kReplayWindow swapped: just outside it.
  b = whole;
  swap(&b, 10, 10 + kReplayWindow);
  Put(path, b);
  c = CheckLogFile(path, true, TestKey(7));
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.events, 10 + kReplayWindow);
  EXPECT_NE(c.problem.find("replay"), std::string::npos) << c.problem;
  // A copy of event 500 in the place of event 600 (inside the window).
  b = whole;
  std::copy(whole.begin() + static_cast<std::ptrdiff_t>(500 * event + 28),
            whole.begin() + static_cast<std::ptrdiff_t>(501 * event),
            b.begin() + static_cast<std::ptrdiff_t>(600 * event + 28));
  Put(path, b);
  c = CheckLogFile(path, true, TestKey(7));
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.events, 600);
  EXPECT_NE(c.problem.find("replay"), std::string::npos) << c.problem;
}

}  // namespace
}  // namespace cdi::messages
