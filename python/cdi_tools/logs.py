"""Reading lcm-logger logs into per-channel lists of decoded messages."""

import collections
import os
import struct
from typing import Any

import lcm

from cdi_tools import auth, input_files, paths  # paths also puts the generated types on sys.path

import cdi  # generated package

TYPES = {
    "ARM_STATE": cdi.arm_state_t,
    "ARM_COMMAND": cdi.arm_command_t,
    "GROUND_TRUTH": cdi.ground_truth_t,
    "OBSERVER_STATUS": cdi.observer_status_t,
    "COLLISION_EVENT": cdi.collision_event_t,
    "REACTION_STATUS": cdi.reaction_status_t,
    "HEALTH": cdi.health_t,
    "OPERATOR": cdi.operator_command_t,
}
if sorted(TYPES) != sorted(paths.channel_names()):
    raise RuntimeError(
        f"logs.TYPES and messages/channels.json disagree: {sorted(TYPES)} vs {sorted(paths.channel_names())}"
    )


def base_type(channel: str, prefix: str = "") -> Any:
    """The message type for a (prefixed, possibly suffixed) channel name."""
    name = channel[len(prefix) :] if prefix and channel.startswith(prefix) else channel
    for base, t in TYPES.items():
        if name == base or name.startswith(base + "_"):
            return t
    return None


# Channels whose every message carries its control step: a second,
# byte-identical copy on one of them is a re-sent or duplicated datagram
# (lockstep loss recovery re-sends; the fault injector duplicates).
STEPPED = ("ARM_STATE", "GROUND_TRUTH", "OBSERVER_STATUS", "COLLISION_EVENT", "ARM_COMMAND", "REACTION_STATUS")


Event = tuple[int, bytes, Any]  # (log timestamp [us], LCM encoding, decoded message or None)

# Steps per stream the copy check remembers below the highest step seen, as
# a receiver remembers counters (kReplayWindow, messages/include/cdi/messages/auth.h).
STEP_WINDOW = auth.REPLAY_WINDOW


class StepWindow:
    """The messages of one stream (a stepped channel, whoever sent them: a
    restarted sender's re-sent copy is a copy too) that the copy check has kept: the
    highest step, and the encodings kept at each of the STEP_WINDOW steps up
    to it; undecodable ones (no step) by encoding, the last STEP_WINDOW.
    Bounded: its size does not grow with the log, only with the distinct
    messages per step (one per step on every cdi channel but
    COLLISION_EVENT's few)."""

    def __init__(self) -> None:
        self.highest: int | None = None
        self._by_step: dict[int, set[bytes]] = {}
        self._undecodable: collections.OrderedDict[bytes, None] = collections.OrderedDict()

    def accept(self, step: int | None, data: bytes) -> str:
        """Records one message.
        @param step its control step (None: undecodable)
        @param data its LCM encoding
        @returns "new" (kept), "copy" (a byte-identical one was kept before) or
        "restart" (STEP_WINDOW or more steps below the highest: a stream that
        starts over, e.g. a second run in one log, or a damaged step before it;
        kept, and the window starts again from this step)"""
        if step is None:
            if data in self._undecodable:
                return "copy"
            self._undecodable[data] = None
            if len(self._undecodable) > STEP_WINDOW:
                self._undecodable.popitem(last=False)
            return "new"
        if self.highest is None or step > self.highest:
            self.highest = step
            if len(self._by_step) > 2 * STEP_WINDOW:  # dropped in bulk: amortized O(1) per message
                floor = step - STEP_WINDOW
                self._by_step = {k: v for k, v in self._by_step.items() if k > floor}
        elif step <= self.highest - STEP_WINDOW:
            self.highest = step
            self._by_step = {step: {data}}
            return "restart"
        kept = self._by_step.setdefault(step, set())
        if data in kept:
            return "copy"
        kept.add(data)
        return "new"

    def size(self) -> int:
        """The encodings held (count): at most STEP_WINDOW for the undecodable
        ones plus those of at most 2·STEP_WINDOW + 1 steps."""
        return len(self._undecodable) + sum(len(v) for v in self._by_step.values())


class Log(dict[str, list[Event]]):
    """{channel: [(log_timestamp_us, raw_bytes, decoded or None)]}, with
    `duplicates` = {channel: copies left out}, `restarts` = {channel: times
    its step fell STEP_WINDOW or more below the highest, the copy check then
    starting over (the message kept)} and `refused` = {cause:
    events that failed authentication, left out}. raw_bytes is the LCM
    encoding (the authentication trailer left out), so that runs compare
    message by message whatever their keys and counters."""

    def __init__(self) -> None:
        super().__init__()
        self.duplicates: dict[str, int] = {}
        self.restarts: dict[str, int] = {}
        self.refused: dict[str, int] = {}


def run_key_file(path: str) -> str | None:
    """The key file of the run that wrote the log at `path` (auth.run_key_path), or None."""
    k = auth.run_key_path(path)
    return k if os.path.exists(k) else None


LOG_SYNC = 0xEDA1DA01
LOG_HEADER = struct.Struct(">IqqII")  # sync, event number, timestamp [µs], channel length, data length
LOG_MAX_CHANNEL = 1024  # LCM allows 63; anything far above is damage
LOG_WHAT = "an LCM log: a file lcm-logger or a cdi tool wrote"


