#pragma once
/// @file
/// cdi's authenticated bus (docs/guides/security.md). Every datagram a cdi
/// process publishes is the LCM encoding followed by a fixed trailer of
/// kTrailerBytes (wire.h), big-endian:
///
///     offset  bytes  field
///          0      4  magic "CDI" + version (1)
///          4      4  key id (which deployment key signed it)
///          8     16  sender id (the process's name, NUL-padded ASCII)
///         24      8  session id (per process incarnation, grows with its start time)
///         32      8  counter (per sender and session, starts at 1, only grows)
///         40     32  tag: keyed BLAKE2b-256 (libsodium's crypto_generichash) over
///                    u32 length of the channel name, the channel name, and every
///                    byte before the tag
///
/// LCM's decoders read only the encoding, so lcm-logger, lcm-spy and the
/// generated types see ordinary messages. A receiver (Verifier) accepts a
/// datagram only if its tag matches under a key it holds, its sender is in
/// the permission table and may publish on that channel, and it is fresh: its
/// session is not older than the sender's latest one and its counter was not
/// seen before within the replay window. Python: cdi_tools.auth.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace cdi::messages {

inline constexpr std::size_t kKeyBytes = 32;
inline constexpr std::size_t kTagBytes = 32;
inline constexpr std::size_t kSenderBytes = 16;
inline constexpr std::uint8_t kTrailerMagic[4] = {'C', 'D', 'I', 1};
/// Datagrams per (sender, channel) a receiver remembers below the highest
/// counter seen: a datagram reordered or delayed by fewer is still accepted
/// once; an older one is refused as a replay (lockstep re-sends recover it).
inline constexpr int kReplayWindow = 1024;

/// One deployment key.
struct BusKey {
  std::uint32_t id = 0;
  std::array<std::uint8_t, kKeyBytes> bytes{};
};

/// The keys a process holds: it signs with `current` and also accepts
/// `previous` (rotation: for a grace period both are valid).
struct KeyRing {
  BusKey current;
  std::optional<BusKey> previous;
};

/// A key with fewer distinct byte values than this is refused as not random
/// (all zeros, one byte repeated, a short pattern): 32 random bytes have fewer
/// with a probability below 1e-16.
inline constexpr std::size_t kMinDistinctKeyBytes = 16;

/// Reads a key file: lines "<key id> <64 hex digits>", '#' comments; the
/// first key is the current one, an optional second the previous one.
/// The file is checked as OpenSSH checks a private key's path
/// (docs/guides/security.md, "Key files"): it is a regular file of the running
/// user or root that no group or other may access; the directory holding it and
/// every directory above it, up to /, belong to the running user or root and
/// are writable by their owner alone, except that above the key's own
/// directory a root-owned sticky directory (/tmp) is allowed; every symbolic
/// link on the path belongs to the running user or root and lies in a
/// directory that passes the same rule. Each key has at least
/// kMinDistinctKeyBytes distinct byte values.
/// @param path the file (relative to the working directory, or absolute)
/// @returns the key ring
/// @throws std::runtime_error naming the file (and the directory, link or line) and the rule it breaks, or
///         the line and what was expected
KeyRing LoadKeyFile(const std::string& path);

/// The keys of one run of a deployment: each key replaced by keyed
/// BLAKE2b-256 under it of "cdi run key " + `run_id` (ids kept). A run id
/// is public (cdi-run makes a random one per run and passes --run-id);
/// datagrams of another run do not authenticate, even under one installed key.
/// @param run_id 1 to 64 characters
/// @throws std::invalid_argument for an empty or longer run id
/// @param keys the installed keys
/// @returns the run's keys, their ids unchanged
KeyRing DeriveRunKeys(const KeyRing& keys, const std::string& run_id);

/// Writes a fresh random key (id `key_id`) to `path`, created with mode 0600;
/// fails if the file exists.
/// @throws std::runtime_error naming the file and the system's reason
/// @param path the file created; it must not exist
/// @param key_id the key's id
void WriteNewKeyFile(const std::string& path, std::uint32_t key_id = 1);

/// The tag of `data[0, size)` sent on `channel` under `key`.
/// @param key the key
/// @param channel the full channel name (with its prefix)
/// @param data the datagram's bytes; not null
/// @param size the number of bytes of `data`
/// @param tag written: the kTagBytes tag; not null
void ComputeTag(const BusKey& key, const std::string& channel, const std::uint8_t* data, std::size_t size,
                std::uint8_t tag[kTagBytes]);

