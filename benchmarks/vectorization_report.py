#!/usr/bin/env python3
"""The compiler's vectorization report for mrfluid's loops (issue 7: "structure-of-arrays kernels
that vectorize (check the compiler's report)").

Compiles translation units that instantiate the library's kernels (by default the benchmarks)
with g++'s -fopt-info-vec-optimized -fopt-info-vec-missed, keeps the messages about loops in
include/mrfluid/, and prints one row per loop: where it is, whether it was vectorized in at least
one of its instantiations, the source line, and the compiler's first reason where it was not.
A loop is listed once however many times it is instantiated or inlined.

    python3 benchmarks/vectorization_report.py                # every loop, markdown table
    python3 benchmarks/vectorization_report.py --only integrate/relaxation.hpp,neighbour/
    python3 benchmarks/vectorization_report.py --flags "-O3 -DNDEBUG -fopenmp -march=native"

Standard library only (either python3 will do). Needs g++ and the build's dependencies
(Eigen, Google Benchmark headers), as the build does; run it from the repository root or pass
--source-dir. docs/performance.md, "Vectorization", reads the report for the hot loops.
"""

import argparse
import concurrent.futures
import os
import re
import subprocess
import sys

DEFAULT_SOURCES = [
    "benchmarks/bench_contact.cpp",
    "benchmarks/bench_fluid.cpp",
    "benchmarks/bench_neighbour.cpp",
    "benchmarks/bench_magnetic.cpp",
    "benchmarks/bench_paper_kernels.cpp",
    "benchmarks/report_scale.cpp",
    "benchmarks/peers/peer_scene.cpp",
]

LOOP_STATEMENT = re.compile(r"\b(for|while)\s*\(|\bdo\s*\{|MRFLUID_OMP\(|#\s*pragma omp")
MESSAGE = re.compile(r"^(?P<path>[^:\s]+):(?P<line>\d+):(?P<col>\d+): (?P<kind>optimized|missed): (?P<text>.*)$")


def compile_report(source, args):
    """The opt-info messages of one translation unit (stderr of the compile), as text."""
    command = [args.cxx, "-std=c++20", *args.flags.split(),
               "-I" + os.path.join(args.source_dir, "include"),
               "-I" + os.path.join(args.source_dir, "examples"),
               "-I" + os.path.join(args.source_dir, "benchmarks"),
               "-isystem", "/usr/include/eigen3",
               "-fopt-info-vec-optimized", "-fopt-info-vec-missed",
               "-c", os.path.join(args.source_dir, source), "-o", os.devnull]
    done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        sys.exit(f"vectorization_report: compiling {source} failed (exit {done.returncode}):\n"
                 + done.stderr[-4000:])
    return done.stderr


def short_reason(text):
    """The compiler's reason without the GIMPLE statement it quotes."""
    text = text.replace("not vectorized: ", "")
    return re.split(r": (?=[A-Za-z_]+\s*[=(<]|MEM|_\d)", text, maxsplit=1)[0][:90]


def collect(reports, only):
    """(header, line) -> {'vectorized': bool, 'loop': bool, 'reasons': [..]}, for include/mrfluid/."""
    loops = {}
    for report in reports:
        for raw in report.splitlines():
            m = MESSAGE.match(raw.strip())
            if not m or "include/mrfluid/" not in m["path"]:
                continue
            header = m["path"].split("include/mrfluid/", 1)[1]
            if only and not any(o in header for o in only):
                continue
            entry = loops.setdefault((header, int(m["line"])), {"vectorized": False, "loop": False, "reasons": []})
            text = m["text"].strip()
            if "loop" in text:
                entry["loop"] = True
            if m["kind"] == "optimized" and "loop vectorized" in text:
                entry["vectorized"] = True
            elif m["kind"] == "missed" and text.startswith("not vectorized"):
                reason = short_reason(text)
                if reason not in entry["reasons"]:
                    entry["reasons"].append(reason)
    return {k: v for k, v in loops.items() if v["loop"]}


def source_line(source_dir, header, line):
    try:
        with open(os.path.join(source_dir, "include", "mrfluid", header), encoding="utf-8") as f:
            for number, text in enumerate(f, start=1):
                if number == line:
                    return " ".join(text.split())[:80]
    except OSError:
        pass
    return ""


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--source-dir", default=".", help="the repository root (default: .)")
    parser.add_argument("--sources", default=",".join(DEFAULT_SOURCES),
                        help="comma-separated translation units to compile (default: the benchmarks)")
    parser.add_argument("--cxx", default="g++", help="the compiler (g++: -fopt-info is g++'s)")
    parser.add_argument("--flags", default="-O3 -DNDEBUG -fopenmp",
                        help="optimization flags, as the Release build's (default: -O3 -DNDEBUG -fopenmp)")
    parser.add_argument("--only", default="", help="comma-separated substrings of header paths to keep")
    parser.add_argument("--jobs", type=int, default=2, help="compiles at a time (default: 2)")
    parser.add_argument("--all", action="store_true",
                        help="also the locations that are not a loop's own line (loops of a callee inlined there)")
    args = parser.parse_args()
    if not os.path.isdir(os.path.join(args.source_dir, "include", "mrfluid")):
        sys.exit(f"vectorization_report: --source-dir {args.source_dir!r} has no include/mrfluid/ "
                 "(run from the repository root or pass it)")
    sources = [s for s in args.sources.split(",") if s]
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        reports = list(pool.map(lambda s: compile_report(s, args), sources))
    loops = collect(reports, [o for o in args.only.split(",") if o])
    if not args.all:  # the loop statements themselves, not the call sites that inlined a loop
        loops = {k: v for k, v in loops.items() if LOOP_STATEMENT.search(source_line(args.source_dir, *k))}
    print(f"# {args.cxx} {args.flags}: {len(loops)} loops in include/mrfluid/ "
          f"({sum(v['vectorized'] for v in loops.values())} vectorized), from {', '.join(sources)}")
    print("| header:line | vectorized | source | first reasons where not |")
    print("|---|---|---|---|")
    for (header, line), entry in sorted(loops.items()):
        reasons = "" if entry["vectorized"] else "; ".join(entry["reasons"][:2])
        code = source_line(args.source_dir, header, line).replace("|", "\\|")
        print(f"| {header}:{line} | {'yes' if entry['vectorized'] else 'no'} | `{code}` | {reasons.replace('|', '/')} |")


if __name__ == "__main__":
    main()
