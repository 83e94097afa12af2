#!/usr/bin/env python3
"""An independent encoder of splitloop's wire protocol, version 2, written
from docs/wire-protocol.md with Python's struct and hashlib.blake2b (the same
keyed BLAKE2b as libsodium's crypto_generichash). It prints the golden bytes
that tests/net/wire_test.cpp checks the C++ codec against; run it to
regenerate them after a change to the document."""
import hashlib
import struct

MAGIC, VERSION = 0x544C5053, 2
# the message types, one per line (tests/net/message_types_test.cpp reads them)
HELLO = 1
WELCOME = 2
REJECT = 3
SAMPLE = 4
MODEL_TERM = 5
TORQUE = 6
COOKIE = 7
GOAL = 8
GOAL_STATUS = 9


def tag(key, data):
    return hashlib.blake2b(data, digest_size=16, key=key).digest()


def header(version, mtype, joints, robot, session, seq, send_time, tagged):
    return struct.pack("<IBBBBIQQq", MAGIC, version, mtype, 1 if tagged else 0, joints, robot,
                       session, seq, send_time)


def datagram(mtype, joints, robot, session, seq, send_time, payload, key=None, version=VERSION):
    body = header(version, mtype, joints, robot, session, seq, send_time, key is not None) + payload
    return body + (tag(key, body) if key is not None else b"")


def hello_key(psk, robot):
    return hashlib.blake2b(b"splitloop-v1-hello\0" + struct.pack("<I", robot) + b"\0",
                           digest_size=32, key=psk).digest()


def session_key(psk, robot, rc_nonce, mc_nonce, session):
    ctx = b"splitloop-v1-session\0" + struct.pack("<I", robot) + rc_nonce + mc_nonce + \
        struct.pack("<Q", session)
    return hashlib.blake2b(ctx, digest_size=32, key=psk).digest()


def goal_key(commander_key, robot):
    return hashlib.blake2b(b"splitloop-v1-goal\0" + struct.pack("<I", robot) + b"\0",
                           digest_size=32, key=commander_key).digest()


def main():
    psk = bytes(range(32))
    session, robot = 0x0102030405060708, 7
    sample = struct.pack("<qB", 1000000, 0) + struct.pack("<3d", 0.5, -1.25, 2.0) + \
        struct.pack("<3d", 0.0, 1.5, -3.0)
    model_term = struct.pack("<Qq", 41, 999000) + struct.pack("<3d", 10.0, -20.5, 0.125)
    nonce = bytes(range(16, 32))
    cookie = bytes(range(0xA0, 0xB0))
    mc_nonce = bytes(range(0x40, 0x50))
    hello = struct.pack("<BI", 2, 1000) + nonce + cookie

    out = {
        "sample_without_key": datagram(SAMPLE, 3, robot, session, 42, 1234567890123, sample),
        "sample_with_key": datagram(SAMPLE, 3, robot, session, 42, 1234567890123, sample, psk),
        "model_term_with_key": datagram(MODEL_TERM, 3, robot, session, 43, -5, model_term, psk),
        "hello_with_cookie": datagram(HELLO, 3, robot, 0, 1, 77, hello, hello_key(psk, robot)),
        "cookie": datagram(COOKIE, 3, robot, 0, 1, 78, nonce + cookie, hello_key(psk, robot)),
        "welcome": datagram(WELCOME, 3, robot, session, 1, 79, nonce + mc_nonce,
                            session_key(psk, robot, nonce, mc_nonce, session)),
        "reject_placement": datagram(REJECT, 3, robot, 0, 1, 80,
                                     struct.pack("<BII", 3, 1, 2) + nonce, hello_key(psk, robot)),
        "reject_v1_version": datagram(REJECT, 3, robot, 0, 1, 81, struct.pack("<BII", 1, 2, 1),
                                      hello_key(psk, robot)),
        # kind 1 (move), reserved 0, min duration 2.5 s, q; session = the commander's id,
        # send time = its CLOCK_REALTIME [ns]
        "goal_move": datagram(GOAL, 3, robot, 0xC0FFEE, 5, 1766390400000000000,
                              struct.pack("<BBd", 1, 0, 2.5) + struct.pack("<3d", 0.5, -1.0, 0.25),
                              goal_key(psk, robot)),
        # verdict 0 (accepted), state 6 (moving, commanded), detail 0, duration, remaining,
        # q, q_ref; the GOAL's session and sequence echoed
        "goal_status": datagram(GOAL_STATUS, 3, robot, 0xC0FFEE, 5, 1766390400001000000,
                                struct.pack("<BBIdd", 0, 6, 0, 2.5, 2.5) +
                                struct.pack("<3d", 0.0, 0.0, 0.0) + struct.pack("<3d", 0.0, 0.0, 0.0),
                                goal_key(psk, robot)),
        "hello_key": hello_key(psk, robot),
        "session_key": session_key(psk, robot, nonce, mc_nonce, session),
        "goal_key": goal_key(psk, robot),
    }
    for name, data in out.items():
        print(f"{name} ({len(data)} bytes):\n  {data.hex()}")


if __name__ == "__main__":
    main()
