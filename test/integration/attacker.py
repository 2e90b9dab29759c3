"""An attacker on cdi's bus (test_security): a process that knows the
channels and the wire format but not the run's key. Once the plant's state
reaches --at-step it sends, each on its channel's own port so that every
subscriber receives it:

- forged commands, OPERATOR RESUME/RESET, states and ground truth, unsigned
  (bare LCM, as any LCM tool would send them) and with a made-up tag;
- the same signed with another deployment's key (--other-key);
- captured datagrams replayed byte for byte, with one byte flipped, and
  relabelled to another channel;
- datagrams of a previous run's log (--previous-log);
- with --restart-replay: the observer's datagrams of its first incarnation,
  replayed once a restarted observer publishes with a new session;
- with --legit-key (the run's key, a legitimate process's view): a command
  and a RESUME signed by processes that may not publish them, and a command
  from a sender the table does not know.

It writes what it sent as JSON, {channel base: {cause: count}}, the cause
being the refusal a cdi receiver must count, and exits."""

import argparse
import json
import secrets
import struct
import sys
import time

import lcm

from cdi_tools import auth, paths

import cdi

CHANNELS = ("ARM_STATE", "ARM_COMMAND", "OBSERVER_STATUS_second_order_low_gain", "HEALTH")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--at-step", type=int, default=500)
    ap.add_argument("--other-key", default=None)
    ap.add_argument("--legit-key", default=None)
    ap.add_argument("--previous-log", default=None)
    ap.add_argument("--restart-replay", action="store_true")
    ap.add_argument("--timeout", type=float, default=60.0)
    a = ap.parse_args()

    pubs: dict[str, lcm.LCM] = {}

    def bus(channel: str) -> lcm.LCM:
        u = paths.channel_url(a.url, channel)
        if u not in pubs:
            pubs[u] = lcm.LCM(u)
        return pubs[u]

    sent: dict[str, dict[str, int]] = {}

    def send(channel: str, data: bytes | bytearray, cause: str) -> None:
        bus(channel).publish(channel, bytes(data))
        base = "OBSERVER_STATUS" if channel.startswith("OBSERVER_STATUS") else channel
        sent.setdefault(base, {}).setdefault(cause, 0)
        sent[base][cause] += 1

    captured: dict[str, list[bytes]] = {c: [] for c in CHANNELS}
    observer_sessions: list[tuple[int, list[bytes]]] = []  # (session, its last datagrams)
    state = {"step": -1, "attacked": False, "replayed_old": False}
    subs = []
    for c in CHANNELS:
        lc = lcm.LCM(paths.channel_url(a.url, c))

        def on(channel: str, data: bytes, c: str = c) -> None:
            captured[c].append(data)
            del captured[c][:-50]  # the last 50 of each
            t = auth.parse_trailer(data)
            if c == "ARM_STATE":
                state["step"] = cdi.arm_state_t.decode(data).step
            new_session = t and (not observer_sessions or observer_sessions[-1][0] != t.session)
            if c.startswith("OBSERVER_STATUS") and t is not None and new_session:
                observer_sessions.append((t.session, []))
            if c.startswith("OBSERVER_STATUS") and t:
                observer_sessions[-1][1].append(data)
                del observer_sessions[-1][1][:-20]

        lc.subscribe(c, on).set_queue_capacity(100000)
        subs.append(lc)

    def handle() -> None:
        for lc in subs:
            lc.handle_timeout(1)

    def fake_trailer(encoded: bytes, sender: str) -> bytes:
        return (
            encoded
            + auth.MAGIC
            + struct.pack(">I", 1)
            + sender.encode().ljust(16, b"\0")
            + struct.pack(">QQ", auth.new_session_id(), 1)
            + secrets.token_bytes(32)
        )

    def forgeries(step: int) -> list[tuple[str, bytes, str]]:
        c = cdi.arm_command_t()
        c.utime, c.step, c.num_joints, c.tau = 0, step + 1, 2, [500.0, -500.0]
        resume = cdi.operator_command_t()
        resume.action = cdi.operator_command_t.RESUME
        reset = cdi.operator_command_t()
        reset.action = cdi.operator_command_t.RESET_COLLISION
        s = cdi.arm_state_t.decode(auth.payload(captured["ARM_STATE"][-1]))
        s.step += 3
        s.q = [x + 1.0 for x in s.q]
        g = cdi.ground_truth_t()
        g.step, g.num_joints = step, 0
        return [
            ("ARM_COMMAND", c.encode(), "reaction"),
            ("OPERATOR", resume.encode(), "launcher"),
            ("OPERATOR", reset.encode(), "launcher"),
            ("ARM_STATE", s.encode(), "plant"),
            ("GROUND_TRUTH", g.encode(), "plant"),
        ]

    deadline = time.monotonic() + a.timeout
    while time.monotonic() < deadline:
        handle()
        if not state["attacked"] and state["step"] >= a.at_step and captured["ARM_COMMAND"]:
            state["attacked"] = True
            step = state["step"]
            other = auth.Signer(auth.load_key_file(a.other_key), "reaction") if a.other_key else None
            for channel, encoded, sender in forgeries(step):
                send(channel, encoded, "unsigned")
                send(channel, fake_trailer(encoded, sender), "bad_mac")
                if other:
                    other.sender = sender.encode().ljust(16, b"\0")
                    send(channel, other.sign(channel, encoded), "bad_mac")
            # Captured datagrams: replayed, flipped, relabelled.
            for c in ("ARM_STATE", "ARM_COMMAND"):
                for d in captured[c][-20:]:
                    send(c, d, "replay")
                for d in captured[c][-10:]:
                    f = bytearray(d)
                    f[len(f) // 3] ^= 0x10  # inside the LCM encoding
                    send(c, f, "bad_mac")
            for d in captured["ARM_STATE"][-5:]:
                send("ARM_COMMAND", d, "bad_mac")
            for d in captured["ARM_COMMAND"][-5:]:
                send("OPERATOR", d, "bad_mac")
            if a.previous_log:
                log = lcm.EventLog(a.previous_log, "r")
                n: dict[str, int] = {}
                for ev in log:
                    if ev.channel in ("ARM_COMMAND", "OPERATOR", "ARM_STATE", "HEALTH") and n.get(ev.channel, 0) < 10:
                        n[ev.channel] = n.get(ev.channel, 0) + 1
                        send(ev.channel, ev.data, "bad_mac")
                log.close()
            if a.legit_key:
                keys = auth.load_key_file(a.legit_key)
                # Sessions below any real one: refused before freshness is judged.
                c = cdi.arm_command_t()
                c.step, c.num_joints, c.tau = step + 1, 2, [500.0, -500.0]
                resume = cdi.operator_command_t()
                resume.action = cdi.operator_command_t.RESUME
                send("ARM_COMMAND", auth.Signer(keys, "observer", 1).sign("ARM_COMMAND", c.encode()), "not_permitted")
                send("OPERATOR", auth.Signer(keys, "reaction", 1).sign("OPERATOR", resume.encode()), "not_permitted")
                send("GROUND_TRUTH", auth.Signer(keys, "reaction", 1).sign("GROUND_TRUTH", b"\0" * 8), "not_permitted")
                send("ARM_COMMAND", auth.Signer(keys, "mallory", 1).sign("ARM_COMMAND", c.encode()), "unknown_sender")
            if not a.restart_replay:
                break
        if a.restart_replay and state["attacked"] and len(observer_sessions) >= 2 and not state["replayed_old"]:
            state["replayed_old"] = True
            old = observer_sessions[0][1]
            for d in old[-10:]:
                send("OBSERVER_STATUS_second_order_low_gain", d, "replay")
            break
    with open(a.out, "w") as out:
        json.dump(
            {
                "sent": sent,
                "attacked_at": state["step"] if state["attacked"] else None,
                "observer_sessions": len(observer_sessions),
            },
            out,
        )
    return 0 if state["attacked"] else 1


if __name__ == "__main__":
    sys.exit(main())
