#!/usr/bin/env python3
"""Lengths of the C++ functions in the given folders (definitions at
namespace or class level; a lambda counts with the function it is in).

    tools/function_lengths.py src apps              # the longest 20
    tools/function_lengths.py --max 120 src apps    # fails naming each one longer

The house rule (docs/design.md, "Where to make a change"): no function in
src/ or apps/ longer than 120 lines. CTest runs the check (house.function_lengths).
"""
import argparse
import os
import re
import sys

KEYWORDS = re.compile(r"\b(namespace|class|struct|union|enum)\b")


def strip(text):
    """The text with comments, string and character literals blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            end = text.find(")" + (m.group(1) if m else "") + '"', i)
            j = n if end < 0 else end + len(m.group(1) if m else "") + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "'" and i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum():
            out.append(c)  # a digit separator (1'000'000), not a character literal
            i += 1
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (min(j, n - 1) - i + 1))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    """(name, first line, length) of each function defined in the file."""
    text = strip(open(path, encoding="utf-8", errors="replace").read())
    stack = []  # per open brace: "scope" (namespace, class, ...), "function" or "block"
    head_start = 0  # where the text before the next brace begins
    line = 1
    found = []
    for i, c in enumerate(text):
        if c == "\n":
            line += 1
        elif c in ";":
            if not stack or stack[-1] == "scope":
                head_start = i + 1
        elif c == "{":
            head = text[head_start:i]
            inside_function = any(k != "scope" for k in stack)
            if inside_function:
                stack.append("block")
            elif KEYWORDS.search(head) and "(" not in head.split("{")[-1].split("=")[0]:
                stack.append("scope")
            elif ")" in head and not re.search(r"=\s*$", head.strip()):
                m = re.search(r"([~\w:<>]+)\s*\(", head)
                name = m.group(1) if m else "?"
                stack.append(("function", name, line))
            else:
                stack.append("block")
            head_start = i + 1
        elif c == "}":
            if stack:
                top = stack.pop()
                if isinstance(top, tuple):
                    found.append((top[1], top[2], line - top[2] + 1))
            if not stack or stack[-1] == "scope":
                head_start = i + 1
    return found


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--max", type=int, default=0, help="fail when a function is longer")
    p.add_argument("--top", type=int, default=20)
    p.add_argument("folders", nargs="+")
    a = p.parse_args()
    rows = []
    for folder in a.folders:
        for root, _, files in os.walk(folder):
            for f in sorted(files):
                if f.endswith((".cpp", ".hpp", ".h", ".cc")):
                    path = os.path.join(root, f)
                    rows += [(length, path, first, name) for name, first, length in functions(path)]
    rows.sort(reverse=True)
    if a.max:
        over = [r for r in rows if r[0] > a.max]
        for length, path, first, name in over:
            print(f"{path}:{first}: {name} is {length} lines (at most {a.max})")
        print(f"{len(rows)} functions, {len(over)} longer than {a.max} lines")
        return 1 if over else 0
    for length, path, first, name in rows[: a.top]:
        print(f"{length:5d}  {path}:{first}  {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
