"""The golden bytes of tests/net/wire_test.cpp and auth_test.cpp (the keys)
are the independent encoder's
(tools/wire_golden.py, written from docs/wire-protocol.md with Python's struct
and hashlib): run it and compare, so that goldens regenerated from the C++
codec's own output (which would then pass whatever the codec does) fail here."""
import os
import re
import subprocess
import sys

SOURCE = os.environ.get("SPLITLOOP_SOURCE_DIR",
                        os.path.join(os.path.dirname(__file__), "..", ".."))


def tool_goldens():
    out = subprocess.run([sys.executable, os.path.join(SOURCE, "tools", "wire_golden.py")],
                         check=True, capture_output=True, text=True).stdout
    found = dict(re.findall(r"^(\w+) \(\d+ bytes\):\n  ([0-9a-f]+)$", out, re.M))
    assert found, "the encoder printed no golden bytes"
    return found


CPP_TESTS = ("wire_test.cpp", "auth_test.cpp")


def cpp_goldens():
    """Every hex string the C++ tests expect, each adjacent literal joined."""
    text = ""
    for name in CPP_TESTS:
        with open(os.path.join(SOURCE, "tests", "net", name)) as f:
            text += f.read()
    runs = re.findall(r'(?:"[0-9a-f]*"\s*)+', text)
    joined = ["".join(re.findall(r'"([0-9a-f]*)"', r)) for r in runs]
    return {h for h in joined if len(h) >= 32}


def test_every_golden_of_the_cpp_test_is_the_independent_encoders():
    tool = set(tool_goldens().values())
    for h in cpp_goldens():
        assert h in tool, f"{CPP_TESTS} expect bytes the encoder does not print: {h[:40]}..."


def test_every_message_the_encoder_prints_is_checked_by_the_cpp_test():
    cpp = cpp_goldens()
    for name, h in tool_goldens().items():
        assert h in cpp, f"{name}: tools/wire_golden.py prints bytes {CPP_TESTS} never check"
