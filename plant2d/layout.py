"""A cell's layout for plant2d (YAML beside the model): where the belt, the sensors, the
stands, the poses and the bolts are, and which body or sensor serves which model variable.

The layout is data, not code, so a cell is rearranged without touching the engine. It is
read like a fault script (`runtime/script_reader.py`): every mistake is located (file, line,
column) and the CLI exits with 2. Reading it against a model also checks the bindings: a
signal that commands the world binds a goal variable, one that measures it a measured
variable, each with the domain the world gives it; every goal and measured variable of a
served resource is served (estimated and decision variables are the controller's memory,
not the plant's). See `examples/*.plant2d.yaml` for the keys of every section.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ruamel.yaml.comments import CommentedMap, CommentedSeq

from seqplan.domains import BoolDomain, EnumDomain
from seqplan.errors import Location
from seqplan.model import Model, VarKind
from seqplan.runtime.script_reader import ScriptReader, parse_script, read_script

Point = tuple[float, float]
Rect = tuple[float, float, float, float]


@dataclass(frozen=True)
class Binding:
    """One model variable served by one signal of the world."""

    variable: str
    signal: str
    """`component.key`, like `belt.motor`."""
    goal: bool
    """True: the controller commands it; False: the world measures it."""
    values: tuple[str, ...] | None
    """The world's values for an enumeration; None for a boolean."""
    location: Location


@dataclass(frozen=True)
class Component:
    """One thing of the cell: its section (`belts`), name and the values of its keys."""

    section: str
    name: str
    values: Mapping[str, Any]
    location: Location

    def get(self, key: str, default: Any = None) -> Any:
        return self.values.get(key, default)


@dataclass(frozen=True)
class Layout:
    file: str
    dt: float = 1 / 120
    gravity: float = 9.81
    bounds: Rect = (0.0, 0.0, 4.0, 3.0)
    floor: float | None = None
    components: tuple[Component, ...] = ()
    bindings: tuple[Binding, ...] = ()
    by_variable: Mapping[str, Binding] = field(default_factory=dict)

    def section(self, name: str) -> list[Component]:
        return [c for c in self.components if c.section == name]

    @property
    def resources(self) -> frozenset[str]:
        return frozenset(b.variable.split(".", 1)[0] for b in self.bindings)


# what each section's keys hold ----------------------------------------------------------

POINT, SIZE, NUMBER, FRACTION, TEXT, POINTS, RECT, NAMES, TASKS = (
    "point",
    "size",
    "number",
    "fraction",
    "text",
    "points",
    "rect",
    "names",
    "tasks",
)


@dataclass(frozen=True)
class Signal:
    """A key that binds a model variable: commanded (`goal`) or measured by the world, with
    the world's values (None: bool) computed from the component and the layout."""

    goal: bool
    values: Callable[[Mapping[str, Any], Mapping[str, list[str]]], tuple[str, ...] | None]


def _bool(_: Mapping[str, Any], __: Mapping[str, list[str]]) -> None:
    return None


def _fixed(*names: str) -> Callable[[Mapping[str, Any], Mapping[str, list[str]]], tuple[str, ...]]:
    return lambda _, __: names


def _keys(key: str, *extra: str) -> Callable[[Mapping[str, Any], Mapping[str, list[str]]], Any]:
    return lambda values, _: tuple(values.get(key) or {}) + extra


def _section(name: str, *extra: str) -> Callable[[Mapping[str, Any], Mapping[str, list[str]]], Any]:
    return lambda _, names: (*extra, *names.get(name, []))


def _listed(key: str, *extra: str) -> Callable[[Mapping[str, Any], Mapping[str, list[str]]], Any]:
    return lambda values, _: (*extra, *(values.get(key) or []))


def _colors(values: Mapping[str, Any], names: Mapping[str, list[str]]) -> tuple[str, ...]:
    return ("none", *values.get("colors", []))


BOLTS = tuple(f"b{k}" for k in range(1, 10))
"""The names an engine's bolts may have: each is also the key of its signal."""
GOAL_BOOL = Signal(True, _bool)
SEEN_BOOL = Signal(False, _bool)

