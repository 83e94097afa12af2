#!/usr/bin/env python3
"""Compares two results.json files (splitloop table2 / sweep) value by value.

    tools/compare_results.py BEFORE/results.json AFTER/results.json

Prints how many values are identical, every value that differs (wall-clock
timings, keys ending in wall_s or _s under "timing", are listed apart: they
measure the machine, not the results), and the keys only one side has.
Exits 1 if a computed value differs, 0 otherwise. Standard library only.
"""
import json
import sys


def is_timing(path):
    last = path.rsplit(".", 1)[-1]
    return last.endswith("wall_s") or path.startswith(".timing.")


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    try:
        before, after = (json.load(open(p)) for p in argv[1:])
    except (OSError, ValueError) as e:
        print(f"compare_results: {e}", file=sys.stderr)
        return 2
    same, differ, timing, only = 0, [], [], {"before": set(), "after": set()}

    def walk(a, b, path):
        nonlocal same
        if isinstance(a, dict) and isinstance(b, dict):
            for k in a.keys() | b.keys():
                p = f"{path}.{k}"
                if k not in b:
                    only["before"].add(p)
                elif k not in a:
                    only["after"].add(p)
                else:
                    walk(a[k], b[k], p)
        elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
            for x, y in zip(a, b):
                walk(x, y, path + "[]")
        elif a == b:
            same += 1
        else:
            (timing if is_timing(path) else differ).append((path, a, b))

    walk(before, after, "")
    print(f"identical values: {same}")
    print(f"different values: {len(differ)}")
    for p, a, b in differ[:50]:
        print(f"  {p}: {a!r} -> {b!r}")
    print(f"wall-clock timings (not compared): {len(timing)}")
    for side in ("before", "after"):
        keys = sorted(only[side])
        print(f"keys only {side}: {len(keys)}" + (": " + ", ".join(keys[:20]) if keys else ""))
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
