#!/usr/bin/env python3
"""The house's rules that a file can be checked against, one subcommand each
(CTest runs every one as house.<name>; docs/design.md, "Where to make a
change"):

    tools/house.py files [--max 500]   no source file (C++, Python) over 500 lines
    tools/house.py format              no C++ file clang-format would change
    tools/house.py docs                every path and header README.md and
                                       docs/ name exists; the module tables
                                       list exactly the CMake modules; the
                                       examples' .pc list is every module's;
                                       the module graphs drawn are CMake's
    tools/house.py deps                every module another module's code
                                       includes is among its declared CMake
                                       dependencies (transitively)

Each prints what it found and exits 1 on any finding, naming the file and line.
(Function lengths: tools/function_lengths.py.)
"""
import argparse
import os
import re
import subprocess
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
SOURCE_DIRS = ["src", "include", "apps", "python"]
CPP = (".cpp", ".hpp", ".h")


def tracked(*patterns):
    """The repository's files matching patterns (git's list; without a git
    checkout, every file under the root)."""
    try:
        out = subprocess.run(["git", "-C", ROOT, "ls-files", "--cached", "--others", "--exclude-standard", "--", *patterns], capture_output=True,
                             text=True, check=True).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        import fnmatch
        out = [os.path.relpath(os.path.join(b, n), ROOT) for b, dirs, names in os.walk(ROOT)
               for n in names if not b.startswith(os.path.join(ROOT, "build"))
               and any(fnmatch.fnmatch(n, p) for p in patterns)]
    return [f for f in out if os.path.exists(os.path.join(ROOT, f))]


def clang_format():
    """clang-format 14, the version .clang-format was applied with."""
    import shutil
    for name in ("clang-format-14", "clang-format"):
        if shutil.which(name):
            return name
    sys.exit("house format: clang-format-14 not found (scripts/setup installs it)")


def source_files(dirs, endings=CPP):
    files = []
    for d in dirs:
        for base, _, names in os.walk(os.path.join(ROOT, d)):
            files += [os.path.relpath(os.path.join(base, n), ROOT) for n in names
                      if n.endswith(endings)]
    return sorted(files)


# every folder that holds code, the tests' and the tools' as much as the library's
ALL_CODE_DIRS = SOURCE_DIRS + ["tests", "bench", "fuzz", "examples", "tools", "plots", "scripts"]


def check_files(args):
    found = []
    files = source_files(ALL_CODE_DIRS, CPP + (".py",))
    for f in files:
        with open(os.path.join(ROOT, f), encoding="utf-8") as fh:
            n = sum(1 for _ in fh)
        if n > args.max:
            found.append(f"{f}: {n} lines, more than {args.max}")
    return found, f"{len(files)} source files"


def check_format(_):
    files = [f for f in tracked("*.cpp", "*.hpp", "*.h")]
    found = []
    tool = clang_format()
    # one run over every file: clang-format names each file it would change
    r = subprocess.run([tool, "--dry-run", "--Werror", *files], cwd=ROOT, capture_output=True,
                       text=True)
    seen = set()
    for line in r.stderr.splitlines():
        m = re.match(r"^(\S+?):(\d+):\d+: (?:error|warning): (.*)$", line)
        if m and m.group(1) not in seen:
            seen.add(m.group(1))
            found.append(f"{m.group(1)}:{m.group(2)}: clang-format would change it ({m.group(3)})")
    if r.returncode != 0 and not found:
        found.append(f"clang-format failed: {r.stderr.strip()[:300]}")
    return found, f"{len(files)} C++ files"


# ---------------------------------------------------------------- modules

def cmake_modules():
    """{module: [declared splitloop deps]} from src/CMakeLists.txt, in order."""
    with open(os.path.join(ROOT, "src", "CMakeLists.txt"), encoding="utf-8") as fh:
        text = fh.read()
    mods = {}
    for m in re.finditer(r"add_library\(splitloop_(\w+) INTERFACE\)", text):
        if m.group(1) != "all":
            mods[m.group(1)] = []
    for m in re.finditer(r"target_link_libraries\(splitloop_(\w+) INTERFACE([^)]*)\)", text):
        if m.group(1) in mods:
            mods[m.group(1)] = re.findall(r"splitloop::(\w+)", m.group(2))
    for m in re.finditer(r"splitloop_module\((\w+)(.*?)\)", text, re.S):
        deps = re.search(r"\bDEPS\b(.*?)(?:\bPRIVATE_DEPS\b|\bPACKAGE\b|\bPC_REQUIRES\b|\bPC_LIBS\b|$)",
                         m.group(2), re.S)
        mods[m.group(1)] = re.findall(r"splitloop::(\w+)", deps.group(1)) if deps else []
    # an optional dependency added where its option is on (scenario -> mujoco)
    for m in re.finditer(r"target_link_libraries\(splitloop_(\w+) PUBLIC([^)]*)\)", text):
        if m.group(1) in mods:
            mods[m.group(1)] += re.findall(r"splitloop::(\w+)", m.group(2))
    return mods