/// A key's hash state with the key block already absorbed: a tag from it
/// costs one compression less than ComputeTag (the 1 kHz loop's path).
class KeyedHash {
 public:
  /// @param key the key absorbed
  explicit KeyedHash(const BusKey& key);
  /// As ComputeTag(key, channel, data, size, tag). No allocation.
  /// @param channel the full channel name (with its prefix)
  /// @param data the datagram's bytes; not null
  /// @param size the number of bytes of `data`
  /// @param tag written: the kTagBytes tag; not null
  void Tag(const std::string& channel, const std::uint8_t* data, std::size_t size, std::uint8_t tag[kTagBytes]) const;

 private:
  alignas(64) unsigned char state_[384];  // crypto_generichash_state (static_assert in auth.cc)
};

/// The fields of a trailer.
struct TrailerFields {
  std::uint32_t key_id = 0;
  char sender[kSenderBytes + 1] = {};  ///< NUL-terminated
  std::uint64_t session = 0;
  std::uint64_t counter = 0;
};

/// True if `data[0, size)` is long enough and ends in a trailer (magic and
/// version match); fills `fields`. Says nothing about the tag.
/// @param data the datagram's bytes; not null
/// @param size the number of bytes of `data`
/// @param fields written: the trailer's fields when it parses; not null
/// @returns whether a trailer was found
bool ParseTrailer(const std::uint8_t* data, std::size_t size, TrailerFields* fields);

/// A session id for a process starting now: its start time [µs since the
/// Unix epoch] in the upper 52 bits, 12 random bits below, so that a
/// restarted process's sessions order after its earlier ones.
std::uint64_t NewSessionId();

/// Signs what one process publishes (its sender id, session and counter).
class Signer {
 public:
  /// @param keys the key ring (signs with keys.current)
  /// @param sender the process's id, at most kSenderBytes characters
  /// @param session its session id (NewSessionId())
  /// @throws std::invalid_argument if `sender` is empty or too long
  Signer(const KeyRing& keys, const std::string& sender, std::uint64_t session);

  /// Fills the trailer of `bytes[0, size)`: the encoding is `bytes[0, size −
  /// kTrailerBytes)`; every call takes the next counter. No allocation.
  /// @param channel the full channel name the datagram is published on
  /// @param bytes the datagram, its last kTrailerBytes the trailer written; not null
  /// @param size the datagram's size, ≥ kTrailerBytes
  void Sign(const std::string& channel, std::uint8_t* bytes, std::size_t size);

  /// The session id every datagram carries.
  std::uint64_t session() const { return session_; }
  /// The counter of the last datagram signed (0 before the first).
  std::uint64_t counter() const { return counter_; }

 private:
  BusKey key_;
  KeyedHash hash_;
  std::array<char, kSenderBytes> sender_{};
  std::uint64_t session_ = 0;
  std::uint64_t counter_ = 0;
};

/// Why a datagram was refused (or kAccepted).
enum class AuthResult {
  kAccepted,
  kUnsigned,       ///< no trailer (not from a cdi publisher, or too short)
  kBadMac,         ///< the tag does not match under any key held: forged, corrupted, another deployment's
  kReplay,         ///< seen before, older than the window, or from an older session of its sender
  kUnknownSender,  ///< a valid tag, but the sender is not in the permission table
  kNotPermitted,   ///< a valid tag from a known sender that may not publish on this channel
};
/// @param r the result
/// @returns its name in counters and logs
const char* AuthResultName(AuthResult r);

/// Refusals by cause, and what insecure mode let through unsigned.
struct AuthCounts {
  std::int64_t unsigned_datagrams = 0, bad_mac = 0, replay = 0, unknown_sender = 0, not_permitted = 0;
  std::int64_t accepted_unsigned = 0;  ///< insecure mode only
  /// @param r the result counted (kAccepted counts nothing)
  void Count(AuthResult r);
  /// Refusals of every cause.
  std::int64_t refused() const { return unsigned_datagrams + bad_mac + replay + unknown_sender + not_permitted; }
};

/// Which process may publish which channel (config/security/permissions.yaml).
class Permissions {
 public:
  /// Loads and validates the table: `publishers`, a list of {process,
  /// channels}; a channel is a base name of channels.h, "NAME_*" for the
  /// per-observer ones (OBSERVER_STATUS_*, COLLISION_EVENT_*).
  /// @throws ConfigError naming file, key, value and expectation
  /// @param path the YAML table
  /// @returns the table
  static Permissions Load(const std::string& path);
  /// The table shipped in config/security/permissions.yaml, for every run mode.
  static Permissions Defaults();

  /// True if `sender` appears in the table.
  /// @param sender the sender id, NUL-terminated
  /// @returns whether it is in the table
  bool Known(const char* sender) const;
  /// True if `sender` may publish `base` (a channel without its prefix).
  /// @param sender the sender id, NUL-terminated
  /// @param base the channel without its prefix
  /// @returns whether the table lets it publish there
  bool May(const char* sender, const std::string& base) const;

