"""NuSMV's complaints about a generated module, told in the model's names and places.

NuSMV names a temporary file, a line of the generated text and SMV identifiers; the reader
wants the transition or specification that line came from, where it is in the model file,
and the model's own names.
"""

from __future__ import annotations

import re

from seqplan.backends.smv.generate import SmvModel
from seqplan.model import Model

_ORIGIN = re.compile(
    r"^\s*(?:--|.*--)\s*(controlled|automatic|effect|maintenance|specification)\s+(\S+)"
)


def explain_error(smv: SmvModel, model: Model, message: str) -> str:
    """The message with model names, and for each line it cites, what the line says."""
    text = re.sub(r"file \S+\.smv:?", "", message)
    text = smv.names.readable(text)
    lines = smv.text.splitlines()
    origins = []
    for found in re.finditer(r"line (\d+)", message):
        origin = _origin(lines, int(found.group(1)) - 1, model)
        if origin and origin not in origins:
            origins.append(origin)
    where = f" (generated from {'; '.join(origins)})" if origins else ""
    return f"{' '.join(text.split())}{where}"


def _origin(lines: list[str], index: int, model: Model) -> str | None:
    for line in reversed(lines[: index + 1]):
        match = _ORIGIN.match(line)
        if match:
            kind, name = match.groups()
            return f"{kind} {name}{_location(model, kind, name)}"
    return None


def _location(model: Model, kind: str, name: str) -> str:
    if kind == "specification":
        found = [s.location for s in model.all_specs if s.name == name]
    else:
        found = [t.location for t in model.all_transitions if t.name == name]
    location = found[0] if found else None
    if location is None or location.line is None:
        return ""
    column = f":{location.column}" if location.column is not None else ""
    return f" at {location.file}:{location.line}{column}"