SCHEMA: dict[str, dict[str, str | Signal]] = {
    "belts": {"from": POINT, "to": POINT, "speed": NUMBER, "motor": GOAL_BOOL},
    "products": {"at": POINT, "size": SIZE, "color": TEXT, "mass": NUMBER},
    "eyes": {"at": POINT, "size": SIZE, "sees": SEEN_BOOL},
    "bins": {"at": POINT, "size": SIZE, "full": SEEN_BOOL},
    "walls": {"from": POINT, "to": POINT},
    "robots": {
        "home": TEXT,
        "poses": POINTS,
        "speed": NUMBER,
        "travel": NUMBER,
        "clearance": NUMBER,
        "reach": NUMBER,
        "target": Signal(True, _keys("poses")),
        "pose": Signal(False, _keys("poses")),
        "grip": GOAL_BOOL,
        "holding": SEEN_BOOL,
        "lock": GOAL_BOOL,
        "locked": SEEN_BOOL,
        "tool": Signal(False, _section("tools", "none")),
    },
    "stands": {"at": POINT, "width": NUMBER},
    "tools": {
        "kind": TEXT,
        "stand": TEXT,
        "size": SIZE,
        "stands": NAMES,
        "close": GOAL_BOOL,
        "holding": SEEN_BOOL,
        "docked": SEEN_BOOL,
        "run": GOAL_BOOL,
        "running": SEEN_BOOL,
        "at": Signal(False, _listed("stands", "robot")),
    },
    "cameras": {
        "view": RECT,
        "colors": NAMES,
        "stands": NAMES,
        "trigger": GOAL_BOOL,
        "color": Signal(False, _colors),
        "found": Signal(False, _listed("stands", "none")),
    },
    "agvs": {
        "outside": NUMBER,
        "station": NUMBER,
        "y": NUMBER,
        "size": SIZE,
        "speed": NUMBER,
        "accel": NUMBER,
        "drive": GOAL_BOOL,
        "dest": Signal(True, _fixed("outside", "station")),
        "at": Signal(False, _fixed("outside", "between", "station")),
    },
    "engines": {
        "agv": TEXT,
        "size": SIZE,
        "bolts": POINTS,
        "tighten": NUMBER,
        "bolts_in": SEEN_BOOL,
        "filters": SEEN_BOOL,
        **{bolt: Signal(False, _fixed("robot", "hand", "loose")) for bolt in BOLTS},
    },
    "racks": {"at": POINT, "width": NUMBER},
    "frames": {
        "rack": TEXT,
        "size": SIZE,
        "at": Signal(False, _fixed("rack", "carried", "engine")),
    },
    "operators": {
        "start": POINT,
        "places": POINTS,
        "speed": NUMBER,
        "work": NUMBER,
        "jitter": FRACTION,
        "task": Signal(True, _keys("tasks")),
        "at": Signal(False, _keys("places")),
        "guiding": SEEN_BOOL,
        "tasks": TASKS,
    },
    "zones": {"rect": RECT},
}
"""Every section, its keys and what they hold. Engines' bolt signals are `b1`..`b9`, named
after the bolts."""

REQUIRED: dict[str, tuple[str, ...]] = {
    "belts": ("from", "to", "speed"),
    "products": ("at", "size"),
    "eyes": ("at", "size"),
    "bins": ("at", "size"),
    "walls": ("from", "to"),
    "robots": ("home", "poses", "speed"),
    "stands": ("at",),
    "tools": ("kind", "stand", "size"),
    "cameras": ("view",),
    "agvs": ("outside", "station", "size", "speed"),
    "engines": ("agv", "size"),
    "racks": ("at",),
    "frames": ("rack", "size"),
    "operators": ("start", "places", "speed"),
    "zones": ("rect",),
}
TASK_KEYS = ("go", "guide", "place_bolts", "tighten", "filters")
TOOL_KINDS = ("gripper", "nutrunner")
WORLD_KEYS = ("dt", "gravity", "bounds", "floor")


