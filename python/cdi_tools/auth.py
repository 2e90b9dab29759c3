"""cdi's authenticated bus on the Python side (messages/include/cdi/messages/auth.h,
docs/guides/security.md): key files, signing and checking datagrams.

A datagram is the LCM encoding followed by a 72-byte trailer: magic "CDI" +
version 1, key id (u32), sender id (16 bytes, NUL-padded), session (u64),
counter (u64), and a 32-byte tag, keyed BLAKE2b-256 (hashlib.blake2b, the
same function as libsodium's crypto_generichash) over the u32 length of the
channel name, the channel name and every byte before the tag. Big-endian."""

from __future__ import annotations

import hashlib
import hmac
import os
import secrets
import stat
import struct
import time
from dataclasses import dataclass, field

MAGIC = b"CDI\x01"
TRAILER_BYTES = 72
TAG_BYTES = 32
SENDER_BYTES = 16
KEY_BYTES = 32


class KeyFileError(RuntimeError):
    pass


@dataclass
class KeyRing:
    """The key a process signs with and, during a rotation, the previous one it also accepts."""

    current_id: int
    current: bytes
    previous_id: int | None = None
    previous: bytes | None = None

    def key(self, key_id: int) -> bytes | None:
        if key_id == self.current_id:
            return self.current
        if self.previous is not None and key_id == self.previous_id:
            return self.previous
        return None


# A key with fewer distinct byte values is refused as not random (kMinDistinctKeyBytes in auth.h).
MIN_DISTINCT_KEY_BYTES = 16

DIRECTORY_RULE = (
    "expected every directory from the key's own up to / to belong to you or root and to be writable by "
    "its owner alone; above the key's own directory a root-owned sticky one (such as /tmp) is allowed"
)


def _trusted_owner(uid: int) -> bool:
    return uid in (0, os.geteuid())


def _check_directories(key_path: str, directory: str, holding: str) -> None:
    """The directory rule of load_key_file for `directory` (resolved, absolute), which holds `holding`, and every
    directory above it."""
    d = directory
    own = True
    while True:
        try:
            st = os.stat(d)
        except OSError as e:
            raise KeyFileError(f"key file {key_path}: directory {d}: {e.strerror}") from None
        which = f"directory {d} (which holds {holding})" if own else f"directory {d}"
        if not _trusted_owner(st.st_uid):
            raise KeyFileError(
                f"key file {key_path}: {which} belongs to uid {st.st_uid}, who could replace the key; {DIRECTORY_RULE}"
            )
        root_sticky = st.st_uid == 0 and bool(st.st_mode & stat.S_ISVTX)
        if st.st_mode & 0o022 and (own or not root_sticky):
            raise KeyFileError(
                f"key file {key_path}: {which} has mode {stat.S_IMODE(st.st_mode):04o}: group or others may write "
                f"there and replace the key; {DIRECTORY_RULE}"
            )
        if d == "/":
            return
        d = os.path.dirname(d)
        own = False


def _resolve_key_path(path: str) -> str:
    """`path` resolved component by component; every symbolic link on the way must belong to the running user or
    root and lie in a directory that passes _check_directories."""
    todo = [p for p in os.path.join(os.getcwd(), path).split("/") if p]
    cur = "/"
    links = 0
    while todo:
        name = todo.pop(0)
        if name == ".":
            continue
        if name == "..":
            cur = os.path.dirname(cur)
            continue
        nxt = os.path.join(cur, name)
        try:
            st = os.lstat(nxt)
        except OSError as e:
            raise KeyFileError(
                f"key file {path}: {e.strerror} (expected the run's key file; cdi-run makes one per run)"
            ) from None
        if not stat.S_ISLNK(st.st_mode):
            cur = nxt
            continue
        links += 1
        if links > 40:
            raise KeyFileError(f"key file {path}: more than 40 symbolic links on its path")
        if not _trusted_owner(st.st_uid):
            raise KeyFileError(
                f"key file {path}: the symbolic link {nxt} belongs to uid {st.st_uid}; "
                "expected a link of yours or root's"
            )
        _check_directories(path, cur, f"the symbolic link {nxt}")
        target = os.readlink(nxt)
        if target.startswith("/"):
            cur = "/"
        todo[:0] = [p for p in target.split("/") if p]
    return cur