def closure(mods, name, seen=None):
    seen = set() if seen is None else seen
    for d in mods.get(name, []):
        if d not in seen:
            seen.add(d)
            closure(mods, d, seen)
    return seen


def check_deps(_):
    mods = cmake_modules()
    found = []
    include = re.compile(r'^\s*#\s*include\s+"splitloop/(\w+)/')
    count = 0
    for mod in mods:
        allowed = closure(mods, mod) | {mod}
        for d in (os.path.join("src", mod), os.path.join("include", "splitloop", mod)):
            for f in source_files([d]):
                count += 1
                with open(os.path.join(ROOT, f), encoding="utf-8") as fh:
                    for line_no, line in enumerate(fh, 1):
                        m = include.match(line)
                        if m and m.group(1) in mods and m.group(1) not in allowed:
                            found.append(f"{f}:{line_no}: module {mod} includes {m.group(1)}, "
                                         f"which its CMake dependencies ({', '.join(mods[mod]) or 'none'}) "
                                         f"do not bring: add splitloop::{m.group(1)} to its DEPS "
                                         "(src/CMakeLists.txt)")
    return found, f"{len(mods)} modules, {count} files"


# ---------------------------------------------------------------- docs

PATH_PREFIXES = ("src/", "include/", "apps/", "tests/", "bench/", "docs/", "config/", "tools/",
                 "scripts/", "examples/", "plots/", "fuzz/", "python/", "cmake/", ".ci/")
TOKEN = re.compile(r"[`(\[\s\"']((?:\.\./)?[\w./+-]+)")


def doc_files():
    return ["README.md"] + sorted(os.path.join("docs", f) for f in os.listdir(os.path.join(ROOT, "docs"))
                                  if f.endswith(".md")) + \
        sorted(f for f in tracked("*README.md") if f != "README.md")


HEADER = re.compile(r"^\w+/\w+\.(?:hpp|h)$")  # <module>/<file>.hpp


def named_paths(doc, text):
    """(line, candidates, token) of every repository path and header the
    document names: the token exists if any candidate does."""
    base = os.path.dirname(doc)
    out = []
    for line_no, line in enumerate(text.splitlines(), 1):
        for m in re.finditer(r"\]\(([^)#\s]+)", line):  # markdown links
            target = m.group(1)
            if "://" in target or target.startswith("mailto:"):
                continue
            out.append((line_no, [os.path.normpath(os.path.join(base, target))], target))
        for m in TOKEN.finditer(" " + line):
            token = m.group(1).rstrip(".,:;")
            if token.startswith("splitloop/") and token.endswith(".hpp"):
                out.append((line_no, [os.path.join("include", token)], token))
            elif HEADER.match(token):  # a module's header named by its folder
                out.append((line_no, [os.path.join("include", "splitloop", token),
                                      os.path.join("src", token)], token))
            elif token.startswith(PATH_PREFIXES) and "/" in token:
                path = os.path.normpath(token.split(":")[0])
                if re.search(r"[*<>{}]|\.\.\.|\bDIR\b|\bOUT\b|\bNAME\b|_K\b|_N\b", path):
                    continue  # a pattern or a placeholder, not a file
                # a program built from path.cpp; a folder or file named by its start
                out.append((line_no, [path, os.path.join(base, path), path + ".cpp", path + ".py",
                                      path + "*" if re.search(r"[_0-9]$", path) else path], token))
    return out


def exists(candidate):
    if candidate.endswith("*"):
        folder, start = os.path.split(candidate[:-1])
        full = os.path.join(ROOT, folder)
        return os.path.isdir(full) and any(n.startswith(start) for n in os.listdir(full))
    return os.path.exists(os.path.join(ROOT, candidate))


def comment_references():
    """(file, line, candidates, token) of the docs and headers the code's
    comments name (`// ... (docs/safety.md)`, `(experiment/init.hpp)`)."""
    out = []
    for f in source_files(SOURCE_DIRS):
        with open(os.path.join(ROOT, f), encoding="utf-8") as fh:
            for line_no, line in enumerate(fh, 1):
                at = line.find("//")
                if at < 0:
                    continue
                for m in re.finditer(r"\b((?:docs|tools|scripts)/[\w./-]+\.\w+|\w+/\w+\.hpp)\b",
                                     line[at:]):
                    token = m.group(1)
                    cands = [token] if "/" in token and not HEADER.match(token) else \
                        [os.path.join("include", "splitloop", token), os.path.join("src", token),
                         os.path.join("include", token), token]
                    out.append((f, line_no, cands, token))
    return out


def module_table_names(text):
    """The first column of each table whose header's first cell is `module`."""
    names, in_table = [], False
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else []
        if cells and cells[0] == "module":
            in_table, names = True, names + [None]
            continue
        if in_table and cells:
            if set(cells[0]) <= set("-: "):
                continue
            m = re.match(r"`(\w+)`", cells[0])
            if m:
                names.append(m.group(1))
        elif in_table:
            in_table = False
    tables, current = [], None
    for n in names:
        if n is None:
            current = []
            tables.append(current)
        else:
            current.append(n)
    return tables


