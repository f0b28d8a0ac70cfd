#!/usr/bin/python3
"""Where a Ninja build's time went, from its .ninja_log (docs/performance.md, "CI time").

    /usr/bin/python3 scripts/build-times.py build [build-hardening ...] [--top N]

For each build directory: the wall time of the build (first start to last
end), the sum of the edges' times (compiler and linker time when the cores
are not oversubscribed), the sum per directory of objects, and the N slowest
objects. The log keeps the last run of each edge, so read it after a cold
build (a clean clone: .ci/run).
"""
import argparse
import collections
import os
import signal
import sys


def read_log(path):
    edges = {}
    with open(path) as f:
        header = f.readline()
        if not header.startswith("# ninja log"):
            sys.exit(f"build-times: {path}: not a Ninja log")
        for line in f:
            start, end, _, output, command_hash = line.rstrip("\n").split("\t")
            # One edge with several outputs is listed once per output.
            edges[(start, end, command_hash)] = (int(start) / 1000, int(end) / 1000, output)
    return list(edges.values())


def report(build, top):
    path = os.path.join(build, ".ninja_log")
    if not os.path.isfile(path):
        sys.exit(f"build-times: {path}: no such file (build with Ninja first)")
    edges = read_log(path)
    wall = max(e for _, e, _ in edges) - min(s for s, _, _ in edges)
    total = sum(e - s for s, e, _ in edges)
    print(f"== {build}: {wall:.0f} s wall, {total:.0f} s of edges ({total / wall:.2f} busy cores)")
    groups = collections.Counter()
    for s, e, out in edges:
        key = out.split("/CMakeFiles/")[0] if out.endswith(".o") else "links and other steps"
        groups[key] += e - s
    for key, t in groups.most_common():
        print(f"{t:8.1f}  {key}")
    print(f"-- the {top} slowest objects")
    for s, e, out in sorted(edges, key=lambda x: x[0] - x[1])[:top]:
        print(f"{e - s:8.1f}  {out}")


def main():
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # quiet when piped into head
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("builds", nargs="+")
    parser.add_argument("--top", type=int, default=10)
    args = parser.parse_args()
    for b in args.builds:
        report(b, args.top)


if __name__ == "__main__":
    main()
