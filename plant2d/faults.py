"""The plant2d fault script (YAML): the discrete plant's format family, with the physics'
own actions.

```yaml
faults:
  - {when: "conveyor.between", lift: p1}          # a person takes product p1 away
  - {at: 2s, jam: belt, for: 3s}                  # the belt stops though its motor runs
  - {when: "frame.at == carried", drop_tool: robot}   # the tool changer lets go
  - {at: 1s, drop_tool: gripper}                  # knocked off the arm or its stand
  - {at: 5s, freeze: robot, for: 4s}              # the device hangs: no motion, no heartbeat
  - {at: 1s, stick: {conveyor.s2: false}, for: 10s}   # a sensor reads a value, whatever is
  - {at: 3s, disconnect: camera, for: 6s}         # its cable is cut: no heartbeat, readings, goals
  - {at: 20s, block: robot, for: 8s}              # the operator stands in the robot's way
  - {at: 4s, work: bolts_left}                    # the operator does a task unasked
```

Each fault fires once, at a time (`at`) or the first time a condition over the model's
variables holds (`when`: the measured ones as the plant sees them, the controller's memory
for the rest). `for:` limits jam, stick, freeze, disconnect and block (without it: for
good). Names are checked against the layout and the model; mistakes are located (file,
line, column) and exit 2, like a model's.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ruamel.yaml.comments import CommentedMap, CommentedSeq

from seqplan.errors import Location
from seqplan.model import Model, VarKind
from seqplan.plant2d.layout import Layout
from seqplan.runtime.faults import Fault
from seqplan.runtime.script_reader import ScriptReader, parse_script, read_script

ACTIONS = ("lift", "jam", "drop_tool", "freeze", "stick", "disconnect", "block", "work")
LIMITED = ("jam", "stick", "freeze", "disconnect", "block")
"""The actions `for:` goes with."""


@dataclass(frozen=True)
class PlantFaultScript:
    faults: tuple[Fault, ...] = ()


def load_plant_faults(path: str | Path, model: Model, layout: Layout) -> PlantFaultScript:
    """Read a plant2d fault script for `model` on `layout`; `ModelErrors`, located."""
    return load_plant_faults_text(read_script(path, _Reader.what), model, layout, str(path))


def load_plant_faults_text(
    text: str, model: Model, layout: Layout, file: str = "<faults>"
) -> PlantFaultScript:
    reader = _Reader(text, file, model, layout)
    script = reader.script(parse_script(reader))
    reader.sink.raise_if_any()
    return script


def targets(layout: Layout) -> dict[str, list[str]]:
    """What each action (but `stick`) may name in this layout: products, belts, robots and
    tools, resources, the robots a person can block, the operators' tasks."""
    people = layout.section("operators")
    return {
        "lift": [c.name for c in layout.section("products")],
        "jam": [c.name for c in layout.section("belts")],
        "drop_tool": [c.name for c in (*layout.section("robots"), *layout.section("tools"))],
        "freeze": sorted(layout.resources),
        "disconnect": sorted(layout.resources),
        "block": [c.name for c in layout.section("robots")] if people else [],
        "work": sorted({t for p in people for t in (p.get("tasks") or {})}),
    }


class _Reader(ScriptReader):
    what = "a plant2d fault script"

    def __init__(self, text: str, file: str, model: Model, layout: Layout) -> None:
        super().__init__(text, file, model)
        self.names = targets(layout)
        self.layout = layout

    def script(self, root: Any) -> PlantFaultScript:
        if root is None:
            return PlantFaultScript()
        if not isinstance(root, CommentedMap):
            self.error("a fault script is a mapping with `faults:`", Location(self.file, 1, 1), "")
            return PlantFaultScript()
        for key in root:
            if key != "faults":
                hint = " (delays are the discrete plant's: plant2d takes its time from physics)"
                self.error(
                    f"unknown key '{key}' (expected faults)" + (hint if key == "delays" else ""),
                    self.key_at(root, str(key)),
                    str(key),
                )
        faults: list[Fault] = []
        items = root.get("faults")
        if items is None:
            return PlantFaultScript()
        if not isinstance(items, CommentedSeq):
            self.error("`faults:` is a list of faults", self.value_at(root, "faults"), "faults")
            return PlantFaultScript()
        for index, item in enumerate(items):
            fault = self.fault(item, items, index)
            if fault is not None:
                faults.append(fault)
        return PlantFaultScript(tuple(faults))

    def fault(self, item: Any, items: CommentedSeq, index: int) -> Fault | None:
        path = f"faults[{index}]"
        if not isinstance(item, CommentedMap):
            line, column = items.lc.item(index)
            self.error("a fault is a mapping like {at: 2s, jam: belt}", self.at(line, column), path)
            return None
        action = self.one_action(item, path, "fault", ACTIONS, ("for",))
        if action is None:
            return None
        where = self.at(item.lc.line, item.lc.col)
        at = self.duration(item, "at", f"{path}.at") if "at" in item else None
        when = self.condition(item, f"{path}.when") if "when" in item else None
        seconds = None
        if "for" in item:
            if action not in LIMITED:
                self.error(f"`for:` does not go with {action}", self.key_at(item, "for"), path)
            else:
                seconds = self.duration(item, "for", f"{path}.for")
        if action == "stick":
            values = self.assignments(
                item, "stick", path, (VarKind.MEASURED,), "only what is measured can stick"
            )
            for name in values:
                if name not in self.layout.by_variable:
                    self.error(
                        f"{name} is not served by the layout", self.value_at(item, "stick"), path
                    )
            return Fault(action, "", values, at, when, seconds, where)
        return Fault(action, self.target(item, action, path), {}, at, when, seconds, where)

    def target(self, item: CommentedMap, action: str, path: str) -> str:
        value = item[action]
        known = self.names[action]
        listing = ", ".join(known) if known else "none in this layout"
        if not isinstance(value, str) or value not in known:
            self.error(
                f"`{action}:` names one of: {listing}; '{value}' is not one",
                self.value_at(item, action),
                f"{path}.{action}",
            )
            return ""
        return value
