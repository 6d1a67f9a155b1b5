"""How long a whole `seqplan` process takes, start to exit: what a user waits for.

    .venv/bin/python benchmarks/startup_bench.py [--runs N]

Each command runs `--runs` times (default 7) as a fresh process; the table has the fastest
and the median wall time. The models: the conveyor, the towers of Hanoi with 3 discs
(generated here: a disc moves when no smaller disc is on its peg or the target peg), the
bolt cell 3×6 (the thesis' size, `bolt_cell.py`, written out as YAML) and the assembly cell.
The scale issue's targets: a small model (conveyor, Hanoi 3) planned in ≤ 0.2 s, the
thesis-size cell in ≤ 0.5 s.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bolt_cell import bolt_cell

from seqplan.writer import dump_model

ROOT = Path(__file__).resolve().parent.parent
SEQPLAN = str(Path(sys.executable).parent / "seqplan")
PEGS = ("a", "b", "c")


def hanoi_yaml(discs: int) -> str:
    """Disc 1 is the smallest; every disc starts on peg a, the goal is all on c."""
    lines = [f"model: hanoi{discs}", "defaults: {max_steps: 100}", "resources:", "  tower:"]
    discs_on_a = ", ".join(f"d{d}: '{{a, b, c}} = a'" for d in range(1, discs + 1))
    lines.append("    estimated: {" + discs_on_a + "}")
    lines.append("    controlled:")
    for d in range(1, discs + 1):
        for src in PEGS:
            for dst in PEGS:
                if src == dst:
                    continue
                free = [f"d{s} != {src} && d{s} != {dst}" for s in range(1, d)]
                guard = " && ".join([f"d{d} == {src}", *free])
                lines.append(f'      d{d}_{src}{dst}: "{guard} / d{d} := {dst}"')
    return "\n".join(lines) + "\n"


def hanoi_goal(discs: int) -> str:
    return " && ".join(f"tower.d{d} == c" for d in range(1, discs + 1))


def timed(args: list[str], runs: int) -> tuple[float, float]:
    """The fastest and the median of `runs` whole processes; each must exit 0 (or 1: a run
    stopped before its intentions were done)."""
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        done = subprocess.run(args, capture_output=True, text=True, check=False)
        times.append(time.perf_counter() - start)
        if done.returncode not in (0, 1):
            raise SystemExit(f"{' '.join(args)} exited {done.returncode}:\n{done.stderr}")
    return min(times), statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        hanoi = Path(folder) / "hanoi3.yaml"
        hanoi.write_text(hanoi_yaml(3))
        bolts_model, bolts_goal = bolt_cell(3, 6)
        bolts = Path(folder) / "bolts_3x6.yaml"
        bolts.write_text(dump_model(bolts_model))
        conveyor = str(ROOT / "examples" / "conveyor.yaml")
        assembly = str(ROOT / "examples" / "assembly_cell.yaml")
        commands = [
            ("seqplan --version", ["--version"]),
            ("show conveyor", ["show", conveyor]),
            ("plan conveyor", ["plan", conveyor, "--goal", "conveyor.s2"]),
            ("plan Hanoi 3", ["plan", str(hanoi), "--goal", hanoi_goal(3)]),
            (
                "plan Hanoi 3, --backend nusmv",
                ["plan", str(hanoi), "--goal", hanoi_goal(3), "--backend", "nusmv"],
            ),
            ("plan bolt cell 3×6", ["plan", str(bolts), "--goal", bolts_goal]),
            ("plan assembly cell", ["plan", assembly, "--goal", "engine.bolts_in"]),
            (
                "run assembly cell, 1 ms",
                ["run", assembly, "--until", "1ms", "--virtual", "--no-journal"],
            ),
        ]
        print("| command | fastest | median |")
        print("|---|---:|---:|")
        for name, command in commands:
            fastest, median = timed([SEQPLAN, *command], args.runs)
            print(f"| `{name}` | {fastest:.2f} s | {median:.2f} s |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