def drawn_layers(text):
    """{module: (layer, [deps])} of README's layered drawing: lines
    `N  mod(dep dep)   mod(dep [optional])` in a ```text block."""
    out = {}
    for block in re.findall(r"```text\n(.*?)```", text, re.S):
        for line in block.splitlines():
            m = re.match(r"^(\d+)\s+(.*)$", line)
            if not m:
                continue
            for name, deps in re.findall(r"(\w+)(?:\(([^)]*)\))?", m.group(2)):
                out[name] = (int(m.group(1)), re.findall(r"\w+", deps))
    return out


def check_graphs(mods):
    """README's layered drawing, design.md's mermaid graph and its table's
    "depends on" column: each module's direct dependencies, as CMake has them."""
    found = []
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as fh:
        layers = drawn_layers(fh.read())
    for mod, deps in mods.items():
        if mod not in layers:
            found.append(f"README.md: the module graph does not draw {mod}")
            continue
        layer, drawn = layers[mod]
        if set(drawn) != set(deps):
            found.append(f"README.md: the module graph gives {mod} the dependencies {sorted(drawn)}, "
                         f"CMake {sorted(deps)}")
        for d in drawn:
            if d in layers and layers[d][0] >= layer:
                found.append(f"README.md: the module graph puts {mod} (layer {layer}) on or below "
                             f"its dependency {d} (layer {layers[d][0]})")
    for extra in set(layers) - set(mods):
        found.append(f"README.md: the module graph draws {extra}, which CMake does not build")
    design = os.path.join("docs", "design.md")
    with open(os.path.join(ROOT, design), encoding="utf-8") as fh:
        text = fh.read()
    edges = {}
    for block in re.findall(r"```mermaid\n(.*?)```", text, re.S):
        for a, b in re.findall(r"^\s*(\w+)\s*-\.?->\s*(\w+)", block, re.M):
            edges.setdefault(a, set()).add(b)
    for mod, deps in mods.items():
        if edges.get(mod, set()) != set(deps):
            found.append(f"{design}: the graph's arrows from {mod} go to "
                         f"{sorted(edges.get(mod, set()))}, CMake's to {sorted(deps)}")
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else []
        m = re.match(r"`(\w+)`", cells[0]) if len(cells) == 3 else None
        if m and m.group(1) in mods:
            named = {w for w in re.findall(r"\b(\w+)\b", cells[2]) if w in mods}
            if named != set(mods[m.group(1)]):
                found.append(f"{design}: the table says {m.group(1)} depends on {sorted(named)}, "
                             f"CMake on {sorted(mods[m.group(1)])}")
    return found


def check_docs(_):
    found = []
    count = 0
    for doc in doc_files():
        with open(os.path.join(ROOT, doc), encoding="utf-8") as fh:
            text = fh.read()
        for line_no, candidates, token in named_paths(doc, text):
            count += 1
            if not any(exists(c) for c in candidates):
                found.append(f"{doc}:{line_no}: names '{token}', which the repository does not have")
    for f, line_no, candidates, token in comment_references():
        count += 1
        if not any(exists(c) for c in candidates):
            found.append(f"{f}:{line_no}: its comment names '{token}', which the repository does "
                         "not have")
    mods = set(cmake_modules())
    for doc in ("README.md", os.path.join("docs", "design.md")):
        with open(os.path.join(ROOT, doc), encoding="utf-8") as fh:
            tables = module_table_names(fh.read())
        if not tables:
            found.append(f"{doc}: no module table (a table whose first column is `module`)")
        for t in tables:
            if set(t) != mods:
                found.append(f"{doc}: its module table lists {sorted(set(t) - mods) or 'nothing'} "
                             f"the CMake list does not and misses {sorted(mods - set(t)) or 'nothing'}")
    found += check_graphs(cmake_modules())
    ex = os.path.join("examples", "README.md")
    with open(os.path.join(ROOT, ex), encoding="utf-8") as fh:
        pcs = set(re.findall(r"splitloop-(\w+)\.pc", fh.read()))
    if pcs != mods:
        found.append(f"{ex}: its .pc files list {sorted(pcs - mods) or 'nothing'} that no module "
                     f"installs and misses {sorted(mods - pcs) or 'nothing'}")
    return found, f"{len(doc_files())} documents, {count} paths named"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="check", required=True)
    f = sub.add_parser("files")
    f.add_argument("--max", type=int, default=500)
    sub.add_parser("format")
    sub.add_parser("docs")
    sub.add_parser("deps")
    args = p.parse_args()
    found, what = {"files": check_files, "format": check_format, "docs": check_docs,
                   "deps": check_deps}[args.check](args)
    for line in found:
        print(line)
    print(f"house {args.check}: {what}, {len(found)} found")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
