#!/usr/bin/env python3
"""The Monte Carlo over contact-wire geometry deviations distributed on Dask.

The samples are split into one contiguous block per worker; each block is one run of the
contactline CLI, so each worker builds the catenary's modal model once and runs its samples on it:

    contactline montecarlo --json --jobs 1 --seed S --first-sample A --samples N [run flags]

Sample i depends only on (seed, i), so the blocks give exactly the rows of one
`contactline montecarlo --seed S --samples N` run; the summary (mean, sample std, percentiles as
numpy's default linear method, min, max) is computed here from the gathered rows the way the CLI
computes it.

Usage:

    python scripts/montecarlo.py --samples 64 --seed 7                  # LocalCluster, 2 workers
    python scripts/montecarlo.py --samples 64 --seed 7 --workers 1
    python scripts/montecarlo.py --scheduler tcp://host:8786 --samples 1000 --out mc.json
    python scripts/montecarlo.py --samples 16 -- --speed-kmh 250 --deviation-rms-mm 5

Everything after `--` is passed to the CLI as run flags. On an existing cluster every worker must
be able to run the binary given by --binary.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
DEFAULT_BINARY = os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target")), "release", "contactline")
QUANTITIES = ["std_n", "max_n", "min_n", "loss_pct", "mean_n", "deviation_rms_mm"]


def run_block(binary, seed, first, count, run_flags):
    """One block of samples on a worker: the CLI's JSON report for samples first..first+count."""
    command = [binary, "montecarlo", "--json", "--jobs", "1", "--seed", str(seed), "--first-sample", str(first), "--samples", str(count), *run_flags]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        message = result.stderr.strip().splitlines()[-1] if result.stderr.strip() else f"exit code {result.returncode}"
        raise RuntimeError(f"{' '.join(command)}: {message}")
    return json.loads(result.stdout)


def percentile(sorted_values, p):
    """numpy's default ('linear') percentile, computed as numpy and the CLI compute it."""
    n = len(sorted_values)
    if n == 1:
        return sorted_values[0]
    h = (p / 100.0) * (n - 1)
    lo = min(int(math.floor(h)), n - 1)
    hi = min(lo + 1, n - 1)
    t = h - lo
    a, b = sorted_values[lo], sorted_values[hi]
    d = b - a
    return b - d * (1.0 - t) if t >= 0.5 else a + d * t


def distribution(values):
    n = len(values)
    mean = 0.0
    for v in values:
        mean += v
    mean /= n
    var = 0.0
    for v in values:
        var += (v - mean) * (v - mean)
    std = math.sqrt(var / (n - 1)) if n > 1 else 0.0
    s = sorted(values)
    return {"mean": mean, "std": std, "min": s[0], "p5": percentile(s, 5.0), "p25": percentile(s, 25.0), "p50": percentile(s, 50.0),
            "p75": percentile(s, 75.0), "p95": percentile(s, 95.0), "max": s[-1]}


def blocks(samples, workers):
    """Contiguous (first, count) blocks, one per worker (the first ones one sample larger)."""
    workers = max(1, min(workers, samples))
    base, extra = divmod(samples, workers)
    out, first = [], 0
    for w in range(workers):
        count = base + (1 if w < extra else 0)
        out.append((first, count))
        first += count
    return out


def montecarlo(client, binary, samples, seed, run_flags, workers):
    """Runs the blocks on `client` and returns the report (rows in sample order and the summary)."""
    futures = [client.submit(run_block, binary, seed, first, count, run_flags, pure=False) for first, count in blocks(samples, workers)]
    reports = client.gather(futures)
    rows = [row for r in reports for row in r["rows"]]
    head = dict(reports[0])
    head.update(first_sample=0, samples=len(rows), rows=rows)
    head["summary"] = {q: distribution([r[q] for r in rows]) for q in QUANTITIES}
    for k in ("build_wall_s", "samples_wall_s", "samples_per_wall_s"):
        head.pop(k, None)
    head["workers"] = len(futures)
    return head


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    run_flags = []
    if "--" in argv:
        i = argv.index("--")
        argv, run_flags = argv[:i], argv[i + 1:]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=16, help="number of samples")
    parser.add_argument("--seed", type=int, default=0, help="seed (sample i draws from (seed, stream i))")
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster workers (one thread each), and blocks")
    parser.add_argument("--scheduler", help="address of an existing Dask scheduler (instead of a LocalCluster)")
    parser.add_argument("--binary", default=DEFAULT_BINARY, help="the contactline binary the workers run")
    parser.add_argument("--out", help="write the JSON report here (default: stdout)")
    a = parser.parse_args(argv)
    if a.samples < 1:
        parser.error("--samples must be at least 1")

    from dask.distributed import Client, LocalCluster

    t0 = time.perf_counter()
    if a.scheduler:
        client = Client(a.scheduler)
        workers = max(1, len(client.scheduler_info()["workers"]))
        cluster = None
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
        workers = a.workers
    try:
        report = montecarlo(client, a.binary, a.samples, a.seed, run_flags, workers)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    report["wall_s"] = time.perf_counter() - t0
    text = json.dumps(report, indent=2)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)
    else:
        print(text)
    s = report["summary"]["std_n"]
    print(f"{report['samples']} samples on {report['workers']} workers in {report['wall_s']:.1f} s: sigma p5 {s['p5']:.2f}, p50 {s['p50']:.2f}, p95 {s['p95']:.2f} N",
          file=sys.stderr)


if __name__ == "__main__":
    main()
