#!/usr/bin/python3
"""Turns the key=value lines of bench/run_distributed_bench.sh into the
"Measured" tables of docs/distributed.md (between the distributed-bench
markers).

usage: distributed_table.py RESULTS DOC
"""
import re
import sys


def parse(path):
    rows, load = [], []
    for line in open(path):
        line = line.strip()
        if line.startswith("#"):
            load.append(line[1:].strip())
            continue
        if not line:
            continue
        kind, *pairs = line.split()
        rows.append((kind, dict(p.split("=", 1) for p in pairs)))
    return rows, load


def tables(rows, load):
    out = []
    allreduce = [r for k, r in rows if k == "allreduce"]
    if allreduce:
        out += ["| P | doubles | MPI_Allreduce (s) | rank-order sum (s) | MPI's result ≠ rank-order sum | MPI's result differs across ranks |",
                "|---|---|---|---|---|---|"]
        for r in allreduce:
            out.append(f"| {r['P']} | {r['doubles']} | {float(r['mpi_allreduce_s']):.4f} | "
                       f"{float(r['rank_order_sum_s']):.4f} | {r['mpi_vs_rank_order_differing']} values | "
                       f"{r['mpi_ranks_differing']} values |")
        out.append("")
    nystrom = [r for k, r in rows if k == "nystrom"]
    if nystrom:
        base = float(nystrom[0]["fit_s"])
        out += ["| processes × threads | n | m | formulation | fit (s) | vs 1 × 2 | one pass's sum (s) | its bytes |",
                "|---|---|---|---|---|---|---|---|"]
        for r in nystrom:
            p, t = int(r["P"]), int(r["threads"])
            note = " (oversubscribed)" if p * t > 2 else ""
            out.append(f"| {p} × {t}{note} | {r['n']} | {r['m']} | {r['formulation']} | {float(r['fit_s']):.1f} | "
                       f"{float(r['fit_s']) / base:.3f} | {float(r['pass_sum_s']):.4f} | {int(r['pass_sum_bytes']):,} |")
        out.append("")
    chol = [r for k, r in rows if k == "cholesky"]
    if chol:
        out += ["| Cholesky | processes | n | factorization (s) | GFLOP/s (n³/3) | building K (s) |",
                "|---|---|---|---|---|---|"]
        for r in chol:
            backend = "dynkern tiled (2 threads)" if r["backend"] == "tiled" else "ScaLAPACK pdpotrf"
            out.append(f"| {backend} | {r['P']} | {r['n']} | {float(r['factor_s']):.1f} | {float(r['gflops']):.1f} | "
                       f"{float(r['gram_s']):.1f} |")
        out.append("")
    out += [f"Load: {l}" for l in load]
    return "\n".join(out)


def main():
    rows, load = parse(sys.argv[1])
    doc = open(sys.argv[2]).read()
    begin, end = "<!-- distributed-bench:begin -->", "<!-- distributed-bench:end -->"
    if begin not in doc or end not in doc:
        sys.exit(f"{sys.argv[2]}: no {begin} ... {end} block")
    new = re.sub(re.escape(begin) + ".*?" + re.escape(end), begin + "\n" + tables(rows, load) + "\n" + end, doc,
                 flags=re.S)
    open(sys.argv[2], "w").write(new)


if __name__ == "__main__":
    main()
