"""Time loading and checking a model (median of 20 runs in one process).

.venv/bin/python benchmarks/load_bench.py [MODEL]     # default examples/conveyor_robot.yaml
"""

import statistics
import sys
import time
from pathlib import Path

t0 = time.perf_counter()
from seqplan import load_model  # noqa: E402
from seqplan.parser import parse_predicate  # noqa: E402

t_import = time.perf_counter() - t0

path = Path(sys.argv[1] if len(sys.argv) > 1 else "examples/conveyor_robot.yaml")
t0 = time.perf_counter()
parse_predicate("true")  # builds the lark parser once (cached for the process)
t_grammar = time.perf_counter() - t0

runs = []
for _ in range(20):
    t0 = time.perf_counter()
    model = load_model(path)
    runs.append(time.perf_counter() - t0)

print(f"import seqplan:            {t_import * 1000:7.1f} ms")
print(f"build the expression parser:{t_grammar * 1000:6.1f} ms (once per process)")
print(
    f"load + check, median of 20:{statistics.median(runs) * 1000:7.1f} ms "
    f"(min {min(runs) * 1000:.1f}, max {max(runs) * 1000:.1f})"
)
print(
    f"model: {model.name}, {len(model.variables)} variables, "
    f"{len(model.all_transitions)} transitions, {model.state_space_size():,} states"
)