def load_key_file(path: str) -> KeyRing:
    """Reads a key file ("<id> <64 hex digits>" lines, '#' comments; the
    current key, optionally the previous one), checked as the C++ reader
    (LoadKeyFile in auth.h) and OpenSSH check a private key's path: a regular
    file of the running user or root that no group or other may access; the
    directory holding it and every one above it belong to the running user
    or root and are writable by their owner alone (above the key's own
    directory a root-owned sticky one, /tmp, is allowed); every symbolic link
    on the way belongs to the running user or root and lies in a directory
    that passes the same rule; each key has at least MIN_DISTINCT_KEY_BYTES
    distinct byte values.
    @throws KeyFileError naming the file (and the directory, link or line) and the rule it breaks"""
    real = _resolve_key_path(path)
    try:
        st = os.stat(real)
    except OSError as e:
        raise KeyFileError(f"key file {path}: {e.strerror}") from None
    if not stat.S_ISREG(st.st_mode):
        raise KeyFileError(f"key file {path}: not a regular file")
    if not _trusted_owner(st.st_uid):
        raise KeyFileError(
            f"key file {path}: belongs to uid {st.st_uid}; expected a key file of the running user "
            f"(uid {os.geteuid()}) or root"
        )
    if st.st_mode & 0o077:
        raise KeyFileError(
            f"key file {path}: mode {stat.S_IMODE(st.st_mode):04o} lets group or others access it; "
            f"expected 0600 or 0400 (chmod 600 {path})"
        )
    _check_directories(path, os.path.dirname(real), f"the key file {real}")
    keys = []
    with open(real) as f:
        for number, line in enumerate(f, 1):
            fields = line.split("#", 1)[0].split()
            if not fields:
                continue
            expected = "expected '<key id 0-4294967295> <64 hex digits>'"
            if len(fields) != 2 or not fields[0].isdigit() or int(fields[0]) > 0xFFFFFFFF:
                raise KeyFileError(f"key file {path}: line {number}: not '<id> <key>'; {expected}")
            try:
                key = bytes.fromhex(fields[1])
            except ValueError:
                key = b""
            if len(key) != KEY_BYTES or len(fields[1]) != 2 * KEY_BYTES:
                raise KeyFileError(f"key file {path}: line {number}: a key that is not 64 hex digits; {expected}")
            if len(set(key)) < MIN_DISTINCT_KEY_BYTES:
                raise KeyFileError(
                    f"key file {path}: line {number}: a key of {len(set(key))} distinct byte values in {KEY_BYTES} "
                    "(all zeros, one byte repeated, a pattern): not a random key; expected at least "
                    f"{MIN_DISTINCT_KEY_BYTES} (a fresh key: cdi-run makes one)"
                )
            keys.append((int(fields[0]), key))
    if not 1 <= len(keys) <= 2:
        raise KeyFileError(
            f"key file {path}: {len(keys)} keys; expected the current key, optionally followed by the previous one"
        )
    ring = KeyRing(keys[0][0], keys[0][1])
    if len(keys) == 2:
        ring.previous_id, ring.previous = keys[1]
    return ring


def derive_run_keys(keys: KeyRing, run_id: str) -> KeyRing:
    """The keys of one run under an installed key file (DeriveRunKeys in auth.h)."""
    if not 1 <= len(run_id) <= 64:
        raise ValueError(f"run id '{run_id}': expected 1 to 64 characters")

    def derive(k: bytes) -> bytes:
        return hashlib.blake2b(b"cdi run key " + run_id.encode(), key=k, digest_size=KEY_BYTES).digest()

    return KeyRing(
        keys.current_id,
        derive(keys.current),
        keys.previous_id,
        derive(keys.previous) if keys.previous is not None else None,
    )


