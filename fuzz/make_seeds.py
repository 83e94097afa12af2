#!/usr/bin/env python3
"""Writes the binary seed corpora of wire_fuzz and links_fuzz (run from the
repository root after a change to the protocol; the text corpora are plain
files). Datagrams are built by tools/wire_golden.py's encoder."""
import os
import struct
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tools"))
import wire_golden as w  # noqa: E402

psk = bytes(range(32))
robot, session = 1, 0x1122334455667788
nonce = bytes(range(16, 32))
sample = struct.pack("<qB", 1000000, 0) + struct.pack("<3d", 0.1, 0.2, 0.3) + struct.pack("<3d", 0, 0, 0)
term = struct.pack("<Qq", 1, 1000000) + struct.pack("<3d", 1.0, 2.0, 3.0)
grams = {
    "sample": w.datagram(w.SAMPLE, 3, robot, session, 1, 1, sample, psk),
    "model_term": w.datagram(w.MODEL_TERM, 3, robot, session, 1, 2, term, psk),
    "torque": w.datagram(w.TORQUE, 3, robot, session, 1, 3, term, psk),
    "hello": w.datagram(w.HELLO, 3, robot, 0, 1, 4, struct.pack("<BI", 2, 1000) + nonce + bytes(16), psk),
    "cookie": w.datagram(w.COOKIE, 3, robot, 0, 1, 5, nonce + bytes(16), psk),
    "welcome": w.datagram(w.WELCOME, 3, robot, session, 1, 6, nonce + bytes(16), psk),
    "reject": w.datagram(w.REJECT, 3, robot, 0, 1, 7, struct.pack("<BII", 3, 1, 2) + nonce, psk),
    "hello_v1": w.datagram(w.HELLO, 3, robot, 0, 1, 8, struct.pack("<BI", 2, 1000) + nonce, psk, version=1),
    "goal": w.datagram(w.GOAL, 3, robot, 0xC0FFEE, 1, 10,
                       struct.pack("<BBd", 1, 0, 0.0) + struct.pack("<3d", 0.1, 0.2, 0.3), psk),
    "goal_status": w.datagram(w.GOAL_STATUS, 3, robot, 0xC0FFEE, 1, 11,
                              struct.pack("<BBIdd", 0, 6, 0, 1.0, 1.0) + bytes(48), psk),
    "untagged_sample": w.datagram(w.SAMPLE, 3, robot, session, 1, 9, sample),
}
root = os.path.join(os.path.dirname(__file__), "corpus")
for name, d in grams.items():
    for mode in (0, 1, 3):
        with open(os.path.join(root, "wire_fuzz", f"{name}_{mode}"), "wb") as f:
            f.write(bytes([mode]) + d)
# links: records [to][how][len][bytes], datagrams of at most 255 bytes
for name, d in grams.items():
    to = 1 if name in ("model_term", "torque", "cookie", "welcome", "reject") else 0
    with open(os.path.join(root, "links_fuzz", name), "wb") as f:
        f.write(bytes([to, 3, len(d)]) + d + bytes([to, 1, len(d)]) + d)
# goals: records [how][len][bytes]: a move, a query, a stop, re-tagged and stamped now
def goal(seq, kind, q):
    return w.datagram(w.GOAL, 3, robot, 0xC0FFEE, seq, 0,
                      struct.pack("<BBd", kind, 0, 0.0) + struct.pack("<3d", *q), psk)
os.makedirs(os.path.join(root, "goals_fuzz"), exist_ok=True)
for name, recs in {"move_query_stop": [(3, goal(1, 1, (0.3, -0.2, 0.1))), (7, goal(2, 3, (0, 0, 0))),
                                       (3, goal(3, 2, (0, 0, 0)))],
                   "preempt": [(3, goal(1, 1, (1.0, 1.0, 1.0))), (3, goal(2, 1, (-1.0, 0.5, 0.0)))],
                   "stream": [(3 | (1 << 2), goal(k, 4, (0.01 * k, -0.01 * k, 0.005 * k))) for k in range(1, 9)],
                   "replay_stale": [(3, goal(1, 1, (0.2, 0.2, 0.2))), (3, goal(1, 1, (0.2, 0.2, 0.2))),
                                    (1, goal(2, 1, (0.1, 0.1, 0.1)))]}.items():
    with open(os.path.join(root, "goals_fuzz", name), "wb") as f:
        for how, d in recs:
            f.write(bytes([how, len(d)]) + d)


# trajectories: records [step][picks][points][flags] then per point
# [time hi (bit 7: absolute)][time lo][3 x position u16 (x 1e-4 rad, 32768 = 0)][3 x velocity u8 if flags & 1]
def traj_point(t_ms, q, v=None):
    rec = bytes([(t_ms >> 8) & 0x7f, t_ms & 0xff])
    for x in q:
        raw = int(round(x * 1e4)) + 32768
        rec += bytes([raw >> 8, raw & 0xff])
    if v is not None:
        rec += bytes([int(round(x / 0.02)) + 128 for x in v])
    return rec
os.makedirs(os.path.join(root, "trajectory_fuzz"), exist_ok=True)
for name, recs in {
        "two_points": [(100, 0, [(1000, (0.1, -0.2, 0.15)), (1000, (0.25, -0.05, 0.0))], 0)],
        "velocities_replace": [(40, 0, [(800, (0.2, 0.1, 0.0), (0.1, 0.0, -0.1)), (900, (0.3, 0.2, -0.1), (0, 0, 0))], 1),
                               (150, 0, [(500, (-0.1, 0.0, 0.1))], 8)],
        "unknown_joint": [(10, (3 << 6) | 3, [(1000, (0.0, 0.0, 0.0))], 0)],
        "too_fast": [(50, 0, [(10, (1.5, -1.0, 1.0)), (10, (-1.5, 1.0, -1.0))], 0)]}.items():
    with open(os.path.join(root, "trajectory_fuzz", name), "wb") as f:
        for step, picks, points, flags in recs:
            f.write(bytes([step, picks, len(points), flags]))
            for p in points:
                f.write(traj_point(*p) if flags & 1 else traj_point(p[0], p[1]))