def structure_problem(path: str) -> str | None:
    """Where the LCM log at `path` stops being whole, or None if every event
    is: a file that ends inside an event, a header without LCM's sync word
    or with impossible lengths, event numbers that do not count up by one.
    Streamed, reading only the headers (the checks of
    messages/src/log_check.cc that need no decoding). LCM's reader stops
    quietly at the first of these, so a tool that reads a log whole checks
    it first.
    @param path the log file
    @returns a sentence naming the byte and the event, or None"""
    try:  # /dev/zero or a pipe: no size to check against, no end
        input_files.require_regular_file(path, LOG_WHAT)
    except input_files.NotARegularFile as e:
        return str(e)
    size = os.path.getsize(path)
    events = 0
    at = 0
    last_number: int | None = None
    with open(path, "rb") as f:
        while at < size:
            header = f.read(LOG_HEADER.size)
            whole = f"(the {events} events before byte {at} are whole)"
            if len(header) < LOG_HEADER.size:
                return f"truncated: the file ends {len(header)} bytes into the header of event {events} {whole}"
            sync, number, _, channel_len, data_len = LOG_HEADER.unpack(header)
            if sync != LOG_SYNC:
                return f"corrupt: no sync word at byte {at} {whole}"
            if not 0 < channel_len <= LOG_MAX_CHANNEL or data_len >= 2**31:
                return f"corrupt: impossible lengths in the header at byte {at} {whole}"
            if last_number is not None and number != last_number + 1:
                return f"corrupt: event number {number} after {last_number} at byte {at} {whole}"
            total = LOG_HEADER.size + channel_len + data_len
            if total > size - at:
                return f"truncated: the file ends inside event {events} ({size - at} of its {total} bytes) {whole}"
            f.seek(channel_len + data_len, os.SEEK_CUR)
            at += total
            events += 1
            last_number = number
    return None


def read(path: str, prefix: str = "", keep_duplicates: bool = False, key_file: str | None = "auto") -> Log:
    """Reads a log into a Log; an undecodable event is kept with decoded
    None. Byte-identical copies of a message on a stepped channel are left
    out (and counted in .duplicates) unless keep_duplicates; the check holds
    one StepWindow per channel, so that its memory does not grow with the log,
    and starts over (counting in .restarts, keeping the message) where a
    stream's step falls too far behind to tell: nothing but a copy is left
    out. With a key file ("auto": the run's, <log>.key, if there is one)
    every event is authenticated as a cdi receiver would, and what fails (a
    forgery or a replay the logger recorded) is left out and counted in .refused.
    A FIFO, a device or a directory is refused unopened
    (input_files.NotARegularFile, a ValueError naming the path)."""
    out = Log()
    seen: dict[str, StepWindow] = {}
    if key_file == "auto":
        key_file = run_key_file(path)
    verifier = auth.Verifier(auth.load_key_file(key_file), prefix) if key_file else None
    input_files.require_regular_file(path, LOG_WHAT)  # LCM's reader would block on a FIFO
    log = lcm.EventLog(path, "r")
    for ev in log:
        t = base_type(ev.channel, prefix)
        ch = ev.channel[len(prefix) :] if prefix and ev.channel.startswith(prefix) else ev.channel
        if verifier is not None and t is not None:
            cause, data = verifier.check(ev.channel, ev.data)
            if cause != "accepted":
                out.refused[cause] = out.refused.get(cause, 0) + 1
                continue
        else:
            data = auth.payload(ev.data)
        msg = None
        if t is not None:
            try:
                msg = t.decode(data)
            except ValueError:
                msg = None
        if not keep_duplicates and any(ch == b or ch.startswith(b + "_") for b in STEPPED):
            verdict = seen.setdefault(ch, StepWindow()).accept(msg.step if msg is not None else None, data)
            if verdict == "restart":
                out.restarts[ch] = out.restarts.get(ch, 0) + 1
            elif verdict == "copy":
                out.duplicates[ch] = out.duplicates.get(ch, 0) + 1
                continue
        out.setdefault(ch, []).append((ev.timestamp, data, msg))
    log.close()
    return out


def messages(log: Log, channel: str) -> list[Any]:
    return [m for _, _, m in log.get(channel, []) if m is not None]


def last_health(log: Log, process: str) -> Any:
    hs = [m for m in messages(log, "HEALTH") if m.process == process]
    return hs[-1] if hs else None


# Channels with one message per control step: the plant publishes state and
# ground truth for steps 0..S (S = steps taken), observers a status for each
# state, the controller a command and a status for steps 0..S-1.
PER_STATE = ("ARM_STATE", "GROUND_TRUTH", "OBSERVER_STATUS")
PER_COMMAND = ("ARM_COMMAND", "REACTION_STATUS")


def missing_steps(log: Log) -> dict[str, int]:
    """{channel: number of its steps not in the log} for every per-step
    channel present; all zeros means the recorder kept every message.

    S is the plant's last HEALTH step count (the highest ARM_STATE step if the
    plant published none): a state channel must hold steps 0..S, a command
    channel 0..S-1, each at least once. A channel is counted by name prefix, so
    OBSERVER_STATUS_<name> is checked for each observer."""
    health = [m for m in messages(log, "HEALTH") if m.process == "plant"]
    states = [m.step for m in messages(log, "ARM_STATE")]
    last = health[-1].steps if health else (max(states) if states else -1)
    out: dict[str, int] = {}
    for channel in log:
        base = next((b for b in PER_STATE + PER_COMMAND if channel == b or channel.startswith(b + "_")), None)
        if base is None:
            continue
        end = last if base in PER_STATE else last - 1
        seen = {m.step for m in messages(log, channel)}
        out[channel] = sum(1 for k in range(end + 1) if k not in seen)
    return out
