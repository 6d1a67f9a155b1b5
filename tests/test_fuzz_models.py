"""A seeded mutator over the model files of the repository (issue 14): whatever a mutation
makes of a model, loading it (and extracting its guards, as `seqplan show` does) either
works or raises `ModelErrors` whose every error has a file, a line and a column — never
another exception — and no case takes longer than `CASE_LIMIT` seconds.

`make test` runs `FUZZ_CASES` cases (default 300, about 15 s); `make fuzz` runs thousands
(`SEQPLAN_FUZZ_CASES`, and `SEQPLAN_FUZZ_SEED` for another sequence). A failure names the
case's seed and writes the mutated file, so it can be reproduced with `seqplan show`.
"""

from __future__ import annotations

import functools
import os
import random
from pathlib import Path

from mutator import finding, mutate_text

from seqplan import load_model_text
from seqplan.backends.diagnostics import model_warnings
from seqplan.backends.guards import extract_guards

ROOT = Path(__file__).parent.parent
CORPUS = [
    *sorted(
        p
        for p in (ROOT / "examples").glob("*.yaml")
        # two_stations.yaml is generated and repetitive: it would add load time, not cases
        if not p.name.endswith(".plant2d.yaml") and p.name != "two_stations.yaml"
    ),
    ROOT / "tests" / "models" / "kitchen_sink.yaml",
    *(ROOT / "docs" / "examples" / n for n in ("conveyor_verify.yaml", "liveness.yaml")),
]
FUZZ_CASES = int(os.environ.get("SEQPLAN_FUZZ_CASES", "300"))
FUZZ_SEED = int(os.environ.get("SEQPLAN_FUZZ_SEED", "14"))
CASE_LIMIT = 10.0
"""Seconds a case may take: the largest example loads in well under one."""

GUARDS_UP_TO = 12
"""Guards are extracted (a BDD fixpoint) for models of at most this many variables, which
keeps a few hundred cases within seconds; the loader runs on every case."""


def mutate(seed: int) -> tuple[Path, str]:
    """The case of `seed`: one corpus file with one to four mutations."""
    rng = random.Random(seed)
    source = rng.choice(CORPUS)
    return source, mutate_text(rng, source.read_text(encoding="utf-8"))


def read(text: str) -> None:
    """What `seqplan show` does with a file: load it and, where that is cheap, extract its
    guards and work out its warnings."""
    model = load_model_text(text, "fuzz.yaml")
    if len(model.variables) <= GUARDS_UP_TO:
        supervisor = extract_guards(model)
        model_warnings(model, supervisor.guarded())  # what `seqplan show` prints next


def test_mutated_models_never_crash_and_every_error_is_located(tmp_path: Path) -> None:
    failures: list[str] = []
    for seed in range(FUZZ_SEED * 1_000_000, FUZZ_SEED * 1_000_000 + FUZZ_CASES):
        source, text = mutate(seed)
        found = finding(functools.partial(read, text), CASE_LIMIT)
        if found is not None:
            case = tmp_path / f"case-{seed}.yaml"
            case.write_text(text, encoding="utf-8", errors="surrogatepass")
            failures.append(f"seed {seed} (from {source.name}, saved as {case}):\n{found}")
    assert not failures, f"{len(failures)} of {FUZZ_CASES} cases failed\n" + "\n".join(failures[:5])
