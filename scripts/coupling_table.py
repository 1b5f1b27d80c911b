#!/usr/bin/env python3
"""The split FMUs (Pantograph.fmu + Catenary.fmu) under each coupling a master may use, against
`contactline run` at the same step: the error of the contact force's σ and mean, and the contact
loss, on the default scenario (300 km/h, benchmark catenary, multibody pantograph). Prints the
Markdown table of docs/fmus.md.

    python scripts/coupling_table.py [--steps-ms 0.25,0.5,1,2,5] [--fmus DIR]
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from cosim import FMU_DIR  # noqa: E402

ROOT = os.path.dirname(HERE)
BIN = os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target")), "release", "contactline")

COUPLINGS = [
    ("Gauss-Seidel, pantograph first", []),
    ("Gauss-Seidel, catenary first", ["--catenary-first"]),
    ("Jacobi (libcosim's order)", ["--coupling", "jacobi"]),
    ("rollback by the master", ["--coupling", "rollback"]),
    ("Gauss-Seidel, pantograph `coupling` = plain", ["--pantograph-coupling", "plain"]),
    ("Jacobi, pantograph `coupling` = plain", ["--coupling", "jacobi", "--pantograph-coupling", "plain"]),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps-ms", default="0.25,0.5,1,2,5")
    ap.add_argument("--fmus", default=FMU_DIR)
    a = ap.parse_args()
    steps = [float(x) for x in a.steps_ms.split(",")]
    ref = {}
    for ms in steps:
        out = subprocess.run([BIN, "run", "--json", "--dt-s", str(ms / 1e3)], check=True, capture_output=True, text=True).stdout
        ref[ms] = json.loads(out)
    print("| coupling | " + " | ".join(f"{ms:g} ms" for ms in steps) + " |")
    print("| --- |" + " --- |" * len(steps))
    for name, opts in COUPLINGS:
        cells = []
        for ms in steps:
            cmd = [sys.executable, os.path.join(HERE, "cosim.py"), "--json", "--fmus", a.fmus, "--step-s", str(ms / 1e3), *opts]
            p = subprocess.run(cmd, capture_output=True, text=True)
            if p.returncode != 0:
                cells.append("fails: " + (p.stderr.strip().splitlines() or ["?"])[-1][:60])
                continue
            c, r = json.loads(p.stdout), ref[ms]
            e = 100 * (c["std_n"] / r["std_n"] - 1)
            cell = f"{e:+.3f} %"
            if c["loss_pct"] > r["loss_pct"]:
                cell += f", loss {c['loss_pct']:.2f} %"
            cells.append(cell)
        print(f"| {name} | " + " | ".join(cells) + " |")
    print()
    print("σ of `contactline run` at each step: " + ", ".join(f"{ms:g} ms {ref[ms]['std_n']:.3f} N" for ms in steps))


if __name__ == "__main__":
    main()
