#include "cdi/messages/auth.h"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <climits>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "cdi/common/config.h"
#include "cdi/messages/channels.h"
#include "cdi/messages/wire.h"

namespace cdi::messages {

using common::ConfigNode;

namespace {

void PutBe(std::uint8_t* p, std::uint64_t v, int n) {
  for (int i = n - 1; i >= 0; --i) {
    p[i] = static_cast<std::uint8_t>(v);
    v >>= 8;
  }
}

std::uint64_t GetBe(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

void InitSodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium could not be initialised");
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

constexpr std::size_t kTagOffset = 40;

std::string Octal(mode_t m) {
  char b[8];
  std::snprintf(b, sizeof(b), "%04o", static_cast<unsigned>(m & 07777));
  return b;
}

/// Whether a file or directory of this owner may hold or lead to a key: the running user's or root's.
bool TrustedOwner(uid_t uid) { return uid == 0 || uid == ::geteuid(); }

/// The directory of an absolute path without "." or ".." ("/a/b" -> "/a", "/a" -> "/").
std::string ParentOf(const std::string& p) {
  const std::size_t slash = p.rfind('/');
  return slash == 0 || slash == std::string::npos ? "/" : p.substr(0, slash);
}

constexpr const char* kDirectoryRule =
    "expected every directory from the key's own up to / to belong to you or root and to be writable by "
    "its owner alone; above the key's own directory a root-owned sticky one (such as /tmp) is allowed";

/// The directory rule (KeyRing LoadKeyFile's doc): `dir` (resolved, absolute) holds the key file or a
/// symbolic link on the way to it; it and every directory above it are checked.
void CheckDirectories(const std::string& key_path, const std::string& dir, const std::string& holding_what) {
  std::string d = dir;
  for (bool holding = true;; holding = false) {
    struct stat st {};
    if (::stat(d.c_str(), &st) != 0) {
      throw std::runtime_error("key file " + key_path + ": directory " + d + ": " + std::strerror(errno));
    }
    const std::string which = holding ? "directory " + d + " (which holds " + holding_what + ")" : "directory " + d;
    if (!TrustedOwner(st.st_uid)) {
      throw std::runtime_error("key file " + key_path + ": " + which + " belongs to uid " + std::to_string(st.st_uid) +
                               ", who could replace the key; " + kDirectoryRule);
    }
    const bool root_sticky = st.st_uid == 0 && (st.st_mode & S_ISVTX) != 0;
    if ((st.st_mode & 022) != 0 && (holding || !root_sticky)) {
      throw std::runtime_error("key file " + key_path + ": " + which + " has mode " + Octal(st.st_mode) +
                               ": group or others may write there and replace the key; " + kDirectoryRule);
    }
    if (d == "/") return;
    d = ParentOf(d);
  }
}

/// `path` resolved component by component (absolute, no symbolic link, "." or ".."); every symbolic link
/// on the way must belong to the running user or root and lie in a directory that passes CheckDirectories.
std::string ResolveKeyPath(const std::string& path) {
  std::deque<std::string> todo;
  auto push_front = [&todo](const std::string& p) {
    std::deque<std::string> parts;
    std::size_t start = 0;
    while (start <= p.size()) {
      const std::size_t slash = p.find('/', start);
      const std::size_t end = slash == std::string::npos ? p.size() : slash;
      if (end > start) parts.push_back(p.substr(start, end - start));
      start = end + 1;
    }
    todo.insert(todo.begin(), parts.begin(), parts.end());
  };
  std::string cur = "/";
  push_front(path);
  if (path.empty() || path[0] != '/') {  // a relative path starts at the working directory
    char cwd[PATH_MAX];
    if (::getcwd(cwd, sizeof(cwd)) == nullptr) {
      throw std::runtime_error("key file " + path + ": the working directory: " + std::strerror(errno));
    }
    push_front(cwd);
  }
  int links = 0;
  while (!todo.empty()) {
    const std::string name = todo.front();
    todo.pop_front();
    if (name == ".") continue;
    if (name == "..") {
      cur = ParentOf(cur);
      continue;
    }
    const std::string next = (cur == "/" ? "" : cur) + "/" + name;
    struct stat st {};
    if (::lstat(next.c_str(), &st) != 0) {
      throw std::runtime_error("key file " + path + ": " + std::strerror(errno) +
                               " (expected the run's key file; cdi-run makes one per run)");
    }
    if (!S_ISLNK(st.st_mode)) {
      cur = next;
      continue;
    }
    if (++links > 40) throw std::runtime_error("key file " + path + ": more than 40 symbolic links on its path");
    if (!TrustedOwner(st.st_uid)) {
      throw std::runtime_error("key file " + path + ": the symbolic link " + next + " belongs to uid " +
                               std::to_string(st.st_uid) + "; expected a link of yours or root's");
    }
    CheckDirectories(path, cur, "the symbolic link " + next);
    std::string target(PATH_MAX, '\0');
    const ssize_t n = ::readlink(next.c_str(), target.data(), target.size());
    if (n < 0) throw std::runtime_error("key file " + path + ": " + next + ": " + std::strerror(errno));
    target.resize(static_cast<std::size_t>(n));
    if (!target.empty() && target[0] == '/') cur = "/";
    push_front(target);
  }
  return cur;
}

}  // namespace

KeyRing LoadKeyFile(const std::string& path) {
  const std::string real = ResolveKeyPath(path);
  struct stat st {};
  if (::stat(real.c_str(), &st) != 0) {
    throw std::runtime_error("key file " + path + ": " + std::strerror(errno) +
                             " (expected the run's key file; cdi-run makes one per run)");
  }
  if (!S_ISREG(st.st_mode)) throw std::runtime_error("key file " + path + ": not a regular file");
  if (!TrustedOwner(st.st_uid)) {
    throw std::runtime_error("key file " + path + ": belongs to uid " + std::to_string(st.st_uid) +
                             "; expected a key file of the running user (uid " + std::to_string(::geteuid()) +
                             ") or root");
  }
  if ((st.st_mode & 077) != 0) {
    throw std::runtime_error("key file " + path + ": mode " + Octal(st.st_mode) +
                             " lets group or others access it; expected 0600 or 0400 (chmod 600 " + path + ")");
  }
  CheckDirectories(path, ParentOf(real), "the key file " + real);
  std::ifstream f(real);
  if (!f) throw std::runtime_error("key file " + path + ": cannot be read");
  std::vector<BusKey> keys;
  std::string line;
  int number = 0;
  while (std::getline(f, line)) {
    ++number;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream in(line);
    std::string id_text, hex, extra;
    if (!(in >> id_text)) continue;
    auto fail = [&](const std::string& what) {
      throw std::runtime_error("key file " + path + ": line " + std::to_string(number) + ": " + what +
                               "; expected '<key id 0-4294967295> <64 hex digits>'");
    };
    if (!(in >> hex) || (in >> extra)) fail("not two fields");
    char* end = nullptr;
    errno = 0;
    const unsigned long long id = std::strtoull(id_text.c_str(), &end, 10);
    if (errno != 0 || *end != '\0' || id > 0xFFFFFFFFULL || id_text[0] == '-') fail("key id '" + id_text + "'");
    if (hex.size() != 2 * kKeyBytes) fail("a key of " + std::to_string(hex.size()) + " hex digits");
    BusKey k;
    k.id = static_cast<std::uint32_t>(id);
    for (std::size_t i = 0; i < kKeyBytes; ++i) {
      const int hi = HexDigit(hex[2 * i]), lo = HexDigit(hex[2 * i + 1]);
      if (hi < 0 || lo < 0) fail("a key that is not hexadecimal");
      k.bytes[i] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    std::array<bool, 256> seen{};
    std::size_t distinct = 0;
    for (const std::uint8_t b : k.bytes) {
      if (!seen[b]) ++distinct;
      seen[b] = true;
    }
    if (distinct < kMinDistinctKeyBytes) {
      throw std::runtime_error("key file " + path + ": line " + std::to_string(number) + ": a key of " +
                               std::to_string(distinct) + " distinct byte values in " + std::to_string(kKeyBytes) +
                               " (all zeros, one byte repeated, a pattern): not a random key; expected at least " +
                               std::to_string(kMinDistinctKeyBytes) + " (a fresh key: cdi-run makes one)");
    }
    keys.push_back(k);
  }
  if (keys.empty() || keys.size() > 2) {
    throw std::runtime_error("key file " + path + ": " + std::to_string(keys.size()) +
                             " keys; expected the current key, optionally followed by the previous one");
  }
  if (keys.size() == 2 && keys[0].id == keys[1].id) {
    throw std::runtime_error("key file " + path + ": the current and the previous key have the same id " +
                             std::to_string(keys[0].id) + "; expected different ids");
  }
  KeyRing ring;
  ring.current = keys[0];
  if (keys.size() == 2) ring.previous = keys[1];
  return ring;
}

KeyRing DeriveRunKeys(const KeyRing& keys, const std::string& run_id) {
  if (run_id.empty() || run_id.size() > 64) {
    throw std::invalid_argument("run id '" + run_id + "': expected 1 to 64 characters");
  }
  InitSodium();
  const std::string msg = "cdi run key " + run_id;
  auto derive = [&msg](const BusKey& k) {
    BusKey d;
    d.id = k.id;
    crypto_generichash(d.bytes.data(), d.bytes.size(), reinterpret_cast<const unsigned char*>(msg.data()), msg.size(),
                       k.bytes.data(), k.bytes.size());
    return d;
  };
  KeyRing out;
  out.current = derive(keys.current);
  if (keys.previous) out.previous = derive(*keys.previous);
  return out;
}

void WriteNewKeyFile(const std::string& path, std::uint32_t key_id) {
  InitSodium();
  std::array<std::uint8_t, kKeyBytes> key{};
  randombytes_buf(key.data(), key.size());
  std::string text = "# cdi bus key (docs/guides/security.md): <key id> <key, hex>\n" + std::to_string(key_id) + " ";
  static const char kHex[] = "0123456789abcdef";
  for (std::uint8_t b : key) {
    text += kHex[b >> 4];
    text += kHex[b & 15];
  }
  text += "\n";
  sodium_memzero(key.data(), key.size());
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) throw std::runtime_error("key file " + path + ": " + std::strerror(errno));
  const ssize_t n = write(fd, text.data(), text.size());
  const bool ok = n == static_cast<ssize_t>(text.size()) && fsync(fd) == 0;
  close(fd);
  if (!ok) throw std::runtime_error("key file " + path + ": write failed");
}

void ComputeTag(const BusKey& key, const std::string& channel, const std::uint8_t* data, std::size_t size,
                std::uint8_t tag[kTagBytes]) {
  crypto_generichash_state st;
  crypto_generichash_init(&st, key.bytes.data(), key.bytes.size(), kTagBytes);
  std::uint8_t len[4];
  PutBe(len, channel.size(), 4);
  crypto_generichash_update(&st, len, sizeof(len));
  crypto_generichash_update(&st, reinterpret_cast<const unsigned char*>(channel.data()), channel.size());
  crypto_generichash_update(&st, data, size);
  crypto_generichash_final(&st, tag, kTagBytes);
}

static_assert(sizeof(crypto_generichash_state) <= 384, "KeyedHash::state_ too small");

KeyedHash::KeyedHash(const BusKey& key) {
  InitSodium();
  auto* st = reinterpret_cast<crypto_generichash_state*>(state_);
  crypto_generichash_init(st, key.bytes.data(), key.bytes.size(), kTagBytes);
}

void KeyedHash::Tag(const std::string& channel, const std::uint8_t* data, std::size_t size,
                    std::uint8_t tag[kTagBytes]) const {
  crypto_generichash_state st;
  std::memcpy(&st, state_, sizeof(st));
  std::uint8_t len[4];
  PutBe(len, channel.size(), 4);
  crypto_generichash_update(&st, len, sizeof(len));
  crypto_generichash_update(&st, reinterpret_cast<const unsigned char*>(channel.data()), channel.size());
  crypto_generichash_update(&st, data, size);
  crypto_generichash_final(&st, tag, kTagBytes);
}

bool ParseTrailer(const std::uint8_t* data, std::size_t size, TrailerFields* f) {
  if (size < kTrailerBytes) return false;
  const std::uint8_t* t = data + size - kTrailerBytes;
  if (std::memcmp(t, kTrailerMagic, sizeof(kTrailerMagic)) != 0) return false;
  f->key_id = static_cast<std::uint32_t>(GetBe(t + 4, 4));
  std::memcpy(f->sender, t + 8, kSenderBytes);
  f->sender[kSenderBytes] = '\0';
  f->session = GetBe(t + 24, 8);
  f->counter = GetBe(t + 32, 8);
  return true;
}

std::uint64_t NewSessionId() {
  InitSodium();
  const auto us = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
  return (us << 12) | (randombytes_random() & 0xFFFU);
}

Signer::Signer(const KeyRing& keys, const std::string& sender, std::uint64_t session)
    : key_(keys.current), hash_(keys.current), session_(session) {
  if (sender.empty() || sender.size() > kSenderBytes) {
    throw std::invalid_argument("sender id '" + sender + "': expected 1 to " + std::to_string(kSenderBytes) +
                                " characters");
  }
  std::memcpy(sender_.data(), sender.data(), sender.size());
}

void Signer::Sign(const std::string& channel, std::uint8_t* bytes, std::size_t size) {
  std::uint8_t* t = bytes + size - kTrailerBytes;
  std::memcpy(t, kTrailerMagic, sizeof(kTrailerMagic));
  PutBe(t + 4, key_.id, 4);
  std::memcpy(t + 8, sender_.data(), kSenderBytes);
  PutBe(t + 24, session_, 8);
  PutBe(t + 32, ++counter_, 8);
  hash_.Tag(channel, bytes, size - kTagBytes, t + kTagOffset);
}

const char* AuthResultName(AuthResult r) {
  switch (r) {
    case AuthResult::kAccepted:
      return "accepted";
    case AuthResult::kUnsigned:
      return "unsigned";
    case AuthResult::kBadMac:
      return "bad MAC";
    case AuthResult::kReplay:
      return "replay";
    case AuthResult::kUnknownSender:
      return "unknown sender";
    case AuthResult::kNotPermitted:
      return "not permitted";
  }
  return "?";
}

void AuthCounts::Count(AuthResult r) {
  switch (r) {
    case AuthResult::kAccepted:
      return;
    case AuthResult::kUnsigned:
      ++unsigned_datagrams;
      return;
    case AuthResult::kBadMac:
      ++bad_mac;
      return;
    case AuthResult::kReplay:
      ++replay;
      return;
    case AuthResult::kUnknownSender:
      ++unknown_sender;
      return;
    case AuthResult::kNotPermitted:
      ++not_permitted;
      return;
  }
}

namespace {
const char* const kBases[] = {channels::kArmState,       channels::kArmCommand,     channels::kGroundTruth,
                              channels::kObserverStatus, channels::kCollisionEvent, channels::kReactionStatus,
                              channels::kHealth,         channels::kOperator};
bool Suffixable(const std::string& base) {
  return base == channels::kObserverStatus || base == channels::kCollisionEvent;
}
}  // namespace

Permissions Permissions::Load(const std::string& path) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  Permissions p;
  std::vector<std::string> allowed;
  for (const char* b : kBases) {
    allowed.emplace_back(b);
    if (Suffixable(b)) allowed.push_back(std::string(b) + "_*");
  }
  for (const ConfigNode& n : root.GetChildList("publishers", 1)) {
    Entry e;
    e.process = n.GetString("process");
    if (e.process.empty() || e.process.size() > kSenderBytes) {
      n.Fail("process", e.process, "a process name of 1 to " + std::to_string(kSenderBytes) + " characters");
    }
    for (const Entry& other : p.entries_) {
      if (other.process == e.process) n.Fail("process", e.process, "each process listed once");
    }
    for (const std::string& c : n.GetStringList("channels", allowed)) {
      Rule r;
      r.suffixed = c.size() > 2 && c.compare(c.size() - 2, 2, "_*") == 0;
      r.channel = r.suffixed ? c.substr(0, c.size() - 2) : c;
      e.rules.push_back(r);
    }
    n.Finish();
    p.entries_.push_back(std::move(e));
  }
  root.Finish();
  return p;
}

Permissions Permissions::Defaults() {
  // config/security/permissions.yaml (a unit test keeps the two equal).
  Permissions p;
  auto add = [&p](const char* process, std::vector<std::string> chans) {
    Entry e;
    e.process = process;
    for (const std::string& c : chans) {
      Rule r;
      r.suffixed = c.size() > 2 && c.compare(c.size() - 2, 2, "_*") == 0;
      r.channel = r.suffixed ? c.substr(0, c.size() - 2) : c;
      e.rules.push_back(r);
    }
    p.entries_.push_back(std::move(e));
  };
  add("plant", {"ARM_STATE", "GROUND_TRUTH", "HEALTH"});
  add("reaction", {"ARM_COMMAND", "REACTION_STATUS", "HEALTH"});
  add("observer", {"OBSERVER_STATUS_*", "COLLISION_EVENT_*", "HEALTH"});
  add("launcher", {"OPERATOR", "HEALTH"});
  add("import", {"ARM_STATE", "GROUND_TRUTH"});
  return p;
}

bool Permissions::Known(const char* sender) const {
  for (const Entry& e : entries_) {
    if (e.process == sender) return true;
  }
  return false;
}

bool Permissions::May(const char* sender, const std::string& base) const {
  for (const Entry& e : entries_) {
    if (e.process != sender) continue;
    for (const Rule& r : e.rules) {
      if (!r.suffixed && base == r.channel) return true;
      if (r.suffixed && base.size() > r.channel.size() + 1 && base.compare(0, r.channel.size(), r.channel) == 0 &&
          base[r.channel.size()] == '_') {
        return true;
      }
    }
  }
  return false;
}

Permissions LoadPermissions(const BusSecurity& s) {
  return s.permissions.empty() ? Permissions::Defaults() : Permissions::Load(s.permissions);
}

Verifier::Verifier(std::optional<KeyRing> keys, Permissions permissions, std::string prefix, bool insecure)
    : keys_(std::move(keys)), permissions_(std::move(permissions)), prefix_(std::move(prefix)), insecure_(insecure) {
  InitSodium();
  if (keys_) current_hash_.emplace(keys_->current);
  if (keys_ && keys_->previous) previous_hash_.emplace(*keys_->previous);
  senders_.resize(kMaxSenders);
  streams_.resize(kMaxStreams);
  base_.reserve(kMaxChannel + 1);
  recent_.fill(-1e300);
}

AuthResult Verifier::Refuse(AuthResult r, double now) {
  counts_.Count(r);
  // Networks duplicate datagrams (and the fault plans do): replays are
  // counted, but only forgeries make a burst.
  if (r == AuthResult::kReplay) return r;
  // A burst: kBurstRefusals refusals within kBurstWindow, counted once per window.
  recent_[recent_next_] = now;
  recent_next_ = (recent_next_ + 1) % recent_.size();
  const double oldest = recent_[recent_next_];  // of the last kBurstRefusals, this one included
  if (now - oldest <= kBurstWindow && now > alarm_until_) {
    ++alarms_;
    alarm_until_ = now + kBurstWindow;
  }
  return r;
}

AuthResult Verifier::Authentic(const std::string& channel, const std::uint8_t* data, std::size_t size, TrailerFields* f,
                               std::size_t* payload) {
  if (!ParseTrailer(data, size, f)) {
    *payload = size;
    return insecure_ ? AuthResult::kAccepted : AuthResult::kUnsigned;
  }
  *payload = size - kTrailerBytes;
  if (!keys_) return AuthResult::kAccepted;  // insecure, no key: a cdi trailer is stripped unchecked
  const KeyedHash* hash = nullptr;
  if (f->key_id == keys_->current.id) hash = &*current_hash_;
  if (keys_->previous && f->key_id == keys_->previous->id) hash = &*previous_hash_;
  if (hash == nullptr) return AuthResult::kBadMac;
  std::uint8_t tag[kTagBytes];
  hash->Tag(channel, data, size - kTagBytes, tag);
  if (sodium_memcmp(tag, data + size - kTagBytes, kTagBytes) != 0) return AuthResult::kBadMac;
  if (!permissions_.Known(f->sender)) return AuthResult::kUnknownSender;
  const std::size_t skip = channel.compare(0, prefix_.size(), prefix_) == 0 ? prefix_.size() : 0;
  base_.assign(channel, skip, std::string::npos);
  if (!permissions_.May(f->sender, base_)) return AuthResult::kNotPermitted;
  return AuthResult::kAccepted;
}

AuthResult Verifier::Check(const std::string& channel, const std::uint8_t* data, std::size_t size, std::size_t* payload,
                           double now) {
  TrailerFields f;
  const AuthResult r = Authentic(channel, data, size, &f, payload);
  if (r != AuthResult::kAccepted) return Refuse(r, now);
  if (*payload == size || !keys_) {  // insecure: unsigned, or signed but unchecked
    ++counts_.accepted_unsigned;
    return AuthResult::kAccepted;
  }
  const AuthResult fresh = Fresh(f, channel);
  return fresh == AuthResult::kAccepted ? fresh : Refuse(fresh, now);
}

AuthResult Verifier::Fresh(const TrailerFields& f, const std::string& channel) {
  if (f.counter == 0 || channel.size() > kMaxChannel) return AuthResult::kReplay;
  // The sender's latest session: an older one is an earlier incarnation.
  std::size_t s = kMaxSenders;
  for (std::size_t i = 0; i < kMaxSenders && s == kMaxSenders; ++i) {
    if (senders_[i].used && std::strcmp(senders_[i].name, f.sender) == 0) s = i;
  }
  if (s == kMaxSenders) {
    for (std::size_t i = 0; i < kMaxSenders && s == kMaxSenders; ++i) {
      if (!senders_[i].used) s = i;
    }
    if (s == kMaxSenders) return AuthResult::kUnknownSender;  // cannot happen with a sane table
    senders_[s].used = true;
    std::memcpy(senders_[s].name, f.sender, sizeof(senders_[s].name));
    senders_[s].session = f.session;
  }
  SenderState& sender = senders_[s];
  if (f.session < sender.session) return AuthResult::kReplay;
  std::size_t k = kMaxStreams;
  for (std::size_t i = 0; i < kMaxStreams && k == kMaxStreams; ++i) {
    if (streams_[i].used && streams_[i].sender == s && channel == streams_[i].channel) k = i;
  }
  if (k == kMaxStreams) {
    for (std::size_t i = 0; i < kMaxStreams && k == kMaxStreams; ++i) {
      if (!streams_[i].used) k = i;
    }
    if (k == kMaxStreams) return AuthResult::kReplay;  // more streams than any cdi run has
    Stream& st = streams_[k];
    st.used = true;
    st.sender = s;
    std::memcpy(st.channel, channel.data(), channel.size());
    st.channel[channel.size()] = '\0';
    st.session = 0;
  }
  sender.session = f.session;
  Stream& st = streams_[k];
  if (st.session != f.session) {  // first datagram of this incarnation on this channel
    st.session = f.session;
    st.highest = f.counter;
    st.seen.fill(0);
    st.seen[0] = 1;
    return AuthResult::kAccepted;
  }
  if (f.counter > st.highest) {
    const std::uint64_t shift = f.counter - st.highest;
    if (shift >= static_cast<std::uint64_t>(kReplayWindow)) {
      st.seen.fill(0);
    } else {
      // Shift the window by `shift` bits (bit i of word w is highest − 64 w − i).
      const std::size_t words = static_cast<std::size_t>(shift / 64), bits = static_cast<std::size_t>(shift % 64);
      for (std::size_t w = st.seen.size(); w-- > 0;) {
        std::uint64_t v = w >= words ? st.seen[w - words] << bits : 0;
        if (bits != 0 && w >= words + 1) v |= st.seen[w - words - 1] >> (64 - bits);
        st.seen[w] = v;
      }
    }
    st.highest = f.counter;
    st.seen[0] |= 1;
    return AuthResult::kAccepted;
  }
  const std::uint64_t back = st.highest - f.counter;
  if (back >= static_cast<std::uint64_t>(kReplayWindow)) return AuthResult::kReplay;
  std::uint64_t& word = st.seen[static_cast<std::size_t>(back / 64)];
  const std::uint64_t bit = std::uint64_t{1} << (back % 64);
  if ((word & bit) != 0) return AuthResult::kReplay;
  word |= bit;
  return AuthResult::kAccepted;
}

}  // namespace cdi::messages
