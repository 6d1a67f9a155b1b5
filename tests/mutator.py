"""The seeded mutator of the fuzz tests (issue 14): text a mutation inserts, and the
mutations, shared by the fuzz tests of model files and of the engine's scripts so that every
file the project reads meets the same hostile edits."""

from __future__ import annotations

import random
import time
import traceback
from collections.abc import Callable

from seqplan import ModelErrors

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


def mutate_text(rng: random.Random, text: str) -> str:
    """`text` after one to four mutations drawn from `rng`."""
    for _ in range(rng.randint(1, 4)):
        text = rng.choice(MUTATIONS)(rng, text) or " "
    return text


def unlocated(errors: ModelErrors) -> str | None:
    """The first error without a file, line and column, rendered; None if all are located."""
    for error in errors:
        where = error.location
        if where is None or where.line is None or where.column is None:
            return error.render()
    return None


def finding(read: Callable[[], object], limit: float) -> str | None:
    """What is wrong with how `read` treats a mutated file, if anything: an exception other
    than `ModelErrors` (its traceback), an error without a location, or more than `limit`
    seconds."""
    start = time.monotonic()
    try:
        read()
    except ModelErrors as errors:
        missing = unlocated(errors)
        if missing:
            return f"unlocated: {missing}"
    except Exception:  # any other exception is the finding
        return traceback.format_exc()
    took = time.monotonic() - start
    return f"took {took:.1f} s" if took > limit else None
