"""Loading scales with the file: `seqplan show`'s phases on models of n small stations.

    .venv/bin/python benchmarks/many_resources.py [N ...]      # default 925 1850 3700

Each station has a goal and a measured variable, a controlled transition, an effect and a
specification of its own (3,700 of them make a 0.7 MB file, the size issue 14 measured).
Prints a Markdown table for docs/performance.md: one process per size, so each number
includes no cache from the one before.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

STATION = """\
  r{k}:
    measured: {{s: bool = false}}
    goal: {{m: bool = false}}
    controlled:
      on: "!m / m := true"
    effects:
      see: "m && !s / s := true"
    specs:
      safe: "!(s && !m)"
"""

PHASES = """
import resource, sys, time
t0 = time.perf_counter()
from seqplan import load_model
from seqplan.backends.diagnostics import model_warnings
from seqplan.backends.guards import extract_guards
t1 = time.perf_counter(); model = load_model(sys.argv[1])
t2 = time.perf_counter(); supervisor = extract_guards(model)
t3 = time.perf_counter(); model_warnings(model, supervisor.guarded())
t4 = time.perf_counter()
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"{t2 - t1:.2f} {t3 - t2:.2f} {t4 - t3:.2f} {peak:.0f}")
"""


def main() -> None:
    sizes = [int(a) for a in sys.argv[1:]] or [925, 1850, 3700]
    print("| stations | file | load | guards | warnings | peak memory |")
    print("|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as folder:
        for n in sizes:
            path = Path(folder) / f"stations{n}.yaml"
            path.write_text(
                "model: stations\nresources:\n" + "".join(STATION.format(k=k) for k in range(n))
            )
            out = subprocess.run(
                [sys.executable, "-c", PHASES, str(path)],
                capture_output=True,
                text=True,
                check=True,
            ).stdout.split()
            load, guards, warn, peak = out
            size = path.stat().st_size / 1e6
            print(f"| {n:,} | {size:.2f} MB | {load} s | {guards} s | {warn} s | {peak} MB |")


if __name__ == "__main__":
    main()