def write_keys(path: str, keys: KeyRing) -> str:
    """Writes `keys` (current, then previous) to `path`, created 0600; never overwrites."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write("# cdi bus key (docs/guides/security.md): <key id> <key, hex>\n")
        f.write(f"{keys.current_id} {keys.current.hex()}\n")
        if keys.previous is not None:
            f.write(f"{keys.previous_id} {keys.previous.hex()}\n")
    return path


def write_key_file(path: str, key_id: int = 1, key: bytes | None = None) -> str:
    """Writes a fresh random key (or `key`) to `path`, created 0600; never overwrites."""
    key = secrets.token_bytes(KEY_BYTES) if key is None else key
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(f"# cdi bus key (docs/guides/security.md): <key id> <key, hex>\n{key_id} {key.hex()}\n")
    return path


def run_key_path(log_path: str) -> str:
    """Where a run keeps its fresh key: beside its log, named after it."""
    return os.path.abspath(log_path) + ".key"


def prepare_run_key(log_path: str, staged: str, key_file: str | None = None) -> tuple[str, str | None]:
    """(key file for the processes, run id or None) of the run that writes
    `log_path`; the run's keys go to `staged`, a fresh path beside
    run_key_path(log_path) that the launcher renames over it only when the
    run's log is committed, so a run that fails leaves the previous log and
    its key as they were. Without `key_file`: a fresh key (0600), which the
    processes use. With an operator-installed `key_file` (checked): that file
    and a fresh random run id, from which every process derives the run's
    keys (derive_run_keys); the derived keys are written to `staged`, so the
    log verifies later without the installed key.
    @throws KeyFileError when `key_file` is the run's key or its log (the
        commit would replace the operator's key), or as load_key_file"""
    if key_file:
        stem, ext = os.path.splitext(log_path)
        failed = f"{stem}.failed{ext}"  # where a failed run's recording and key go (launcher.Run.commit)
        for output in (run_key_path(log_path), log_path, run_key_path(failed), failed):
            if os.path.lexists(key_file) and os.path.lexists(output) and os.path.samefile(key_file, output):
                raise KeyFileError(
                    f"key file {key_file}: is the run's own output {output}: expected an installed key "
                    "outside the run's files (the run's derived keys are written there)"
                )
        run_id = secrets.token_hex(16)
        write_keys(staged, derive_run_keys(load_key_file(key_file), run_id))
        return os.path.abspath(key_file), run_id
    return write_key_file(staged), None


def tag(key: bytes, channel: str, data: bytes) -> bytes:
    """The tag of `data` (everything before the tag) sent on `channel`."""
    name = channel.encode()
    h = hashlib.blake2b(key=key, digest_size=TAG_BYTES)
    h.update(struct.pack(">I", len(name)))
    h.update(name)
    h.update(data)
    return h.digest()


