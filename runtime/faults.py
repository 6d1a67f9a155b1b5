"""The discrete plant's script: effect delays and the faults to inject (YAML).

```yaml
delays:
  default: 500ms          # each enabled effect happens this long after it became enabled
  jitter: 0.2             # ± this fraction, random from the run's seed
  effects: {conveyor.arrive: 1s}
faults:
  - {at: 2s, drop: conveyor.arrive}               # the effect does not happen (for: limits it)
  - {at: 1s, delay: conveyor.arrive, by: 3s}      # its next occurrence comes later
  - {at: 3s, freeze: camera, for: 5s}             # no heartbeat, no readings, no goals
  - {when: "conveyor.between", set: {conveyor.s2: false}}   # the world changes by itself
  - {when: "product == s2", do: operator.tighten_b3}        # an effect done by hand
```

Each fault fires once, at a time (`at`) or the first time a condition over the plant's
state holds (`when`). Mistakes are reported like a model's: file, line, column, exit 2.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ruamel.yaml.comments import CommentedMap, CommentedSeq

from seqplan.domains import Value
from seqplan.errors import Location
from seqplan.expr import Expr
from seqplan.model import Model, TransitionKind, VarKind
from seqplan.runtime.script_reader import ScriptReader, parse_script, read_script

ACTIONS = ("drop", "delay", "freeze", "set", "do")


@dataclass(frozen=True)
class Delays:
    default: float = 0.5
    jitter: float = 0.0
    """Each delay is drawn from default × (1 ± jitter), uniformly, from the seed."""
    effects: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Fault:
    action: str
    """One of `ACTIONS`."""
    target: str = ""
    """The effect (drop, delay, do) or the resource (freeze)."""
    values: Mapping[str, Value] = field(default_factory=dict)
    """For `set`: measured variables and their new values."""
    at: float | None = None
    when: Expr | None = None
    seconds: float | None = None
    """`for:` of drop and freeze (None: for good), `by:` of delay."""
    location: Location | None = None

    def describe(self) -> str:
        what = self.target or ", ".join(f"{k}={v}" for k, v in self.values.items())
        return f"{self.action} {what}"


@dataclass(frozen=True)
class FaultScript:
    delays: Delays = field(default_factory=Delays)
    faults: tuple[Fault, ...] = ()


def load_faults(path: str | Path, model: Model) -> FaultScript:
    """Read a fault script for `model`; raises `ModelErrors` with every mistake located."""
    return load_faults_text(read_script(path, _Reader.what), model, str(path))


def load_faults_text(text: str, model: Model, file: str = "<faults>") -> FaultScript:
    reader = _Reader(text, file, model)
    script = reader.script(parse_script(reader))
    reader.sink.raise_if_any()
    return script


class _Reader(ScriptReader):
    what = "a fault script"

    def __init__(self, text: str, file: str, model: Model) -> None:
        super().__init__(text, file, model)
        self.effects = {t.name for t in model.all_transitions if t.kind is TransitionKind.EFFECT}

    def script(self, root: Any) -> FaultScript:
        if root is None:
            return FaultScript()
        if not isinstance(root, CommentedMap):
            self.error(
                "a fault script is a mapping with `delays:` and `faults:`",
                Location(self.file, 1, 1),
                "",
            )
            return FaultScript()
        for key in root:
            if key not in ("delays", "faults"):
                self.error(
                    f"unknown key '{key}' (expected delays or faults)",
                    self.key_at(root, str(key)),
                    str(key),
                )
        present = "delays" in root and root["delays"] is not None
        delays = self.delays(root["delays"], root) if present else Delays()
        faults: list[Fault] = []
        if "faults" in root and root["faults"] is not None:  # `faults:` alone: none
            items = root["faults"]
            if not isinstance(items, CommentedSeq):
                self.error("`faults:` is a list of faults", self.value_at(root, "faults"), "faults")
            else:
                for index, item in enumerate(items):
                    fault = self.fault(item, items, index)
                    if fault is not None:
                        faults.append(fault)
        return FaultScript(delays, tuple(faults))

    def delays(self, node: Any, root: CommentedMap) -> Delays:
        if not isinstance(node, CommentedMap):
            self.error(
                "`delays:` is a mapping (default, jitter, effects)",
                self.value_at(root, "delays"),
                "delays",
            )
            return Delays()
        default, jitter, effects = 0.5, 0.0, {}
        for key in node:
            path = f"delays.{key}"
            if key == "default":
                default = self.duration(node, "default", path) or default
            elif key == "jitter":
                value = node["jitter"]
                if (
                    isinstance(value, int | float)
                    and not isinstance(value, bool)
                    and 0 <= value < 1
                ):
                    jitter = float(value)
                else:
                    self.error(
                        "jitter is a fraction from 0 up to (not including) 1, like 0.2",
                        self.value_at(node, "jitter"),
                        path,
                    )
            elif key == "effects" and not isinstance(node["effects"], CommentedMap):
                self.error(
                    "`effects:` maps effects to their delays, like {conveyor.arrive: 1s}",
                    self.value_at(node, "effects"),
                    path,
                )
            elif key == "effects":
                table = node["effects"]
                for name in table:
                    where = self.key_at(table, str(name))
                    if name not in self.effects:
                        self.error(
                            f"unknown effect '{name}'{self.effect_hint()}", where, f"{path}.{name}"
                        )
                        continue
                    seconds = self.duration(table, str(name), f"{path}.{name}")
                    if seconds is not None:
                        effects[str(name)] = seconds
            else:
                self.error(
                    f"unknown key '{key}' (expected default, jitter or effects)",
                    self.key_at(node, str(key)),
                    path,
                )
        return Delays(default, jitter, effects)

    def effect_hint(self) -> str:
        names = sorted(self.effects)
        shown = ", ".join(names[:8]) + (", ..." if len(names) > 8 else "")
        return f" (the model's effects: {shown})" if names else " (the model has no effects)"

    def fault(self, item: Any, items: CommentedSeq, index: int) -> Fault | None:
        path = f"faults[{index}]"
        if not isinstance(item, CommentedMap):
            line, column = items.lc.item(index)
            self.error(
                "a fault is a mapping like {at: 2s, drop: conveyor.arrive}",
                self.at(line, column),
                path,
            )
            return None
        action = self.one_action(item, path, "fault", ACTIONS, ("for", "by"))
        if action is None:
            return None
        where = self.at(item.lc.line, item.lc.col)
        at = self.duration(item, "at", f"{path}.at") if "at" in item else None
        when = self.condition(item, f"{path}.when") if "when" in item else None
        seconds = None
        extra = {"drop": "for", "freeze": "for", "delay": "by"}.get(action)
        for key in ("for", "by"):
            if key in item and key != extra:
                self.error(f"`{key}:` does not go with {action}", self.key_at(item, key), path)
        if extra is not None and extra in item:
            seconds = self.duration(item, extra, f"{path}.{extra}")
        if action == "delay" and "by" not in item:
            self.error("a delay needs `by:` (how much later, like 3s)", where, path)
        target, values = "", {}
        if action in ("drop", "delay", "do"):
            target = self.effect(item, action, path)
        elif action == "freeze":
            target = self.resource(item, path)
        else:
            values = self.assignments(
                item, "set", path, (VarKind.MEASURED,), "the world changes measured variables only"
            )
        return Fault(action, target, values, at, when, seconds, where)

    def effect(self, item: CommentedMap, key: str, path: str) -> str:
        if not isinstance(item[key], str):
            self.error(
                f"`{key}:` names one effect, like conveyor.arrive",
                self.value_at(item, key),
                f"{path}.{key}",
            )
            return ""
        name = str(item[key])
        if name not in self.effects:
            self.error(
                f"unknown effect '{name}'{self.effect_hint()}",
                self.value_at(item, key),
                f"{path}.{key}",
            )
        return name

    def resource(self, item: CommentedMap, path: str) -> str:
        name = str(item["freeze"])
        known = [r.name for r in self.model.resources]
        if not isinstance(item["freeze"], str):
            self.error(
                f"`freeze:` names one resource (the model's: {', '.join(known)})",
                self.value_at(item, "freeze"),
                f"{path}.freeze",
            )
        elif name not in known:
            self.error(
                f"unknown resource '{name}' (the model's: {', '.join(known)})",
                self.value_at(item, "freeze"),
                f"{path}.freeze",
            )
        return name
