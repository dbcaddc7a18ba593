#!/usr/bin/env python3
"""Checks that every #include of the project's code points the way the
layout allows (README "Layout"): the core below the database, the database
below the server, the API below the HTTP side, the app above both, the
command line on top; heavy libraries only where DESIGN.md section 3 lets
them in. Prints each include that breaks a rule, with its file and line,
and exits 1 if there is one.

Usage: check_layers.py [SOURCE_DIR]
"""
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')

# (where the including file is, what it may not include, why). "where" is a
# path prefix of the file; "what" a prefix of the included path.
FORBIDDEN = [
    ("robot/", ["server/", "db/", "cli/"], "the core knows no server, database or command line"),
    ("robot/", ["boost/beast", "boost/asio", "sqlite3.h", "nlohmann/"],
     "the core never includes Beast, Asio, SQLite or JSON"),
    ("db/", ["server/", "cli/", "boost/beast", "boost/asio"],
     "the database layer knows no server or command line"),
    ("server/api/", ["server/http/", "server/app", "cli/"],
     "the API answers requests; the HTTP side calls it, not the other way"),
    ("server/http/", ["server/app", "cli/"], "the HTTP side knows no app wiring"),
    ("server/app", ["cli/"], "the app knows no command line"),
]

# Libraries allowed only in these places (file path prefixes; a trailing
# ".cpp" means: only in the .cpp files there, never a header).
ONLY_IN = [
    ("pcl/", ["robot/perception/*.cpp", "robot/sim/*.cpp"], "PCL stays in perception and the twin"),
    ("opencv2/", ["robot/perception/*.cpp", "robot/sim/*.cpp", "robot/mapping/*.cpp"],
     "OpenCV stays in perception, the twin and the mapping .cpp files"),
    ("ompl/", ["robot/planning/*.cpp"], "OMPL stays in the planning .cpp files"),
    ("openssl/ssl", ["server/http/*.cpp"], "OpenSSL's TLS stays in the HTTP side's .cpp files"),
    ("boost/beast/ssl", ["server/http/"], "TLS is the HTTP side's"),
    ("boost/asio/ssl", ["server/http/"], "TLS is the HTTP side's"),
    ("boost/beast", ["server/"], "Beast stays in server/"),
    ("sqlite3.h", ["db/"], "SQLite stays in db/"),
    ("robot/sim/", ["robot/sim/", "robot/bench/", "robot/config/",
                    "robot/runtime/localization_benchmark", "robot/runtime/registration_benchmark",
                    "server/", "cli/"],
     "the core never sees the twin's truth: only the twin, its config, the benchmark "
     "harnesses and the app that builds it include robot/sim"),
]

# The same for linking: the targets of robot/CMakeLists.txt that may link
# the twin (we_sim; we_sim_faults is the fault schedule's types alone).
SIM_LINKERS = {"we_sim", "we_config", "we_benchmarks"}
LIBRARY = re.compile(r"we_library\(\s*(\w+)([^)]*)\)", re.S)

ROOTS = ["robot", "db", "server", "cli"]


def allowed(rel, patterns):
    for p in patterns:
        if p.endswith("*.cpp"):
            if rel.startswith(p[:-5]) and rel.endswith(".cpp"):
                return True
        elif rel.startswith(p):
            return True
    return False


def check(root):
    problems = []
    files = 0
    for top in ROOTS:
        for path in sorted((root / top).rglob("*")):
            if path.suffix not in (".hpp", ".cpp", ".h", ".in"):
                continue
            files += 1
            rel = path.relative_to(root).as_posix()
            for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                inc = m.group(2)
                for where, what, why in FORBIDDEN:
                    if rel.startswith(where) and any(inc.startswith(w) for w in what):
                        problems.append(f"{rel}:{n}: includes {inc}: {why}")
                for lib, places, why in ONLY_IN:
                    if inc.startswith(lib) and not allowed(rel, places):
                        problems.append(f"{rel}:{n}: includes {inc}: {why}")
    return files, problems


def check_links(root):
    cmake = root / "robot" / "CMakeLists.txt"
    if not cmake.exists():
        return []
    problems = []
    for m in LIBRARY.finditer(cmake.read_text()):
        name, body = m.group(1), m.group(2)
        if name not in SIM_LINKERS and re.search(r"\bwe_sim\b", body):
            problems.append(f"robot/CMakeLists.txt: {name} links we_sim: the core never sees the "
                            "twin's truth")
    return problems


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    files, problems = check(root)
    problems += check_links(root)
    if files == 0:
        print(f"check_layers: no source files under {root}", file=sys.stderr)
        return 1
    for p in problems:
        print(p)
    print(f"check_layers: {files} files, {len(problems)} includes against the layout")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
