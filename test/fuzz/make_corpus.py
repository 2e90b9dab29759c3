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
from collections.abc import Callable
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


def state(step: int, joints: int = 2, flexible: bool = False) -> Any:
    m = cdi.arm_state_t()
    m.utime, m.step, m.sim_time, m.control_period = step * 1000, step, step * 1e-3, 1e-3
    m.arm_kind, m.plant_mode, m.num_joints = m.FLEXIBLE if flexible else m.RIGID, m.PLANT_RUNNING, joints
    m.q = [0.1 * step] * joints
    m.qd = m.theta = m.thetad = m.tau_motor = m.tau_elastic = [0.2] * joints
    return m


# fuzz_yaml_configs' first byte: the reader, + SPATIAL for the Panda as the arm.
READERS = {
    "arms": 0,
    "observers": 1,
    "sensors": 2,
    "scenarios": 3,
    "threshold": 4,
    "faults": 5,
    "robots": 6,
    "sweeps": 7,
    "tracking": 8,
    "reaction": 9,
    "permissions": 10,
    "key": 11,
}
SPATIAL = 128


def yaml_pick(folder: str, name: str) -> int:
    """The reader (and arm) of a shipped config file."""
    if folder == "controllers":
        pick = READERS["reaction" if "reaction" in name else "tracking"]
        return pick | (SPATIAL if name.startswith("robot_") else 0)
    if folder == "security":
        return READERS["permissions"]
    return READERS[folder] | (SPATIAL if folder == "scenarios" and name.startswith("panda") else 0)


def csv_rows(header: list[str], rows: list[list[float]]) -> bytes:
    return ("\n".join([",".join(header)] + [",".join(f"{v:.6g}" for v in r) for r in rows]) + "\n").encode()


def spatial_csv(joints: int, flexible: bool, currents: Callable[[int], bool], force: bool, unit: str = "A") -> bytes:
    """A recording of a spatial arm: min 3 rows at 1 kHz, torques or currents."""
    numbers = range(1, joints + 1)
    header = ["t [s]"] + [f"q{j} [rad]" for j in numbers] + [f"qd{j} [rad/s]" for j in numbers]
    if flexible:
        header += [f"theta{j} [rad]" for j in numbers] + [f"thetad{j} [rad/s]" for j in numbers]
    header += [f"i{j} [{unit}]" if currents(j) else f"tau{j} [N*m]" for j in range(1, joints + 1)]
    if force:
        header += ["fx [N]", "fy [N]", "fz [N]"]
    rows = []
    for k in range(4):
        t = k * 1e-3
        q = [0.1 * j + 0.01 * k for j in range(joints)]
        row = [t] + q + [0.3] * joints
        if flexible:
            row += [x + 0.001 for x in q] + [0.3] * joints
        row += [(200 if unit == "mA" else 0.2) if currents(j) else 1.5 for j in range(1, joints + 1)]
        if force:
            row += [0, 3 if k == 2 else 0, 0]
        rows.append(row)
    return csv_rows(header, rows)