def new_session_id() -> int:
    """Start time [us] in the upper 52 bits, 12 random bits below (as NewSessionId)."""
    return ((time.time_ns() // 1000) << 12 | secrets.randbits(12)) & 0xFFFFFFFFFFFFFFFF


class Signer:
    """Signs what one sender publishes: every call is a new datagram (the next counter)."""

    def __init__(self, keys: KeyRing, sender: str, session: int | None = None):
        if not 1 <= len(sender.encode()) <= SENDER_BYTES:
            raise ValueError(f"sender id '{sender}': expected 1 to {SENDER_BYTES} characters")
        self.key_id, self.key = keys.current_id, keys.current
        self.sender = sender.encode().ljust(SENDER_BYTES, b"\0")
        self.session = new_session_id() if session is None else session
        self.counter = 0

    def sign(self, channel: str, encoded: bytes, counter: int | None = None) -> bytes:
        """`encoded` + its trailer; `counter` (tests) overrides the next one."""
        if counter is None:
            self.counter += 1
            counter = self.counter
        head = (
            bytes(encoded)
            + MAGIC
            + struct.pack(">I", self.key_id)
            + self.sender
            + struct.pack(">QQ", self.session, counter)
        )
        return head + tag(self.key, channel, head)


@dataclass
class Trailer:
    key_id: int
    sender: str
    session: int
    counter: int


def parse_trailer(data: bytes) -> Trailer | None:
    if len(data) < TRAILER_BYTES or data[-TRAILER_BYTES : -TRAILER_BYTES + 4] != MAGIC:
        return None
    t = data[-TRAILER_BYTES:]
    (key_id,) = struct.unpack(">I", t[4:8])
    session, counter = struct.unpack(">QQ", t[24:40])
    return Trailer(key_id, t[8:24].rstrip(b"\0").decode(errors="replace"), session, counter)


def payload(data: bytes) -> bytes:
    """The LCM encoding of a datagram (its trailer, if any, left out)."""
    return data[:-TRAILER_BYTES] if parse_trailer(data) is not None else data


# The default permission table (config/security/permissions.yaml, Permissions::Defaults).
PERMISSIONS = {
    "plant": ("ARM_STATE", "GROUND_TRUTH", "HEALTH"),
    "reaction": ("ARM_COMMAND", "REACTION_STATUS", "HEALTH"),
    "observer": ("OBSERVER_STATUS_*", "COLLISION_EVENT_*", "HEALTH"),
    "launcher": ("OPERATOR", "HEALTH"),
    "import": ("ARM_STATE", "GROUND_TRUTH"),
}


def may_publish(sender: str, base: str) -> bool:
    for rule in PERMISSIONS.get(sender, ()):
        if rule.endswith("_*"):
            if base.startswith(rule[:-1]) and len(base) > len(rule) - 1:
                return True
        elif base == rule:
            return True
    return False


CAUSES = ("unsigned", "bad_mac", "replay", "unknown_sender", "not_permitted")

# Counters per stream a receiver remembers below the highest it accepted
# (kReplayWindow, messages/include/cdi/messages/auth.h).
REPLAY_WINDOW = 1024


class CounterWindow:
    """The counters one stream (sender, channel, session) has had accepted,
    as the C++ Verifier keeps them: the highest, and a bit for each of the
    REPLAY_WINDOW below it. Fixed size: a verifier's memory grows with the
    streams, not with the datagrams."""

    def __init__(self) -> None:
        self.highest = -1
        self.bits = 0  # bit i: highest - i was accepted

    def accept(self, counter: int) -> bool:
        """Records `counter`.
        @param counter the datagram's trailer counter
        @returns False if it was accepted before, or is REPLAY_WINDOW or more
        below the highest (too old to tell: refused as a replay)"""
        if counter > self.highest:
            shift = counter - self.highest
            self.bits = ((self.bits << shift) | 1) & ((1 << REPLAY_WINDOW) - 1) if shift < REPLAY_WINDOW else 1
            self.highest = counter
            return True
        back = self.highest - counter
        if back >= REPLAY_WINDOW or self.bits >> back & 1:
            return False
        self.bits |= 1 << back
        return True


@dataclass
class Verifier:
    """Checks received datagrams as the C++ Verifier does (tag, permission,
    freshness: a newer session of a sender replaces its older one; each
    counter once per channel, within a CounterWindow per stream). The
    launcher uses it for HEALTH."""

    keys: KeyRing | None  # None: insecure without a key (a trailer is stripped unchecked)
    prefix: str = ""
    insecure: bool = False  # accept unsigned datagrams (counted as accepted_unsigned)
    counts: dict[str, int] = field(default_factory=lambda: dict({c: 0 for c in CAUSES}, accepted_unsigned=0))
    _sessions: dict[str, int] = field(default_factory=dict)
    _seen: dict[tuple[str, str, int], CounterWindow] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.keys is None and not self.insecure:
            raise ValueError("auth.Verifier: keys None (no key) needs insecure=True")

    def check(self, channel: str, data: bytes) -> tuple[str, bytes]:
        """(cause, payload): cause "accepted" or one of CAUSES."""
        if self.insecure and (parse_trailer(data) is None or self.keys is None):
            self.counts["accepted_unsigned"] += 1
            return "accepted", payload(data)
        cause = self._check(channel, data)
        if cause != "accepted":
            self.counts[cause] += 1
        return cause, data[:-TRAILER_BYTES]

    def _check(self, channel: str, data: bytes) -> str:
        t = parse_trailer(data)
        if t is None:
            return "unsigned"
        assert self.keys is not None  # __post_init__: without keys check() accepts (insecure)
        key = self.keys.key(t.key_id)
        if key is None or not hmac.compare_digest(tag(key, channel, data[:-TAG_BYTES]), data[-TAG_BYTES:]):
            return "bad_mac"
        if t.sender not in PERMISSIONS:
            return "unknown_sender"
        base = channel[len(self.prefix) :] if channel.startswith(self.prefix) else channel
        if not may_publish(t.sender, base):
            return "not_permitted"
        latest = self._sessions.get(t.sender, t.session)
        if t.session < latest:
            return "replay"
        self._sessions[t.sender] = t.session
        if not self._seen.setdefault((t.sender, channel, t.session), CounterWindow()).accept(t.counter):
            return "replay"
        return "accepted"


# health_t fields of the causes.
HEALTH_FIELDS = {
    "unsigned": "rejected_unsigned",
    "bad_mac": "rejected_bad_mac",
    "replay": "rejected_replay",
    "unknown_sender": "rejected_unknown_sender",
    "not_permitted": "rejected_not_permitted",
}