def default_layout_path(model_path: str | Path) -> Path:
    """`cell.yaml` → `cell.plant2d.yaml`."""
    path = Path(model_path)
    stem = path.name[: -len(path.suffix)] if path.suffix else path.name
    return path.with_name(f"{stem}.plant2d.yaml")


def load_layout(path: str | Path, model: Model) -> Layout:
    """Read a layout for `model`; raises `ModelErrors` with every mistake located."""
    return load_layout_text(read_script(path, _Reader.what), model, str(path))


def load_layout_text(text: str, model: Model, file: str = "<layout>") -> Layout:
    reader = _Reader(text, file, model)
    root = parse_script(reader)
    layout = reader.layout(root)
    reader.sink.raise_if_any()
    return layout


def check_model(layout: Layout, model: Model) -> None:
    """The model still has what the layout serves (after a model change, say); raises
    `ModelErrors` located at the bindings otherwise."""
    reader = _Reader("", layout.file, model)
    reader.check(list(layout.bindings), Location(layout.file, 1, 1))
    reader.sink.raise_if_any()


class _Reader(ScriptReader):
    what = "a plant2d layout"

    def layout(self, root: Any) -> Layout:
        start = Location(self.file, 1, 1)
        if not isinstance(root, CommentedMap):
            self.error(
                "a plant2d layout is a mapping of sections (world, belts, robots, ...)", start, ""
            )
            return Layout(self.file)
        if not self.names_only(root, ""):
            return Layout(self.file)
        world: dict[str, Any] = {}
        components: list[Component] = []
        for key in root:
            name = str(key)
            if name == "world":
                world = self.world(root)
            elif name in SCHEMA:
                components += self.components(root, name)
            else:
                self.error(
                    f"unknown section '{name}' (expected world, {', '.join(SCHEMA)})",
                    self.key_at(root, name),
                    name,
                )
        names: dict[str, list[str]] = {}
        for component in components:
            names.setdefault(component.section, []).append(component.name)
        self.references(components, names)
        bindings = self.bindings(root, components, names)
        self.check(bindings, start)
        return Layout(
            self.file,
            dt=world.get("dt", 1 / 120),
            gravity=world.get("gravity", 9.81),
            bounds=world.get("bounds", (0.0, 0.0, 4.0, 3.0)),
            floor=world.get("floor"),
            components=tuple(components),
            bindings=tuple(bindings),
            by_variable={b.variable: b for b in bindings},
        )

    def names_only(self, node: Any, path: str) -> bool:
        """Every key of every mapping is a name (`1:`, `null:` or `[a]:` are mistakes, and
        the rest of the reader indexes by name)."""
        clean = True
        if isinstance(node, CommentedMap):
            for key in node:
                if not isinstance(key, str):
                    where = self.at(node.lc.line, node.lc.col)
                    self.error(f"a key is a name, not {key!r}", where, path)
                    clean = False
                else:
                    clean = self.names_only(node[key], f"{path}.{key}".lstrip(".")) and clean
        elif isinstance(node, CommentedSeq):
            for index, item in enumerate(node):
                clean = self.names_only(item, f"{path}[{index}]") and clean
        return clean

    def world(self, root: CommentedMap) -> dict[str, Any]:
        node = root["world"]
        if not isinstance(node, CommentedMap):
            self.error(
                "`world:` is a mapping (dt, gravity, bounds, floor)",
                self.value_at(root, "world"),
                "world",
            )
            return {}
        found: dict[str, Any] = {}
        for key in node:
            name = str(key)
            path = f"world.{name}"
            if name in ("dt", "gravity", "floor"):
                number = self.number(
                    node, name, path, positive=name == "dt", any_sign=name == "floor"
                )
                if number is not None and name == "dt" and number > 0.1:
                    self.error(
                        "dt is at most 0.1 s (like 0.008333 for 120 steps a second)",
                        self.value_at(node, name),
                        path,
                    )
                elif number is not None:
                    found[name] = number
            elif name == "bounds":
                rect = self.rect(node, name, path)
                if rect is not None:
                    found[name] = rect
            else:
                self.error(
                    f"unknown key '{name}' (expected {', '.join(WORLD_KEYS)})",
                    self.key_at(node, name),
                    path,
                )
        return found

    def components(self, root: CommentedMap, section: str) -> list[Component]:
        node = root[section]
        if node is None:
            return []
        if not isinstance(node, CommentedMap):
            self.error(
                f"`{section}:` maps names to their settings", self.value_at(root, section), section
            )
            return []
        found = []
        for key in node:
            name = str(key)
            path = f"{section}.{name}"
            item = node[key]
            where = self.key_at(node, name)
            if not isinstance(item, CommentedMap):
                self.error(
                    f"a mapping of {', '.join(SCHEMA[section])}",
                    self.value_at(node, name),
                    path,
                )
                continue
            values: dict[str, Any] = {}
            for item_key in item:
                kind = SCHEMA[section].get(str(item_key))
                if kind is None:
                    self.error(
                        f"unknown key '{item_key}' (expected {', '.join(SCHEMA[section])})",
                        self.key_at(item, str(item_key)),
                        f"{path}.{item_key}",
                    )
                    continue
                if isinstance(kind, Signal):
                    continue  # bindings are read once every component is known
                value = self.value(item, str(item_key), kind, f"{path}.{item_key}")
                if value is not None:
                    values[str(item_key)] = value
            missing = [k for k in REQUIRED[section] if k not in item]
            if missing:
                self.error(f"needs {', '.join(missing)}", where, path)
                continue
            found.append(Component(section, name, values, where))
        return found

    def value(self, item: CommentedMap, key: str, kind: str, path: str) -> Any:
        if kind == NUMBER:
            return self.number(item, key, path, positive=True)
        if kind == FRACTION:
            value = item[key]
            if isinstance(value, bool) or not isinstance(value, int | float) or not 0 <= value < 1:
                self.error(
                    f"`{key}:` is a fraction from 0 up to (not including) 1, like 0.1",
                    self.value_at(item, key),
                    path,
                )
                return None
            return float(value)
        if kind == POINT:
            return self.point(item, key, path)
        if kind == SIZE:
            size = self.point(item, key, path)
            if size is not None and min(size) <= 0:
                self.error(
                    "a size is [width, height], both above 0", self.value_at(item, key), path
                )
                return None
            return size
        if kind == RECT:
            return self.rect(item, key, path)
        if kind == TEXT:
            if not isinstance(item[key], str) or not item[key]:
                self.error(f"`{key}:` is a name", self.value_at(item, key), path)
                return None
            return str(item[key])
        if kind == NAMES:
            node = item[key]
            if not isinstance(node, CommentedSeq) or not all(isinstance(v, str) for v in node):
                self.error(
                    f"`{key}:` is a list of names, like [a, b]", self.value_at(item, key), path
                )
                return None
            return [str(v) for v in node]
        if kind == POINTS:
            node = item[key]
            if not isinstance(node, CommentedMap) or not node:
                self.error(
                    f"`{key}:` maps names to points, like {{home: [1, 2]}}",
                    self.value_at(item, key),
                    path,
                )
                return None
            points = {}
            for name in node:
                point = self.point(node, str(name), f"{path}.{name}")
                if point is not None:
                    points[str(name)] = point
            return points
        if kind == TASKS:
            return self.tasks(item, key, path)
        return None

    def number(
        self,
        item: CommentedMap,
        key: str,
        path: str,
        *,
        positive: bool = False,
        any_sign: bool = False,
    ) -> float | None:
        value = item[key]
        if isinstance(value, bool) or not isinstance(value, int | float) or value != value:
            self.error(f"`{key}:` is a number", self.value_at(item, key), path)
            return None
        if abs(value) > 1e6 or (not any_sign and (value <= 0 if positive else value < 0)):
            self.error(
                f"`{key}:` is a number above 0 and at most 1e6", self.value_at(item, key), path
            )
            return None
        return float(value)

    def point(self, item: CommentedMap, key: str, path: str) -> Point | None:
        node = item[key]
        if (
            not isinstance(node, CommentedSeq)
            or len(node) != 2
            or not all(
                isinstance(v, int | float) and not isinstance(v, bool) and abs(v) <= 1e4
                for v in node
            )
        ):
            self.error(
                f"`{key}:` is [x, y] in metres, like [1.5, 0.8]", self.value_at(item, key), path
            )
            return None
        return (float(node[0]), float(node[1]))

    def rect(self, item: CommentedMap, key: str, path: str) -> Rect | None:
        node = item[key]
        if (
            not isinstance(node, CommentedSeq)
            or len(node) != 4
            or not all(
                isinstance(v, int | float) and not isinstance(v, bool) and abs(v) <= 1e4
                for v in node
            )
            or not (node[0] < node[2] and node[1] < node[3])
        ):
            self.error(
                f"`{key}:` is [x_min, y_min, x_max, y_max] in metres, like [0, 0, 4, 3]",
                self.value_at(item, key),
                path,
            )
            return None
        return (float(node[0]), float(node[1]), float(node[2]), float(node[3]))

    def tasks(self, item: CommentedMap, key: str, path: str) -> dict[str, dict[str, Any]] | None:
        node = item[key]
        if not isinstance(node, CommentedMap) or not node:
            self.error(
                "`tasks:` maps each task to its work, like {lift: {go: left}}",
                self.value_at(item, key),
                path,
            )
            return None
        tasks: dict[str, dict[str, Any]] = {}
        for name in node:
            work = node[name]
            where = f"{path}.{name}"
            if not isinstance(work, CommentedMap):
                self.error(
                    f"a task's work is a mapping of {', '.join(TASK_KEYS)}",
                    self.value_at(node, str(name)),
                    where,
                )
                continue
            found: dict[str, Any] = {}
            for step in work:
                step_path = f"{where}.{step}"
                if step in ("go", "guide"):
                    text = self.value(work, str(step), TEXT, step_path)
                    if text is not None:
                        found[str(step)] = text
                elif step == "tighten":
                    names = self.value(work, "tighten", NAMES, step_path)
                    if names is not None:
                        found["tighten"] = names
                elif step in ("place_bolts", "filters"):
                    if not isinstance(work[step], bool):
                        self.error(
                            f"`{step}:` is true or false", self.value_at(work, str(step)), step_path
                        )
                    else:
                        found[str(step)] = work[step]
                else:
                    self.error(
                        f"unknown key '{step}' (expected {', '.join(TASK_KEYS)})",
                        self.key_at(work, str(step)),
                        step_path,
                    )
            tasks[str(name)] = found
        return tasks

    def references(self, components: list[Component], names: Mapping[str, list[str]]) -> None:
        """Names one component gives of another (a tool's stand, a robot's home pose)."""
        refs = {
            ("tools", "stand"): "stands",
            ("engines", "agv"): "agvs",
            ("frames", "rack"): "racks",
        }
        for c in components:
            for (section, key), target in refs.items():
                if (
                    c.section == section
                    and key in c.values
                    and c.values[key] not in names.get(target, [])
                ):
                    known = ", ".join(names.get(target, [])) or "none"
                    self.error(
                        f"no {target[:-1]} '{c.values[key]}' (the layout's: {known})",
                        c.location,
                        f"{c.section}.{c.name}.{key}",
                    )
            for key in ("stands",):
                for stand in c.values.get(key, []) if c.section in ("tools", "cameras") else []:
                    if stand not in names.get("stands", []):
                        self.error(
                            f"no stand '{stand}' "
                            f"(the layout's: {', '.join(names.get('stands', []))})",
                            c.location,
                            f"{c.section}.{c.name}.stands",
                        )
            if (
                c.section == "robots"
                and "poses" in c.values
                and c.values.get("home") not in c.values["poses"]
            ):
                self.error(
                    f"'{c.values.get('home')}' is not one of its poses",
                    c.location,
                    f"robots.{c.name}.home",
                )
            if c.section == "tools" and c.values.get("kind") not in TOOL_KINDS:
                self.error(
                    f"a tool's kind is one of {', '.join(TOOL_KINDS)}",
                    c.location,
                    f"tools.{c.name}.kind",
                )
            for bolt in c.values.get("bolts", {}) if c.section == "engines" else ():
                if bolt not in BOLTS:
                    self.error(
                        f"bolts are named {BOLTS[0]} to {BOLTS[-1]} (their signals' keys); "
                        f"'{bolt}' is not",
                        c.location,
                        f"engines.{c.name}.bolts.{bolt}",
                    )
            bolts = {b for e in components if e.section == "engines" for b in e.get("bolts", {})}
            for task, work in (c.values.get("tasks") or {}).items():
                for bolt in work.get("tighten", []):
                    if bolt not in bolts:
                        self.error(f"no bolt '{bolt}' on an engine", c.location, f"{c.name}.{task}")
                if "guide" in work and work["guide"] not in names.get("frames", []):
                    self.error(
                        f"no frame '{work['guide']}' to guide", c.location, f"{c.name}.{task}"
                    )
            if c.section == "operators" and "tasks" in c.values and "places" in c.values:
                for task, work in (c.values["tasks"] or {}).items():
                    if "go" in work and work["go"] not in c.values["places"]:
                        self.error(
                            f"no place '{work['go']}' "
                            f"(its places: {', '.join(c.values['places'])})",
                            c.location,
                            f"operators.{c.name}.tasks.{task}",
                        )

    def bindings(
        self, root: CommentedMap, components: list[Component], names: Mapping[str, list[str]]
    ) -> list[Binding]:
        found: list[Binding] = []
        for component in components:
            node = root[component.section][component.name]
            for key in node:
                kind = SCHEMA[component.section].get(str(key))
                if not isinstance(kind, Signal):
                    continue
                path = f"{component.section}.{component.name}.{key}"
                where = self.value_at(node, str(key))
                variable = node[key]
                if not isinstance(variable, str) or variable not in self.model.variables:
                    self.error(
                        f"`{key}:` names a variable of the model, like conveyor.motor; "
                        f"'{variable}' is not one",
                        where,
                        path,
                    )
                    continue
                values = kind.values(component.values, names)
                found.append(Binding(variable, f"{component.name}.{key}", kind.goal, values, where))
        return found

    def check(self, bindings: list[Binding], start: Location) -> None:
        seen: dict[str, Binding] = {}
        for b in bindings:
            variable = self.model.variables.get(b.variable)
            if variable is None:
                self.error(f"the model has no variable {b.variable}", b.location, b.signal)
                continue
            if b.variable in seen:
                self.error(
                    f"{b.variable} is served twice (also by {seen[b.variable].signal})",
                    b.location,
                    b.signal,
                )
            seen[b.variable] = b
            want = VarKind.GOAL if b.goal else VarKind.MEASURED
            if variable.kind is not want:
                what = "commands the world" if b.goal else "measures the world"
                self.error(
                    f"{b.signal} {what}: it serves a {want.value} variable, and "
                    f"{b.variable} is {variable.kind.value}",
                    b.location,
                    b.signal,
                )
                continue
            domain = variable.domain
            if b.values is None and not isinstance(domain, BoolDomain):
                self.error(f"{b.signal} is a bool; {b.variable} is {domain}", b.location, b.signal)
            elif b.values is not None and not (
                isinstance(domain, EnumDomain) and set(domain.names) == set(b.values)
            ):
                self.error(
                    f"{b.signal} takes the values {{{', '.join(b.values)}}}; "
                    f"{b.variable} is {domain}",
                    b.location,
                    b.signal,
                )
        served = {b.variable.split(".", 1)[0] for b in bindings}
        for resource in self.model.resources:
            wanted = [
                v.name for v in resource.variables if v.kind in (VarKind.GOAL, VarKind.MEASURED)
            ]
            if not wanted:
                continue
            missing = [n for n in wanted if n not in seen]
            if resource.name not in served:
                self.error(
                    f"the layout serves no variable of resource {resource.name} "
                    f"(it needs {', '.join(wanted)})",
                    start,
                    resource.name,
                )
            elif missing:
                self.error(
                    f"the layout serves resource {resource.name} but not {', '.join(missing)}",
                    start,
                    resource.name,
                )
