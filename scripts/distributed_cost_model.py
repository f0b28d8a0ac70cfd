#!/usr/bin/python3
"""The cost model of docs/distributed.md ("Cost model"): flops, memory and
bytes moved per node for distributed Nyström (n = 10^8, m = 10^4) and exact
KRR (n = 2·10^5) on 16 to 256 nodes, one rank per node.

usage: scripts/distributed_cost_model.py [--write docs/distributed.md]
Prints the tables (markdown); with --write replaces the block between the
distributed-model markers. The assumptions are the constants below.
"""
import math
import re
import sys

# ---- assumptions (docs/distributed.md lists them) ----
NODE_FLOPS = 2.0e12     # sustained dense-kernel rate of one node (flop/s): 64 cores at ~30 GFLOP/s
                        # (this machine's Eigen kernels: 118 GFLOP/s on 2 cores, docs/performance.md)
KERNEL_FLOPS = 120.0    # flops per rbfs kernel entry at N = 7 (d = 28 features: 3 per feature + exp)
LINK_BYTES = 12.5e9     # network bandwidth per node (100 Gb/s)
LINK_LATENCY = 2e-6     # per message (s)
SCALAPACK_EFFICIENCY = 0.6  # pdpotrf's share of the node rate at these local sizes
IO_BYTES = 1.0e9        # parallel-filesystem read rate per node (B/s)
N_JOINTS = 7
INPUTS = 3 * N_JOINTS   # q, q̇, q̈
FEATURES = 4 * N_JOINTS  # rbfs: cos q, sin q, q̇, q̈
NODES = [16, 32, 64, 128, 256]


def human_bytes(b):
    for unit in ["B", "KB", "MB", "GB", "TB"]:
        if b < 1000:
            return f"{b:.3g} {unit}"
        b /= 1000
    return f"{b:.3g} PB"


def human_seconds(s):
    if s < 1:
        return f"{s * 1000:.3g} ms"
    if s < 120:
        return f"{s:.3g} s"
    return f"{s / 60:.3g} min"


def sum_seconds(doubles, p):
    """The rank-order sum: reduce-scatter + allgather, 2·(P−1)/P of the array per node, 2·(P−1) messages."""
    return 2 * (p - 1) / p * doubles * 8 / LINK_BYTES + 2 * (p - 1) * LINK_LATENCY


def nystrom(n=1e8, m=1e4, k=N_JOINTS):
    rows = ["| nodes | rows per node | flops per node (pass) | pass time | kernel entries time | one pass's sum: bytes / time | replicated m³ solves | memory per node | reading the data |",
            "|---|---|---|---|---|---|---|---|---|"]
    for p in NODES:
        nr = n / p
        flops = 2 * nr * m * m + 2 * nr * m * k  # whitened: L⁻ᵀ solve + BᵀB (lower), + BᵀY
        entries = nr * m * KERNEL_FLOPS
        sum_doubles = m * (m + 1) / 2 + m * k + k + 1
        replicated = 2 * m ** 3 / 3  # K_mm factor + one ridge factor (per λ)
        memory = (8 * m * m            # G (accumulated, full storage)
                  + 8 * sum_doubles    # the packed copy summed
                  + 8 * m * m          # L of K_mm
                  + 16 * 2 ** 20       # one streamed block
                  + 8 * nr * (INPUTS + k + FEATURES)  # this node's rows and their features
                  + 8 * n)             # uniform centres: the seeded permutation of n (transient)
        io = 8 * nr * (INPUTS + k)
        rows.append(f"| {p} | {nr:.3g} | {flops:.3g} | {human_seconds(flops / NODE_FLOPS)} | "
                    f"{human_seconds(entries / NODE_FLOPS)} | {human_bytes(8 * sum_doubles * 2 * (p - 1) / p)} / "
                    f"{human_seconds(sum_seconds(sum_doubles, p))} | {human_seconds(replicated / NODE_FLOPS)} | "
                    f"{human_bytes(memory)} | {human_seconds(io / IO_BYTES)} |")
    return "\n".join(rows)


def exact(n=2e5, k=N_JOINTS):
    rows = ["| nodes | grid | local matrix | flops per node (n³/3P) | factorization time | building K | pdpotrf words per node | its transfer time | features + targets gathered |",
            "|---|---|---|---|---|---|---|---|---|"]
    for p in NODES:
        pr = max(r for r in range(1, int(math.isqrt(p)) + 1) if p % r == 0)
        pc = p // pr
        local = 8 * n * n / p
        flops = n ** 3 / 3 / p
        gram = n * n / 2 / p * KERNEL_FLOPS
        # 2-D block-cyclic right-looking Cholesky: each panel is broadcast
        # along its process row and column: about n²/2·(1/pr + 1/pc) words per node.
        words = n * n / 2 * (1 / pr + 1 / pc)
        gathered = 8 * n * (FEATURES + 1 + k + 1)
        rows.append(f"| {p} | {pr} × {pc} | {human_bytes(local)} | {flops:.3g} | "
                    f"{human_seconds(flops / (NODE_FLOPS * SCALAPACK_EFFICIENCY))} | {human_seconds(gram / NODE_FLOPS)} | "
                    f"{words:.3g} | {human_seconds(8 * words / LINK_BYTES)} | {human_bytes(gathered)} |")
    return "\n".join(rows)


def text():
    return ("Nyström, n = 10⁸, m = 10⁴, N = 7 (whitened, one pass, one λ):\n\n" + nystrom() +
            "\n\nExact KRR, n = 2·10⁵, N = 7 (one λ):\n\n" + exact())


def main():
    body = text()
    if len(sys.argv) == 3 and sys.argv[1] == "--write":
        doc = open(sys.argv[2]).read()
        begin, end = "<!-- distributed-model:begin -->", "<!-- distributed-model:end -->"
        if begin not in doc or end not in doc:
            sys.exit(f"{sys.argv[2]}: no {begin} ... {end} block")
        doc = re.sub(re.escape(begin) + ".*?" + re.escape(end), begin + "\n" + body + "\n" + end, doc, flags=re.S)
        open(sys.argv[2], "w").write(doc)
    else:
        print(body)


if __name__ == "__main__":
    main()