 private:
  struct Rule {
    std::string channel;
    bool suffixed = false;  ///< "NAME_*": NAME_ + any suffix
  };
  struct Entry {
    std::string process;
    std::vector<Rule> rules;
  };
  std::vector<Entry> entries_;
};

/// Checks datagrams a process receives. Fixed memory after construction
/// (no allocation per datagram).
class Verifier {
 public:
  /// @param keys the key ring, or nullopt (insecure mode without a key)
  /// @param permissions the publishing table
  /// @param prefix the run's channel prefix (stripped before the table is consulted)
  /// @param insecure accept unsigned datagrams (counted as accepted_unsigned)
  Verifier(std::optional<KeyRing> keys, Permissions permissions, std::string prefix, bool insecure);

  /// Checks `data[0, size)` received on `channel`; on kAccepted `*payload` is
  /// the size of its LCM encoding (the trailer, if any, follows). Counts refusals.
  /// @param now monotonic time [s], for the burst alarm
  /// @param channel the full channel name it was received on
  /// @param data the datagram's bytes; not null
  /// @param size the number of bytes of `data`
  /// @param payload written on kAccepted: the size of the LCM encoding; not null
  /// @returns kAccepted, or why the datagram is refused
  AuthResult Check(const std::string& channel, const std::uint8_t* data, std::size_t size, std::size_t* payload,
                   double now);

  /// Checks tag, sender and permission only, not freshness (a log check
  /// judges that over the whole file); fills `fields` and `*payload`.
  /// Counts nothing.
  /// @param channel the full channel name it was received on
  /// @param data the datagram's bytes; not null
  /// @param size the number of bytes of `data`
  /// @param fields written: the trailer's fields; not null
  /// @param payload written on kAccepted: the size of the LCM encoding; not null
  /// @returns kAccepted, or why the datagram is refused
  AuthResult Authentic(const std::string& channel, const std::uint8_t* data, std::size_t size, TrailerFields* fields,
                       std::size_t* payload);

  /// Refusals by cause so far.
  const AuthCounts& counts() const { return counts_; }
  /// Bursts of refusals so far: at least kBurstRefusals within kBurstWindow,
  /// replays left out (networks duplicate datagrams; they are counted apart).
  std::int64_t alarms() const { return alarms_; }
  static constexpr int kBurstRefusals = 20;
  static constexpr double kBurstWindow = 1.0;  ///< [s]

  /// True if unsigned datagrams are accepted.
  bool insecure() const { return insecure_; }
  /// True if a key ring is held.
  bool has_keys() const { return keys_.has_value(); }
  /// The key ring, or nullopt.
  const std::optional<KeyRing>& keys() const { return keys_; }

 private:
  static constexpr std::size_t kMaxSenders = 32;
  static constexpr std::size_t kMaxStreams = 128;  // (sender, channel) pairs
  static constexpr std::size_t kMaxChannel = 96;
  struct SenderState {
    bool used = false;
    char name[kSenderBytes + 1] = {};
    std::uint64_t session = 0;  // the latest one seen
  };
  struct Stream {
    bool used = false;
    std::size_t sender = 0;
    char channel[kMaxChannel + 1] = {};
    std::uint64_t session = 0;
    std::uint64_t highest = 0;
    std::array<std::uint64_t, kReplayWindow / 64> seen{};  // bit i: highest − i was accepted
  };
  AuthResult Refuse(AuthResult r, double now);
  AuthResult Fresh(const TrailerFields& f, const std::string& channel);

  std::optional<KeyRing> keys_;
  std::optional<KeyedHash> current_hash_, previous_hash_;
  Permissions permissions_;
  std::string prefix_;
  std::string base_;  // scratch: channel without prefix (capacity reserved)
  bool insecure_ = false;
  AuthCounts counts_;
  std::vector<SenderState> senders_;
  std::vector<Stream> streams_;
  std::int64_t alarms_ = 0;
  std::array<double, kBurstRefusals> recent_{};  // times of the last refusals, a ring
  std::size_t recent_next_ = 0;
  double alarm_until_ = -1.0;
};

/// The security options of a cdi process (--key-file, --permissions, --insecure).
struct BusSecurity {
  std::string key_file;     ///< "" = none (allowed only with insecure)
  std::string permissions;  ///< "" = Permissions::Defaults()
  std::string run_id;       ///< "" = the key file's keys as they are; else DeriveRunKeys
  bool insecure = false;
};

/// The permission table `s` names, or Permissions::Defaults().
/// @throws ConfigError for an invalid table
/// @param s the process's security options
/// @returns the table
Permissions LoadPermissions(const BusSecurity& s);

}  // namespace cdi::messages
