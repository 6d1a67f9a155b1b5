"""A seeded mutator over the model files of the repository (issue 14): whatever a mutation
makes of a model, loading it (and extracting its guards, as `seqplan show` does) either
works or raises `ModelErrors` whose every error has a file, a line and a column — never
another exception — and no case takes longer than `CASE_LIMIT` seconds.

`make test` runs `FUZZ_CASES` cases (default 300, about 15 s); `make fuzz` runs thousands
(`SEQPLAN_FUZZ_CASES`, and `SEQPLAN_FUZZ_SEED` for another sequence). A failure names the
case's seed and writes the mutated file, so it can be reproduced with `seqplan show`.
"""

from __future__ import annotations

import os
import random
import time
import traceback
from collections.abc import Callable
from pathlib import Path

from seqplan import ModelErrors, load_model_text
from seqplan.backends.diagnostics import model_warnings
from seqplan.backends.guards import extract_guards

ROOT = Path(__file__).parent.parent
CORPUS = [
    *sorted((ROOT / "examples").glob("*.yaml")),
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

_PIECES = [
    "\x00", "\x1b", "\x7f", "\t", "\u2028", "\x85", "\u200b", "\u202e", "\ufeff", "é",
    '"', "'", "{", "}", "[", "]", ":", ": ", "- ", "#", "!", "!!", "&a ", "*a", "? ", "|", ">",
    "&&", "||", "->", "<->", "==", ":=", "/", "?", "..", ",", " ", "\n", "\n  ", "-",
    "0", "7", "-1", "99999999999", "1" * 4400, "2147483648", "0..9223372036854775807",
    "true", "null", "~", ".inf", "-_", "._", "0x1F", "1e400", "!!omap", "!!set", "!!binary",
    "!!python/object:os.system", "<<: ", "---\n", "...\n", "%YAML 1.1\n",
]  # fmt: skip
"""Text a mutation inserts: YAML's indicators, the expression language's operators, numbers
at and past every limit, and the characters issue 14 found trouble with."""


def _insert(rng: random.Random, text: str) -> str:
    at = rng.randrange(len(text) + 1)
    return text[:at] + rng.choice(_PIECES) + text[at:]


def _delete(rng: random.Random, text: str) -> str:
    at = rng.randrange(len(text) + 1)
    return text[:at] + text[at + rng.randint(1, 12) :]


def _replace_token(rng: random.Random, text: str) -> str:
    words = text.split(" ")
    words[rng.randrange(len(words))] = rng.choice(_PIECES)
    return " ".join(words)


def _lines(rng: random.Random, text: str) -> str:
    lines = text.split("\n")
    i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
    match rng.randrange(4):
        case 0:
            lines[i], lines[j] = lines[j], lines[i]
        case 1:
            lines.insert(i, lines[j])
        case 2:
            del lines[i]
        case _:
            lines[i] = " " * rng.choice((1, 2, 3, 5)) + lines[i]
    return "\n".join(lines)


def _nest(rng: random.Random, text: str) -> str:
    depth = rng.choice((60, 101, 150, 300, 500))
    at = rng.randrange(len(text) + 1)
    piece = rng.choice(("!" * depth, "(" * depth, "[" * depth, " && x" * depth, "{a: " * depth))
    return text[:at] + piece + text[at:]


def _alias(rng: random.Random, text: str) -> str:
    lines = text.split("\n")
    i = rng.randrange(len(lines))
    anchor = rng.choice(("&a ", "&b "))
    if ": " in lines[i]:
        key, _, value = lines[i].partition(": ")
        lines[i] = f"{key}: {anchor}{value}"
    j = rng.randrange(len(lines))
    if ": " in lines[j]:
        key, _, _ = lines[j].partition(": ")
        lines[j] = f"{key}: *{anchor[1]}"
    return "\n".join(lines)


def _truncate(rng: random.Random, text: str) -> str:
    return text[: rng.randrange(len(text) + 1)]


MUTATIONS: list[Callable[[random.Random, str], str]] = [
    _insert, _insert, _insert, _delete, _replace_token, _lines, _nest, _alias, _truncate,
]  # fmt: skip


def mutate(seed: int) -> tuple[Path, str]:
    """The case of `seed`: one corpus file with one to four mutations."""
    rng = random.Random(seed)
    source = rng.choice(CORPUS)
    text = source.read_text(encoding="utf-8")
    for _ in range(rng.randint(1, 4)):
        text = rng.choice(MUTATIONS)(rng, text) or " "
    return source, text


def problem(text: str) -> str | None:
    """What is wrong with how the loader treats `text`, if anything."""
    try:
        model = load_model_text(text, "fuzz.yaml")
        if len(model.variables) <= GUARDS_UP_TO:
            supervisor = extract_guards(model)
            model_warnings(model, supervisor.guarded())  # what `seqplan show` prints next
    except ModelErrors as errors:
        unlocated = [
            e.render()
            for e in errors
            if e.location is None or e.location.line is None or e.location.column is None
        ]
        return f"unlocated: {unlocated[0]}" if unlocated else None
    except Exception:  # any other exception is the finding
        return traceback.format_exc()
    return None


def test_mutated_models_never_crash_and_every_error_is_located(tmp_path: Path) -> None:
    failures: list[str] = []
    for seed in range(FUZZ_SEED * 1_000_000, FUZZ_SEED * 1_000_000 + FUZZ_CASES):
        source, text = mutate(seed)
        start = time.monotonic()
        found = problem(text)
        took = time.monotonic() - start
        if found is None and took > CASE_LIMIT:
            found = f"took {took:.1f} s"
        if found is not None:
            case = tmp_path / f"case-{seed}.yaml"
            case.write_text(text, encoding="utf-8", errors="surrogatepass")
            failures.append(f"seed {seed} (from {source.name}, saved as {case}):\n{found}")
    assert not failures, f"{len(failures)} of {FUZZ_CASES} cases failed\n" + "\n".join(failures[:5])