def main() -> None:
    for p in sorted(glob.glob(os.path.join("config", "*", "*.yaml"))):
        folder, name = os.path.basename(os.path.dirname(p)), os.path.basename(p)
        with open(p, "rb") as f:
            text = f.read()
        put("yaml_configs", f"{folder}_{name}", bytes([yaml_pick(folder, name)]) + text)
        if folder == "faults":
            put("fault_plan", name, text)
    put(
        "yaml_configs",
        "key_file",
        bytes([READERS["key"]])
        + b"# id key\n1 "
        + bytes(range(32)).hex().encode()
        + b"\n0 "
        + bytes(range(32, 64)).hex().encode()
        + b"\n",
    )
    put(
        "yaml_configs",
        "threshold.yaml",
        bytes([READERS["threshold"]])
        + b"""identity:
  detector: {kind: second_order, name: 'second_order', hash: '0123456789abcdef'}
  arm: {name: 'rigid_2link', kind: rigid, joints: 2, hash: '0123456789abcdef'}
  sensor: {name: 'ideal', hash: '0123456789abcdef'}
mode: widened
r0: [0.1, 0.2]
k4: [0.01, 0.02]
k5: [0.5, 0.4]
active_after: 1
""",
    )
    c = cdi.arm_command_t()
    c.utime, c.step, c.num_joints, c.tau = 1000, 1, 2, [0.5, -0.5]
    # fuzz_lcm_decode's first byte: the message type (bits 0-2), the receiver's
    # joints - 1 (bits 3-6), its kind (bit 7: flexible).
    for i, (m, sender, channel) in enumerate([(state(3), "plant", "ARM_STATE"), (c, "reaction", "ARM_COMMAND")]):
        put("lcm_decode", f"msg{i}", bytes([i | (1 << 3)]) + signed(sender, channel, m.encode()))
    c7 = cdi.arm_command_t()
    c7.utime, c7.step, c7.num_joints, c7.tau = 1000, 1, 7, [0.5, -0.5, 1, 2, 0, 0.1, -3]
    put("lcm_decode", "arm_state_7_joints", bytes([0 | (6 << 3)]) + signed("plant", "ARM_STATE", state(3, 7).encode()))
    put(
        "lcm_decode",
        "arm_state_7_joints_flexible",
        bytes([0 | (6 << 3) | 128]) + signed("plant", "ARM_STATE", state(3, 7, True).encode()),
    )
    put("lcm_decode", "arm_command_7_joints", bytes([1 | (6 << 3)]) + signed("reaction", "ARM_COMMAND", c7.encode()))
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
    # fuzz_csv_import's first byte: the arm (bits 0-1: rigid_2link, flexible_2link,
    # ur5, panda_flexible), currents (bit 2), per joint (bit 3), no force
    # point (bit 4), --ignore-column note (bit 5), --rate 100 (bit 6).
    rigid_2link, flexible_2link, ur5, panda_flexible, currents, per_joint, no_force, ignore, rate100 = (
        0,
        1,
        2,
        3,
        4,
        8,
        16,
        32,
        64,
    )
    put("csv_import", "rigid.csv", bytes([rigid_2link]) + ("\n".join(rows) + "\n").encode())
    put(
        "csv_import",
        "deg.csv",
        bytes([rigid_2link]) + b"t [ms],q1 [deg],q2 [deg],qd1 [deg/s],qd2 [deg/s],tau1 [Nm],tau2 [N.m]\n"
        b"0,1,2,3,4,5,6\n1,1.5,2,3,4,5,6\n2,2,2,3,4,5,6\n",
    )
    put(
        "csv_import",
        "rigid_currents_ignored_column_no_force.csv",
        bytes([rigid_2link | currents | no_force | ignore])
        + b"t [s],q1 [rad],q2 [rad],qd1 [rad/s],qd2 [rad/s],i1 [mA],tau2 [N*m],note\n"
        b"0,0.1,0.2,0,0,100,1,a\n0.001,0.1,0.2,0,0,120,1,b\n0.002,0.1,0.2,0,0,140,1,c\n",
    )
    put(
        "csv_import",
        "rigid_100hz_with_a_gap.csv",
        bytes([rigid_2link | rate100]) + b"t [s],q1 [rad],q2 [rad],qd1 [rad/s],qd2 [rad/s],tau1 [N*m],tau2 [N*m]\n"
        b"0,0,0,0,0,1,1\n0.01,0,0,0,0,1,1\n0.03,0,0,0,0,1,1\n0.04,0,0,0,0,1,1\n",
    )
    put(
        "csv_import",
        "flexible.csv",
        bytes([flexible_2link])
        + b"t [s],q1 [rad],q2 [rad],qd1 [rad/s],qd2 [rad/s],theta1 [rad],theta2 [rad],thetad1 [rad/s],"
        b"thetad2 [rad/s],tau1 [N*m],tau2 [N*m],fx [N],fy [N]\n"
        b"0,0.1,0.2,0,0,0.101,0.2,0,0,1,0.5,0,0\n0.001,0.1,0.2,0,0,0.101,0.2,0,0,1,0.5,2,1\n"
        b"0.002,0.1,0.2,0,0,0.101,0.2,0,0,1,0.5,0,0\n",
    )
    put(
        "csv_import",
        "ur5_currents_per_joint.csv",
        bytes([ur5 | currents | per_joint]) + spatial_csv(6, False, lambda j: True, True),
    )
    put(
        "csv_import",
        "ur5_currents_and_torques.csv",
        bytes([ur5 | currents]) + spatial_csv(6, False, lambda j: j > 3, False),
    )
    put("csv_import", "ur5_torques.csv", bytes([ur5]) + spatial_csv(6, False, lambda j: False, True))
    put("csv_import", "panda_flexible.csv", bytes([panda_flexible]) + spatial_csv(7, True, lambda j: False, True))
    put(
        "csv_import",
        "panda_flexible_currents_ma.csv",
        bytes([panda_flexible | currents | per_joint]) + spatial_csv(7, True, lambda j: j % 2 == 0, False, "mA"),
    )


if __name__ == "__main__":
    main()
