#!/usr/bin/env python3
"""Turns Google Benchmark JSON into bench/common.sh records (bench/lib/result_json.py's input).

usage: gbench_records.py GBENCH.json TABLE PAIR_A PAIR_B BASELINE
Prints a "row" record per benchmark (its name, real and CPU time per call in ns, iterations)
and a "ratio" record A / B (CPU time) for every pair of benchmarks whose names differ only by
PAIR_A in place of PAIR_B, e.g. "_Pneumo" and "_Sundials", or "native:1" and "native:0".
With repetitions, the median aggregates are used.
"""
import json
import sys


def main():
    if len(sys.argv) != 6:
        print(__doc__.splitlines()[0], file=sys.stderr)
        return 2
    path, table, pair_a, pair_b, baseline = sys.argv[1:]
    with open(path, encoding="utf-8") as f:
        runs = json.load(f)["benchmarks"]
    medians = [r for r in runs if r.get("aggregate_name") == "median"]
    chosen = medians or [r for r in runs if r.get("run_type", "iteration") == "iteration"]
    cpu = {}
    for run in chosen:
        name = run.get("run_name", run["name"])
        scale = {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}[run.get("time_unit", "ns")]
        real_ns, cpu_ns = run["real_time"] * scale, run["cpu_time"] * scale
        cpu[name] = cpu_ns
        # A median aggregate's "iterations" is the number of repetitions.
        count = ("repetitions" if medians else "iterations") + f"={run.get('iterations', '-')}"
        print(f"row\t{table}\tbenchmark={name}\treal_ns={real_ns:.4g}\tcpu_ns={cpu_ns:.4g}\t{count}")
    for name, value in cpu.items():
        if pair_a in name:
            other = name.replace(pair_a, pair_b)
            if other in cpu and cpu[other] > 0:
                print(f"ratio\t{name} / {other} (CPU)\t{value / cpu[other]:.3g}\t{baseline}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
