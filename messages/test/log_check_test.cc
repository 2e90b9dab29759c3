#include "cdi/messages/log_check.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "cdi/messages/translate.h"
#include "cdi/messages/wire.h"

namespace cdi {
namespace {

KeyRing TestKey(std::uint8_t fill) {
  KeyRing k;
  k.current.id = 1;
  k.current.bytes.fill(fill);
  return k;
}

/// A log of `events` commands signed by "reaction" under TestKey(key_fill).
std::string WriteLog(const std::string& name, int events, std::uint8_t key_fill = 7) {
  const std::string path = ::testing::TempDir() + name;
  lcm::LogFile log(path, "w");
  cdi::arm_command_t c;
  Signer signer(TestKey(key_fill), "reaction", 1000);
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
  EXPECT_EQ(c.last_timestamp, 19000);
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

}  // namespace
}  // namespace cdi
