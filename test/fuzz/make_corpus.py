"""Writes the fuzz targets' seed corpus (test/fuzz/corpus/<target>/) from
the shipped configs and a few valid messages, logs and CSV rows; datagrams
and log events are signed with the fuzz key (fuzz_support.h: id 1, bytes
0..31) by the sender the permission table allows on their channel. Run once
from the repository root with the build's message types on the path:
    PYTHONPATH=python .venv/bin/python test/fuzz/make_corpus.py
"""
import glob
import math
import os
import struct
import sys
from typing import Any

sys.path.insert(0, "python")
from cdi_tools import auth, paths  # noqa: E402,F401  (paths puts the message types on sys.path)

import cdi  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
KEYS = auth.KeyRing(1, bytes(range(auth.KEY_BYTES)))


def signed(sender: str, channel: str, encoded: bytes) -> bytes:
    return auth.Signer(KEYS, sender, session=1).sign(channel, encoded, counter=1)


def put(target: str, name: str, data: bytes) -> None:
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def state(step: int, joints: int = 2) -> Any:
    m = cdi.arm_state_t()
    m.utime, m.step, m.sim_time, m.control_period = step * 1000, step, step * 1e-3, 1e-3
    m.arm_kind, m.plant_mode, m.num_joints = m.RIGID, m.PLANT_RUNNING, joints
    m.q = [0.1 * step] * joints
    m.qd = m.theta = m.thetad = m.tau_motor = m.tau_elastic = [0.2] * joints
    return m


def main() -> None:
    readers = {"arms": 0, "observers": 1, "sensors": 2, "scenarios": 3, "faults": 5}
    for folder, pick in readers.items():
        for p in sorted(glob.glob(os.path.join("config", folder, "*.yaml"))):
            with open(p, "rb") as f:
                text = f.read()
            put("yaml_configs", f"{folder}_{os.path.basename(p)}", bytes([pick]) + text)
            if folder == "faults":
                put("fault_plan", os.path.basename(p), text)
    put("yaml_configs", "threshold.yaml", bytes([4]) + b"""identity:
  detector: {kind: second_order, name: 'second_order', hash: '0123456789abcdef'}
  arm: {name: 'rigid_2link', kind: rigid, joints: 2, hash: '0123456789abcdef'}
  sensor: {name: 'ideal', hash: '0123456789abcdef'}
mode: widened
r0: [0.1, 0.2]
k4: [0.01, 0.02]
k5: [0.5, 0.4]
active_after: 1
""")
    c = cdi.arm_command_t()
    c.utime, c.step, c.num_joints, c.tau = 1000, 1, 2, [0.5, -0.5]
    for i, (m, sender, channel) in enumerate([(state(3), "plant", "ARM_STATE"), (c, "reaction", "ARM_COMMAND")]):
        put("lcm_decode", f"msg{i}", bytes([i]) + signed(sender, channel, m.encode()))
    h = cdi.health_t()
    h.process = "plant"
    put("lcm_decode", "health", bytes([6]) + signed("plant", "HEALTH", h.encode()))
    events = b""
    plant = auth.Signer(KEYS, "plant", session=1)
    for k in range(3):
        data = plant.sign("ARM_STATE", state(k).encode())
        events += struct.pack(">IqqII", 0xEDA1DA01, k, k * 1000, 9, len(data)) + b"ARM_STATE" + data
    put("log_check", "three_states.lcm", events)
    put("log_check", "truncated.lcm", events[:-7])
    rows = ["# a recording", "t [s],q1 [rad],q2 [rad],qd1 [rad/s],qd2 [rad/s],tau1 [N*m],tau2 [N*m],fx [N],fy [N]"]
    for k in range(5):
        t = k * 1e-3
        rows.append(f"{t},{math.sin(t)},{math.cos(t)},0.5,-0.3,1,0.5,{2 if k == 3 else 0},0")
    put("csv_import", "rigid.csv", ("\n".join(rows) + "\n").encode())
    put("csv_import", "deg.csv", b"t [ms],q1 [deg],q2 [deg],qd1 [deg/s],qd2 [deg/s],tau1 [Nm],tau2 [N.m]\n"
                                 b"0,1,2,3,4,5,6\n1,1.5,2,3,4,5,6\n2,2,2,3,4,5,6\n")


if __name__ == "__main__":
    main()
