"""Peak memory against input size for the streaming readers (issue 19):
cdi-import of 1e4 .. 1e6 CSV rows, a whole-log check of logs up to 1 GB,
and the keyed check (every tag verified, every datagram checked fresh) of
logs of distinct signed datagrams up to 1 GB. Prints a table and the
command; asserts nothing (a benchmark).

    .venv/bin/python bench/memory_bench.py [--build build] [--dir /tmp/cdi-mem] [--max-rows 1000000] [--log-gb 1]
        [--keyed-log-gb 1]
"""

import argparse
import math
import os
import struct
import subprocess
import sys
import time
from collections.abc import Callable, Sequence

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from cdi_tools import auth, paths  # noqa: E402,F401  (paths puts the generated message types on sys.path)

import cdi  # noqa: E402


def peak_rss_kib(argv: Sequence[str]) -> tuple[int, int, float]:
    """Runs argv; returns (exit code, peak RSS [KiB], wall [s])."""
    t0 = time.monotonic()
    p = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    assert p.stderr is not None  # stderr=PIPE
    p.stderr.close()
    return os.waitstatus_to_exitcode(status), usage.ru_maxrss, time.monotonic() - t0


def write_csv(path: str, rows: int) -> None:
    with open(path, "w") as f:
        f.write("t [s],q1 [rad],q2 [rad],qd1 [rad/s],qd2 [rad/s],tau1 [N*m],tau2 [N*m]\n")
        for k in range(rows):
            t = k * 1e-3
            f.write(
                f"{t:.6f},{0.5 * math.sin(t):.9f},{0.3 * math.cos(t):.9f},{0.5 * math.cos(t):.9f},"
                f"{-0.3 * math.sin(t):.9f},1.0,0.5\n"
            )


def write_events(path: str, size_bytes: int, datagram: Callable[[], bytes]) -> int:
    """Writes lcm-logger-format ARM_STATE events of datagram() until the
    log holds size_bytes; returns the number of events."""
    channel = b"ARM_STATE"
    events = 0
    with open(path, "wb") as f:
        written = 0
        chunk = []
        while written < size_bytes:
            data = datagram()
            chunk.append(
                struct.pack(">IqqII", 0xEDA1DA01, events, events * 1000, len(channel), len(data)) + channel + data
            )
            written += 28 + len(channel) + len(data)
            events += 1
            if len(chunk) == 10000:
                f.write(b"".join(chunk))
                chunk = []
        f.write(b"".join(chunk))
    return events


def arm_state() -> bytes:
    """The LCM encoding of a 2-joint ARM_STATE at rest."""
    m = cdi.arm_state_t()
    m.num_joints = 2
    m.q = m.qd = m.theta = m.thetad = m.tau_motor = m.tau_elastic = [0.0, 0.0]
    return bytes(m.encode())


def write_log(path: str, size_bytes: int) -> int:
    """An lcm-logger-format log of ARM_STATE events with an authentication
    trailer (one signed datagram repeated is enough for the check's work per
    byte: the check without a key reads every trailer, verifies no tag)."""
    data = auth.Signer(auth.KeyRing(1, bytes(auth.KEY_BYTES)), "plant", session=1).sign("ARM_STATE", arm_state())
    return write_events(path, size_bytes, lambda: data)


def write_signed_log(path: str, size_bytes: int, keys: auth.KeyRing) -> int:
    """An lcm-logger-format log of ARM_STATE events, each a distinct datagram
    signed under `keys` (the next counter of one sender and session), as a
    run's log holds them: what the keyed check keeps per datagram shows."""
    signer = auth.Signer(keys, "plant", session=1)
    encoded = arm_state()
    return write_events(path, size_bytes, lambda: signer.sign("ARM_STATE", encoded))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(os.path.dirname(__file__), "..", "build"))
    ap.add_argument("--dir", default="/tmp/cdi-memory-bench")
    ap.add_argument("--max-rows", type=int, default=1000000)
    ap.add_argument("--log-gb", type=float, default=1.0)
    ap.add_argument("--keyed-log-gb", type=float, default=1.0)
    a = ap.parse_args()
    os.makedirs(a.dir, exist_ok=True)
    repo = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    print("command: .venv/bin/python bench/memory_bench.py " + " ".join(sys.argv[1:]), flush=True)
    key = os.path.join(a.dir, "bench.key")  # cdi-import signs every event with it
    if not os.path.exists(key):
        auth.write_key_file(key)
    print(f"{'cdi-import rows':>16} {'peak RSS [MiB]':>15} {'wall [s]':>9} {'B/row':>8}")
    rows = 10000
    while rows <= a.max_rows:
        csv = os.path.join(a.dir, f"rows{rows}.csv")
        write_csv(csv, rows)
        rc, rss, wall = peak_rss_kib(
            [
                os.path.join(a.build, "apps", "cdi-import"),
                csv,
                "--arm",
                os.path.join(repo, "config/arms/rigid_2link.yaml"),
                "--out",
                csv + ".lcm",
                "--key-file",
                key,
            ]
        )
        print(
            f"{rows:>16} {rss / 1024:>15.1f} {wall:>9.2f} {rss * 1024 / rows:>8.1f}" + ("" if rc == 0 else f" rc={rc}"),
            flush=True,
        )
        os.remove(csv)
        os.remove(csv + ".lcm")
        rows *= 10
    print(f"\n{'log check [MB]':>16} {'peak RSS [MiB]':>15} {'wall [s]':>9}")
    size = 1e7
    while size <= a.log_gb * 1e9 * 1.0001:
        log = os.path.join(a.dir, "big.lcm")
        write_log(log, int(size))
        rc, rss, wall = peak_rss_kib([os.path.join(a.build, "bench", "cdi-bench-log-check"), log])
        print(
            f"{os.path.getsize(log) / 1e6:>16.0f} {rss / 1024:>15.1f} {wall:>9.2f}" + ("" if rc == 0 else f" rc={rc}"),
            flush=True,
        )
        os.remove(log)
        size *= 10
    rc, rss, wall = peak_rss_kib([os.path.join(a.build, "bench", "cdi-bench-log-check"), "/dev/zero"])
    print(f"{'/dev/zero':>16} {rss / 1024:>15.1f} {wall:>9.2f} rc={rc} (refused: no sync word)")
    print(f"\n{'keyed check [MB]':>16} {'events':>10} {'peak RSS [MiB]':>15} {'wall [s]':>9}")
    keys = auth.load_key_file(key)
    size = 1e7
    while size <= a.keyed_log_gb * 1e9 * 1.0001:
        log = os.path.join(a.dir, "signed.lcm")
        events = write_signed_log(log, int(size), keys)
        rc, rss, wall = peak_rss_kib([os.path.join(a.build, "bench", "cdi-bench-log-check"), log, key])
        print(
            f"{os.path.getsize(log) / 1e6:>16.0f} {events:>10} {rss / 1024:>15.1f} {wall:>9.2f}"
            + ("" if rc == 0 else f" rc={rc}"),
            flush=True,
        )
        os.remove(log)
        size *= 10


if __name__ == "__main__":
    main()
