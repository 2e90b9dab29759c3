// The authenticated bus (auth.h): keys, tags, the replay window, sessions
// and the permission table.
#include "cdi/messages/auth.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cdi/common/config.h"
#include "cdi/messages/wire.h"

namespace cdi::messages {

using common::ConfigError;
namespace {

KeyRing Key(std::uint32_t id, std::uint8_t first) {
  KeyRing k;
  k.current.id = id;
  for (std::size_t i = 0; i < kKeyBytes; ++i) k.current.bytes[i] = static_cast<std::uint8_t>(first + i);
  return k;
}

std::vector<std::uint8_t> Datagram(std::vector<std::uint8_t> payload) {
  payload.resize(payload.size() + kTrailerBytes);
  return payload;
}

std::string Hex(const std::uint8_t* p, std::size_t n) {
  static const char d[] = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += d[p[i] >> 4];
    s += d[p[i] & 15];
  }
  return s;
}

TEST(Auth, TheTagIsKeyedBlake2bAsPythonsHashlibComputesIt) {
  // The same vector is in test/integration/test_auth.py (hashlib.blake2b):
  // key 00 01 .. 1f (id 1), sender "plant", session 0x0123456789abcdef,
  // counter 1, payload 01 02 03 on ARM_STATE.
  Signer s(Key(1, 0), "plant", 0x0123456789abcdefULL);
  std::vector<std::uint8_t> d = Datagram({1, 2, 3});
  s.Sign("ARM_STATE", d.data(), d.size());
  EXPECT_EQ(Hex(d.data() + 3, 40),
            "43444901"                          // magic "CDI", version 1
            "00000001"                          // key id
            "706c616e740000000000000000000000"  // "plant"
            "0123456789abcdef"                  // session
            "0000000000000001");                // counter
  EXPECT_EQ(Hex(d.data() + 43, 32), "5440ffe9012ae49dcbb48f3df2f04f8cb342c62d24efb8af4ae279fbc341075c");
}

TEST(Auth, RunKeysAreDerivedAsPythonDerivesThemAndSeparateRuns) {
  // test_security.py derives the same with hashlib.blake2b.
  const KeyRing run = DeriveRunKeys(Key(7, 0), "run-1");
  EXPECT_EQ(run.current.id, 7U);
  EXPECT_EQ(Hex(run.current.bytes.data(), kKeyBytes),
            "2360aa9245631ba4603b04e262b6e1a189aefd18cd342893f39678cb38c2d440");
  // A datagram of run 1 does not authenticate in run 2 under the same installed key.
  Signer s(run, "plant", 5);
  std::vector<std::uint8_t> d = Datagram({1, 2});
  s.Sign("ARM_STATE", d.data(), d.size());
  Verifier other(DeriveRunKeys(Key(7, 0), "run-2"), Permissions::Defaults(), "", false);
  Verifier same(run, Permissions::Defaults(), "", false);
  std::size_t payload = 0;
  EXPECT_EQ(other.Check("ARM_STATE", d.data(), d.size(), &payload, 0.0), AuthResult::kBadMac);
  EXPECT_EQ(same.Check("ARM_STATE", d.data(), d.size(), &payload, 0.0), AuthResult::kAccepted);
  EXPECT_THROW(DeriveRunKeys(Key(7, 0), ""), std::invalid_argument);
}

TEST(Auth, AcceptsOnceAndRefusesEachForgeryByCause) {
  const KeyRing key = Key(1, 0);
  Verifier v(key, Permissions::Defaults(), "p/", false);
  Signer plant(key, "plant", 100);
  std::vector<std::uint8_t> d = Datagram({9, 8, 7, 6});
  plant.Sign("p/ARM_STATE", d.data(), d.size());
  std::size_t payload = 0;
  EXPECT_EQ(v.Check("p/ARM_STATE", d.data(), d.size(), &payload, 0.0), AuthResult::kAccepted);
  EXPECT_EQ(payload, 4U);
  EXPECT_EQ(v.Check("p/ARM_STATE", d.data(), d.size(), &payload, 0.0),
            AuthResult::kReplay);  // byte-identical
  EXPECT_EQ(v.Check("p/ARM_COMMAND", d.data(), d.size(), &payload, 0.0),
            AuthResult::kBadMac);                                                        // relabelled
  EXPECT_EQ(v.Check("p/ARM_STATE", d.data(), 4, &payload, 0.0), AuthResult::kUnsigned);  // bare LCM
  for (std::size_t i = 0; i < d.size(); ++i) {                                           // every byte flipped
    std::vector<std::uint8_t> f = d;
    f[i] ^= 0x20;
    const AuthResult r = v.Check("p/ARM_STATE", f.data(), f.size(), &payload, 0.0);
    EXPECT_TRUE(r == AuthResult::kBadMac || r == AuthResult::kUnsigned) << i << " " << AuthResultName(r);
  }
  // Another deployment's key, same key id: a bad MAC.
  Signer stranger(Key(1, 50), "reaction", 100);
  std::vector<std::uint8_t> c = Datagram({1});
  stranger.Sign("p/ARM_COMMAND", c.data(), c.size());
  EXPECT_EQ(v.Check("p/ARM_COMMAND", c.data(), c.size(), &payload, 0.0), AuthResult::kBadMac);
  // The right key, but a sender that is not in the table, or a channel it may not publish.
  Signer nobody(key, "mallory", 100);
  nobody.Sign("p/ARM_COMMAND", c.data(), c.size());
  EXPECT_EQ(v.Check("p/ARM_COMMAND", c.data(), c.size(), &payload, 0.0), AuthResult::kUnknownSender);
  Signer observer(key, "observer", 100);
  observer.Sign("p/ARM_COMMAND", c.data(), c.size());
  EXPECT_EQ(v.Check("p/ARM_COMMAND", c.data(), c.size(), &payload, 0.0), AuthResult::kNotPermitted);
  observer.Sign("p/OPERATOR", c.data(), c.size());
  EXPECT_EQ(v.Check("p/OPERATOR", c.data(), c.size(), &payload, 0.0), AuthResult::kNotPermitted);
  observer.Sign("p/OBSERVER_STATUS_gm", c.data(), c.size());
  EXPECT_EQ(v.Check("p/OBSERVER_STATUS_gm", c.data(), c.size(), &payload, 0.0), AuthResult::kAccepted);
  const AuthCounts& n = v.counts();
  EXPECT_EQ(n.replay, 1);
  EXPECT_EQ(n.unsigned_datagrams + n.bad_mac, 3 + static_cast<std::int64_t>(d.size()));
  EXPECT_EQ(n.unknown_sender, 1);
  EXPECT_EQ(n.not_permitted, 2);
}

TEST(Auth, TheWindowTakesReorderedDatagramsOnceAndRefusesOlderOnes) {
  const KeyRing key = Key(1, 0);
  Verifier v(key, Permissions::Defaults(), "", false);
  Signer plant(key, "plant", 100);
  std::vector<std::vector<std::uint8_t>> sent;
  for (int i = 0; i < kReplayWindow + 200; ++i) {
    sent.push_back(Datagram({static_cast<std::uint8_t>(i)}));
    plant.Sign("ARM_STATE", sent.back().data(), sent.back().size());
  }
  std::size_t payload = 0;
  auto check = [&](std::size_t i) { return v.Check("ARM_STATE", sent[i].data(), sent[i].size(), &payload, 0.0); };
  EXPECT_EQ(check(5), AuthResult::kAccepted);
  EXPECT_EQ(check(3), AuthResult::kAccepted);  // reordered
  EXPECT_EQ(check(4), AuthResult::kAccepted);
  EXPECT_EQ(check(3), AuthResult::kReplay);
  EXPECT_EQ(check(5), AuthResult::kReplay);
  EXPECT_EQ(check(70), AuthResult::kAccepted);  // across a word of the bitmap
  EXPECT_EQ(check(6), AuthResult::kAccepted);
  EXPECT_EQ(check(6), AuthResult::kReplay);
  EXPECT_EQ(check(4), AuthResult::kReplay);
  EXPECT_EQ(check(static_cast<std::size_t>(kReplayWindow) + 100), AuthResult::kAccepted);
  EXPECT_EQ(check(99), AuthResult::kReplay);     // older than the window, never seen: refused
  EXPECT_EQ(check(150), AuthResult::kAccepted);  // inside it, never seen
  EXPECT_EQ(check(150), AuthResult::kReplay);
  EXPECT_EQ(check(70), AuthResult::kReplay);
}

TEST(Auth, ARestartedSendersNewSessionIsTakenAndItsOldOneRefused) {
  const KeyRing key = Key(1, 0);
  Verifier v(key, Permissions::Defaults(), "", false);
  Signer first(key, "observer", 1000), second(key, "observer", 2000);
  std::vector<std::uint8_t> a = Datagram({1}), b = Datagram({2}), c = Datagram({3});
  first.Sign("HEALTH", a.data(), a.size());
  first.Sign("HEALTH", c.data(), c.size());   // captured, replayed after the restart
  second.Sign("HEALTH", b.data(), b.size());  // counter 1 again, new session
  std::size_t payload = 0;
  EXPECT_EQ(v.Check("HEALTH", a.data(), a.size(), &payload, 0.0), AuthResult::kAccepted);
  EXPECT_EQ(v.Check("HEALTH", b.data(), b.size(), &payload, 0.0), AuthResult::kAccepted);
  EXPECT_EQ(v.Check("HEALTH", c.data(), c.size(), &payload, 0.0), AuthResult::kReplay);
  const std::uint64_t earlier = NewSessionId(), later = NewSessionId();
  EXPECT_GE(later >> 12, earlier >> 12);  // grows with the start time
}

TEST(Auth, ThePreviousKeyIsAcceptedDuringRotation) {
  KeyRing ring = Key(2, 100);
  ring.previous = Key(1, 0).current;
  Verifier v(ring, Permissions::Defaults(), "", false);
  Signer old_key(Key(1, 0), "plant", 10), new_key(ring, "reaction", 10), unknown(Key(3, 0), "plant", 11);
  std::vector<std::uint8_t> a = Datagram({1}), b = Datagram({2}), c = Datagram({3});
  old_key.Sign("ARM_STATE", a.data(), a.size());
  new_key.Sign("ARM_COMMAND", b.data(), b.size());
  unknown.Sign("ARM_STATE", c.data(), c.size());
  std::size_t payload = 0;
  EXPECT_EQ(v.Check("ARM_STATE", a.data(), a.size(), &payload, 0.0), AuthResult::kAccepted);
  EXPECT_EQ(v.Check("ARM_COMMAND", b.data(), b.size(), &payload, 0.0), AuthResult::kAccepted);
  EXPECT_EQ(v.Check("ARM_STATE", c.data(), c.size(), &payload, 0.0), AuthResult::kBadMac);
}

TEST(Auth, InsecureModeLetsUnsignedDatagramsThroughAndCountsThem) {
  Verifier v(std::nullopt, Permissions::Defaults(), "", true);
  std::vector<std::uint8_t> bare = {1, 2, 3};
  std::size_t payload = 0;
  EXPECT_EQ(v.Check("ARM_COMMAND", bare.data(), bare.size(), &payload, 0.0), AuthResult::kAccepted);
  EXPECT_EQ(payload, 3U);
  EXPECT_EQ(v.counts().accepted_unsigned, 1);
  Verifier strict(Key(1, 0), Permissions::Defaults(), "", false);
  EXPECT_EQ(strict.Check("ARM_COMMAND", bare.data(), bare.size(), &payload, 0.0), AuthResult::kUnsigned);
}

TEST(Auth, ABurstOfRefusalsRaisesOneAlarmPerWindow) {
  Verifier v(Key(1, 0), Permissions::Defaults(), "", false);
  std::vector<std::uint8_t> bare = {1, 2, 3};
  std::size_t payload = 0;
  for (int i = 0; i < Verifier::kBurstRefusals - 1; ++i) v.Check("ARM_COMMAND", bare.data(), 3, &payload, 0.01 * i);
  EXPECT_EQ(v.alarms(), 0);
  for (int i = 0; i < 3 * Verifier::kBurstRefusals; ++i) v.Check("ARM_COMMAND", bare.data(), 3, &payload, 0.5);
  EXPECT_EQ(v.alarms(), 1);
  for (int i = 0; i < Verifier::kBurstRefusals; ++i) v.Check("ARM_COMMAND", bare.data(), 3, &payload, 2.0);
  EXPECT_EQ(v.alarms(), 2);
  // Sparse refusals never alarm.
  Verifier sparse(Key(1, 0), Permissions::Defaults(), "", false);
  for (int i = 0; i < 100; ++i) sparse.Check("ARM_COMMAND", bare.data(), 3, &payload, 0.1 * i);
  EXPECT_EQ(sparse.alarms(), 0);
}

// A private folder (0700, as mkdtemp makes it) under the sticky TempDir:
// a key file's directory must be writable by its owner alone.
const std::string& PrivateDir() {
  static const std::string dir = [] {
    std::string t = ::testing::TempDir() + "cdi-auth-test-XXXXXX";
    if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp " + t);
    return t + "/";
  }();
  return dir;
}

std::string TempFile(const std::string& name, const std::string& text, mode_t mode) {
  const std::string path = PrivateDir() + name;
  std::remove(path.c_str());
  std::ofstream(path) << text;
  chmod(path.c_str(), mode);
  return path;
}

// 32 distinct bytes from `first` on, in hex.
std::string KeyHex(std::uint8_t first) {
  const KeyRing k = Key(1, first);
  return Hex(k.current.bytes.data(), kKeyBytes);
}

std::string LoadError(const std::string& path) {
  try {
    LoadKeyFile(path);
  } catch (const std::runtime_error& e) {
    return std::string(e.what());
  }
  return std::string("no error");
}

TEST(Auth, KeyFilesAreReadOnlyWhenPrivateAndWellFormed) {
  const std::string hex = KeyHex(0xa0);
  const KeyRing k = LoadKeyFile(TempFile("k1", "# comment\n7 " + hex + "\n3 " + KeyHex(0x10) + "\n", 0600));
  EXPECT_EQ(k.current.id, 7U);
  EXPECT_EQ(k.current.bytes[0], 0xa0);
  ASSERT_TRUE(k.previous.has_value());
  EXPECT_EQ(k.previous->id, 3U);
  auto error = LoadError;
  EXPECT_NE(error(TempFile("k2", "1 " + hex + "\n", 0640)).find("mode 0640 lets group or others"), std::string::npos);
  EXPECT_NE(error(TempFile("k3", "1 " + hex + "\n", 0604)).find("chmod 600"), std::string::npos);
  EXPECT_NE(error(TempFile("k4", "1 abc\n", 0600)).find("line 1"), std::string::npos);
  EXPECT_NE(error(TempFile("k5", "x " + hex + "\n", 0600)).find("key id 'x'"), std::string::npos);
  EXPECT_NE(error(TempFile("k6", "", 0600)).find("0 keys"), std::string::npos);
  EXPECT_NE(error(PrivateDir() + "absent").find("No such file"), std::string::npos);
  // A fresh key: mode 0600, readable, never overwriting.
  const std::string fresh = PrivateDir() + "fresh.key";
  std::remove(fresh.c_str());
  WriteNewKeyFile(fresh, 5);
  struct stat st {};
  ASSERT_EQ(stat(fresh.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600U);
  EXPECT_EQ(LoadKeyFile(fresh).current.id, 5U);
  EXPECT_THROW(WriteNewKeyFile(fresh, 5), std::runtime_error);
}

// The key file's path is checked as OpenSSH checks a private key's
// (LoadKeyFile): each refusal names the path and the rule.
TEST(Auth, ARelativeKeyPathStartsAtTheWorkingDirectory) {
  const std::string dir = PrivateDir() + "relative";
  ::mkdir(dir.c_str(), 0700);
  const std::string key = dir + "/bus.key";
  std::remove(key.c_str());
  std::ofstream(key) << "1 " + KeyHex(0x40) + "\n";
  ::chmod(key.c_str(), 0600);
  char before[PATH_MAX];
  ASSERT_NE(::getcwd(before, sizeof(before)), nullptr);
  ASSERT_EQ(::chdir(dir.c_str()), 0);
  EXPECT_NO_THROW(LoadKeyFile("bus.key"));
  EXPECT_NO_THROW(LoadKeyFile("./bus.key"));
  EXPECT_NO_THROW(LoadKeyFile("../relative/bus.key"));
  ASSERT_EQ(::chdir(before), 0);
}

TEST(Auth, KeyFilesAreRefusedWhereAnotherUserCouldReplaceThem) {
  const std::string line = "1 " + KeyHex(0x40) + "\n";
  // A directory that group or others may write: the key's own, even sticky.
  const std::string open_dir = PrivateDir() + "open";
  ::mkdir(open_dir.c_str(), 0700);
  const std::string in_open = open_dir + "/bus.key";
  std::remove(in_open.c_str());
  std::ofstream(in_open) << line;
  ::chmod(in_open.c_str(), 0600);
  EXPECT_NO_THROW(LoadKeyFile(in_open));
  for (const mode_t mode : {0777, 0770, 01777}) {
    ::chmod(open_dir.c_str(), mode);
    const std::string e = LoadError(in_open);
    EXPECT_NE(e.find("key file " + in_open + ": directory " + open_dir), std::string::npos) << e;
    EXPECT_NE(e.find("group or others may write there"), std::string::npos) << e;
  }
  // Above the key's own directory a world-writable one is refused unless it is root's and sticky.
  const std::string nested = open_dir + "/private";
  ::mkdir(nested.c_str(), 0700);
  const std::string deep = TempFile("open/private/bus.key", line, 0600);
  ::chmod(open_dir.c_str(), 0777);
  EXPECT_NE(LoadError(deep).find("directory " + open_dir + " has mode 0777"), std::string::npos) << LoadError(deep);
  ::chmod(open_dir.c_str(), 01777);
  if (::geteuid() == 0) {
    EXPECT_NO_THROW(LoadKeyFile(deep));  // root's and sticky: as /tmp
  }
  // A symbolic link in a world-writable directory, to a key in a private one.
  const std::string target = TempFile("target.key", line, 0600);
  const std::string link = open_dir + "/link.key";
  std::remove(link.c_str());
  ASSERT_EQ(::symlink(target.c_str(), link.c_str()), 0);
  const std::string e = LoadError(link);
  EXPECT_NE(e.find("key file " + link + ": directory " + open_dir + " (which holds the symbolic link " + link),
            std::string::npos)
      << e;
  // A link in a private directory to a key in a world-writable one: the target's directory fails.
  const std::string back = PrivateDir() + "back.key";
  std::remove(back.c_str());
  ASSERT_EQ(::symlink(in_open.c_str(), back.c_str()), 0);
  EXPECT_NE(LoadError(back).find("(which holds the key file " + in_open + ")"), std::string::npos) << LoadError(back);
  ::chmod(open_dir.c_str(), 0700);
  EXPECT_NO_THROW(LoadKeyFile(back));
  // A key file of another user (root may hand it to one).
  if (::geteuid() == 0) {
    const std::string theirs = TempFile("theirs.key", line, 0600);
    ASSERT_EQ(::chown(theirs.c_str(), 4242, 4242), 0);
    EXPECT_NE(LoadError(theirs).find("belongs to uid 4242; expected a key file of the running user"), std::string::npos)
        << LoadError(theirs);
  }
}

TEST(Auth, KeysThatAreNotRandomAreRefused) {
  for (const std::string& hex : {std::string(64, '0'), std::string(64, 'a'), [] {
                                   std::string s;
                                   for (int i = 0; i < 32; ++i) s += "0102030405060708090a0b0c0d0e0f"[i % 30];
                                   return s + s;
                                 }()}) {
    const std::string e = LoadError(TempFile("weak.key", "1 " + hex + "\n", 0600));
    EXPECT_NE(e.find("line 1: a key of "), std::string::npos) << hex << ": " << e;
    EXPECT_NE(e.find("not a random key"), std::string::npos) << e;
  }
  // The previous key is checked too.
  const std::string e = LoadError(TempFile("weak.key", "2 " + KeyHex(3) + "\n1 " + std::string(64, '0') + "\n", 0600));
  EXPECT_NE(e.find("line 2: a key of 1 distinct byte values"), std::string::npos) << e;
  EXPECT_NO_THROW(LoadKeyFile(TempFile("ok.key", "1 " + KeyHex(200) + "\n", 0600)));
}

TEST(Auth, TheShippedPermissionTableIsTheBuiltInOneAndValidated) {
  const Permissions shipped = Permissions::Load(CDI_SOURCE_DIR "/config/security/permissions.yaml");
  const Permissions built_in = Permissions::Defaults();
  for (const char* sender : {"plant", "reaction", "observer", "launcher", "import", "mallory"}) {
    EXPECT_EQ(shipped.Known(sender), built_in.Known(sender)) << sender;
    for (const char* ch : {"ARM_STATE", "ARM_COMMAND", "GROUND_TRUTH", "OBSERVER_STATUS_x", "OBSERVER_STATUS",
                           "COLLISION_EVENT_y", "REACTION_STATUS", "HEALTH", "OPERATOR"}) {
      EXPECT_EQ(shipped.May(sender, ch), built_in.May(sender, ch)) << sender << " " << ch;
    }
  }
  EXPECT_TRUE(built_in.May("reaction", "ARM_COMMAND"));
  EXPECT_FALSE(built_in.May("plant", "ARM_COMMAND"));
  EXPECT_TRUE(built_in.May("launcher", "OPERATOR"));
  EXPECT_FALSE(built_in.May("reaction", "OPERATOR"));
  auto error = [](const std::string& text) {
    const std::string path = TempFile("perm.yaml", text, 0644);
    try {
      Permissions::Load(path);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("publishers:\n  - process: plant\n    channels: [ARM_STAT]\n").find("ARM_STAT"), std::string::npos);
  EXPECT_NE(error("publishers:\n  - process: plant\n    channels: [HEALTH]\n    chanels: [x]\n").find("chanels"),
            std::string::npos);
  EXPECT_NE(error("publishers:\n  - {process: a, channels: [HEALTH]}\n  - {process: a, channels: "
                  "[HEALTH]}\n")
                .find("each process listed once"),
            std::string::npos);
  EXPECT_NE(error("publishers:\n  - process: a_name_far_too_long_for_it\n    channels: [HEALTH]\n").find("1 to 16"),
            std::string::npos);
}

}  // namespace
}  // namespace cdi::messages
