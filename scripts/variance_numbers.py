#!/usr/bin/python3
"""The size and latency tables of docs/uncertainty.md ("What is stored, and when";
"Latency"): rewrites the parts between <!-- BEGIN SIZES --> / <!-- END SIZES --> and
<!-- BEGIN LATENCY --> / <!-- END LATENCY -->.

    /usr/bin/python3 scripts/variance_numbers.py [--out out/variance-numbers] [--sizes] [--latency]
                                                 [--no-docs]

--sizes: 7-DOF simulated data (simulate --robot-seed 1 --normalize); per solver one fit
with and one without --store-variance, the model file's size, the fit's wall time, and the
time of `predict` on 1000 rows with and without --std (one after another, under nice).
--latency: bench/bench_model's variance benchmarks (5 repetitions, medians of the CPU
time: the machine is shared, docs/performance.md "Real-time prediction" explains why).
Without either flag both run. DYNKERN and BENCH name the tool and the benchmark
(defaults build/cli/dynkern, build/bench/bench_model).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def sh(cmd, env=None):
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        sys.exit(f"variance_numbers: {' '.join(cmd)} failed:\n{p.stdout}{p.stderr}")
    return p.stdout


def timed(cmd):
    start = time.time()
    out = sh(cmd)
    return time.time() - start, out


def sizes(out):
    cli = os.path.abspath(os.environ.get("DYNKERN", os.path.join(REPO, "build/cli/dynkern")))
    os.makedirs(out, exist_ok=True)
    data = {}
    for n in (5000, 20000):
        path = os.path.join(out, f"train{n}.csv")
        if not os.path.exists(path):
            sh(["nice", cli, "simulate", "--dof", "7", "--robot-seed", "1", "--samples", str(n), "--seed", "1",
                "--normalize", "--out", path])
        data[n] = path
    test = os.path.join(out, "test.csv")
    if not os.path.exists(test):
        sh(["nice", cli, "simulate", "--dof", "7", "--robot-seed", "1", "--samples", "1000", "--seed", "2",
            "--normalize", "--out", test])
    runs = [
        ("exact, n = 5000", 5000, ["--kernel", "rbfs", "--sigma", "3", "--lambda", "1e-4"]),
        ("Nyström m = 1000, n = 20000", 20000, ["--kernel", "rbfs", "--sigma", "3", "--lambda", "1e-4", "--solver",
                                                "nystrom", "--rank", "1000"]),
        ("RFF D = 1000, n = 20000", 20000, ["--kernel", "rbfs", "--sigma", "3", "--lambda", "1e-4", "--solver", "rff",
                                            "--rank", "1000"]),
        ("sparse + low-rank m = 200, n = 5000", 5000, ["--kernel", "rbfs", "--sigma", "3", "--lambda", "1e-4",
                                                       "--solver", "sparse-lowrank", "--rank", "200",
                                                       "--taper-radius", "2.5"]),
    ]
    load = [os.getloadavg()[0]]
    rows = ["| model | file | file with factors | fit | fit with factors | predict 1000 rows | with --std |",
            "|---|---|---|---|---|---|---|"]
    for label, n, flags in runs:
        res = {}
        for store in (False, True):
            model = os.path.join(out, "m.dkm")
            fit_s, _ = timed(["nice", cli, "fit", "--data", data[n], "--model", model, *flags] +
                             (["--store-variance"] if store else []))
            pred = ["nice", cli, "predict", "--model", model, "--data", test, "--out", os.path.join(out, "p.csv")]
            pred_s, _ = timed(pred + (["--std"] if store else []))
            res[store] = (os.path.getsize(model), fit_s, pred_s)
            os.remove(model)
        mib = lambda b: f"{b / 2**20:.1f} MiB"
        rows.append(f"| {label} | {mib(res[False][0])} | {mib(res[True][0])} | {res[False][1]:.1f} s | "
                    f"{res[True][1]:.1f} s | {res[False][2]:.2f} s | {res[True][2]:.2f} s |")
    load.append(os.getloadavg()[0])
    return ("Command: `/usr/bin/python3 scripts/variance_numbers.py --sizes` (wall times, load average "
            f"{load[0]:.1f} → {load[1]:.1f} on 2 shared cores).\n\n" + "\n".join(rows))


def latency():
    bench = os.path.abspath(os.environ.get("BENCH", os.path.join(REPO, "build/bench/bench_model")))
    flt = ("BM_Model_PredictOneStd|BM_Model_RefStreamTriangle|BM_Model_PredictOne/kernel:(1|3)/m:(5000|1000|256)$")
    env = dict(os.environ, OMP_WAIT_POLICY="PASSIVE")
    load = [os.getloadavg()[0]]
    out = sh([bench, f"--benchmark_filter={flt}", "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true",
              "--benchmark_format=json"], env)
    load.append(os.getloadavg()[0])
    res = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            res[b["run_name"]] = b
    kernel = {"1": "rbf", "3": "mkl"}
    rows = ["| model | mean only (µs) | mean + std (µs) | ratio to mean only | factor bytes | stream the factor (µs) |",
            "|---|---|---|---|---|---|"]
    for (m, dtc) in [(5000, 0), (1000, 0), (1000, 1), (256, 1)]:
        for k in ("1", "3"):
            std = res.get(f"BM_Model_PredictOneStd/kernel:{k}/m:{m}/dtc:{dtc}")
            if std is None:
                continue
            mean = res.get(f"BM_Model_PredictOne/kernel:{k}/m:{m}")
            stream = res.get(f"BM_Model_RefStreamTriangle/{m}")
            label = f"{'Nyström' if dtc else 'exact'} {'m' if dtc else 'n'} = {m}, {kernel[k]}"
            mb = 8 * m * (m + 1) / 2 * (2 if dtc else 1) / 1e6
            rows.append(f"| {label} | {mean['cpu_time']:.1f} | {std['cpu_time']:.1f} | "
                        f"{std['cpu_time'] / mean['cpu_time']:.0f}× | {mb:.1f} MB | "
                        f"{(2 if dtc else 1) * stream['cpu_time']:.1f} |" if mean and stream else
                        f"| {label} | – | {std['cpu_time']:.1f} | – | {mb:.1f} MB | – |")
    f = res.get("BM_Model_PredictOneStdFeatures/D:1000")
    if f:
        rows.append(f"| random features D = 1000, rbfs | – | {f['cpu_time']:.1f} | – | 4.0 MB | "
                    f"{res['BM_Model_RefStreamTriangle/1000']['cpu_time']:.1f} |")
    return ("Command: `/usr/bin/python3 scripts/variance_numbers.py --latency` (bench/bench_model, one thread, "
            f"median CPU time of 5 repetitions; load average {load[0]:.1f} → {load[1]:.1f} on 2 shared cores; "
            "\"stream\" is `BM_Model_RefStreamTriangle`, reading the same number of doubles once).\n\n" + "\n".join(rows))


def replace(doc, begin, end, text):
    body = open(doc).read()
    a, b = body.index(begin) + len(begin), body.index(end)
    open(doc, "w").write(body[:a] + "\n" + text + "\n" + body[b:])


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="out/variance-numbers")
    p.add_argument("--sizes", action="store_true")
    p.add_argument("--latency", action="store_true")
    p.add_argument("--no-docs", action="store_true")
    a = p.parse_args()
    both = not a.sizes and not a.latency
    doc = os.path.join(REPO, "docs", "uncertainty.md")
    if a.sizes or both:
        text = sizes(a.out)
        print(text)
        if not a.no_docs:
            replace(doc, "<!-- BEGIN SIZES -->", "<!-- END SIZES -->", text)
    if a.latency or both:
        text = latency()
        print(text)
        if not a.no_docs:
            replace(doc, "<!-- BEGIN LATENCY -->", "<!-- END LATENCY -->", text)


if __name__ == "__main__":
    main()
