"""seqplan names as SMV identifiers, and back.

Full names are dotted (`conveyor.motor`), which SMV reads as module instances, and a model
may use words SMV reserves (`next`, `case`, `A`, `X`, ...). Each name gets an identifier of
its own (`conveyor__motor`), made unique with a suffix where two would collide, and the map
is kept both ways so traces and NuSMV's messages can be told in the model's own names.
"""

from __future__ import annotations

import re

_RESERVED = """MODULE DEFINE MDEFINE CONSTANTS VAR IVAR FROZENVAR INIT TRANS INVAR SPEC CTLSPEC
    LTLSPEC PSLSPEC COMPUTE NAME INVARSPEC FAIRNESS JUSTICE COMPASSION ISA ASSIGN CONSTRAINT
    SIMPWFF CTLWFF LTLWFF PSLWFF COMPWFF IN MIN MAX MIRROR PRED PREDICATES process array of
    boolean integer real word word1 bool signed unsigned extend resize sizeof uwconst swconst
    EX AX EF AF EG AG E F O G H X Y Z A U S V T BU EBF ABF EBG ABG case esac mod next init
    union in xor xnor self TRUE FALSE count abs toint"""
SMV_KEYWORDS = frozenset(_RESERVED.split())

_NOT_IDENTIFIER = re.compile(r"[^A-Za-z0-9_]")


class NameMap:
    """Identifiers for one generated SMV model, in one namespace (SMV has one)."""

    def __init__(self) -> None:
        self._to_smv: dict[tuple[str, str], str] = {}
        self._from_smv: dict[str, tuple[str, str]] = {}

    def add(self, kind: str, name: str, preferred: str | None = None) -> str:
        """The identifier of `name` of `kind` (variable, literal, transition, define, ...)."""
        key = (kind, name)
        found = self._to_smv.get(key)
        if found is not None:
            return found
        base = preferred or _NOT_IDENTIFIER.sub("_", name.replace(".", "__"))
        if not base or not (base[0].isalpha() or base[0] == "_"):
            base = f"_{base}"
        candidate = base
        suffix = 1
        while candidate in self._from_smv or candidate in SMV_KEYWORDS:
            suffix += 1
            candidate = f"{base}_{suffix}"
        self._to_smv[key] = candidate
        self._from_smv[candidate] = key
        return candidate

    def smv(self, kind: str, name: str) -> str:
        return self._to_smv[(kind, name)]

    def lookup(self, identifier: str) -> tuple[str, str] | None:
        """(kind, name) of an identifier, or None for one this map did not make."""
        return self._from_smv.get(identifier)

    def items(self, kind: str) -> list[tuple[str, str]]:
        """(name, identifier) of every name of `kind`, in the order they were added."""
        return [(name, smv) for (k, name), smv in self._to_smv.items() if k == kind]

    def readable(self, text: str) -> str:
        """Text with every identifier of this map replaced by the model's name for it."""

        def name_of(match: re.Match[str]) -> str:
            found = self._from_smv.get(match.group(0))
            return match.group(0) if found is None else found[1]

        return re.sub(r"[A-Za-z_][A-Za-z0-9_$#]*", name_of, text)
