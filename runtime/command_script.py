"""A script of operator commands for a headless run (`seqplan run --commands FILE`).

```yaml
commands:
  - {at: 5s, hold: lift_frame, by: anna, why: "the frame is caught on the rack"}
  - {when: "frame.at == rack", release: lift_frame}
  - {at: 8s, pause: cell}
  - {at: 9s, resume: cell}
  - {at: 12s, correct: {product: none}, why: "taken off the belt by hand"}
  - {when: "conveyor.s1", clear: conveyor.arrive}
  - {at: 1s, start: assemble}      # also cancel (a name or #number) and restart
  - {when: "nutrunner.at == robot", confirm: nutrunner.put_back, by: anna}   # done by hand
  - {at: 20s, explain: tighten_b3} # a question: why not?
```

The fault script's family: each command is given once, at a time after the engine started
(`at`) or the first time a condition over the controller's state holds (`when`), and every
mistake is located in the file. What the model cannot mean (an unknown operation, a
measured variable to correct) is refused here, before the run; what depends on the moment
(releasing what is not held) is the engine's to refuse, and the answer is in the events.
"""

from __future__ import annotations

import asyncio
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ruamel.yaml.comments import CommentedMap, CommentedSeq

from seqplan.errors import Location
from seqplan.expr import Expr
from seqplan.model import Model, TransitionKind, VarKind
from seqplan.runtime import events as ev
from seqplan.runtime.commands import CELL, Action, Command
from seqplan.runtime.engine import Engine
from seqplan.runtime.script_reader import ScriptReader, parse_script, read_script
from seqplan.semantics import holds


@dataclass(frozen=True)
class Scripted:
    command: Command | None
    """None for `explain:` (a question, not a change)."""
    at: float | None = None
    when: Expr | None = None
    location: Location | None = None
    explain: str = ""
    """What to ask "why not?" about (`Engine.explain`)."""


@dataclass(frozen=True)
class CommandScript:
    commands: tuple[Scripted, ...] = ()

    @property
    def starts_intentions(self) -> bool:
        """Whether some command starts an intention (so a run without one has work)."""
        return any(
            s.command is not None and s.command.action in (Action.START, Action.RESTART)
            for s in self.commands
        )

    def attach(self, engine: Engine) -> None:
        """Give each command to `engine` at its time or on its condition, from the loop (never
        inside another event's handling)."""
        pending = [s for s in self.commands if s.when is not None]
        timed = [s.at for s in self.commands if s.at is not None]
        if timed:  # the run waits for the last of them before it may end by itself
            engine.expect_until(max(timed))

        def give(scripted: Scripted) -> None:
            if scripted.command is None:
                engine.explain(scripted.explain)
            else:
                engine.command(scripted.command)

        def listen(event: ev.Event) -> None:
            if isinstance(event, ev.EngineStarted):
                loop = asyncio.get_running_loop()
                for scripted in self.commands:
                    if scripted.at is not None:
                        loop.call_later(scripted.at, give, scripted)
            if isinstance(event, ev.EngineStarted | ev.StateChanged) and pending:
                for scripted in list(pending):
                    assert scripted.when is not None
                    if holds(scripted.when, engine.runner.state):
                        pending.remove(scripted)
                        asyncio.get_running_loop().call_soon(give, scripted)

        engine.bus.listen(listen)


def load_commands(path: str | Path, model: Model) -> CommandScript:
    """Read a command script for `model`; raises `ModelErrors` with every mistake located."""
    return load_commands_text(read_script(path, _Reader.what), model, str(path))


def load_commands_text(text: str, model: Model, file: str = "<commands>") -> CommandScript:
    reader = _Reader(text, file, model)
    script = reader.script(parse_script(reader))
    reader.sink.raise_if_any()
    return script


EXPLAIN = "explain"
"""Not a command: asks why a transition, operation or intention does not go on."""
ACTIONS = (*(a.value for a in Action), EXPLAIN)


class _Reader(ScriptReader):
    what = "a command script"

    def __init__(self, text: str, file: str, model: Model) -> None:
        super().__init__(text, file, model)
        self.names: Mapping[Action, list[str]] = {
            Action.HOLD: [o.name for o in model.operations],
            Action.RELEASE: [o.name for o in model.operations],
            Action.PAUSE: [CELL],
            Action.RESUME: [CELL],
            Action.START: [i.name for i in model.intentions],
            Action.CANCEL: [i.name for i in model.intentions],
            Action.RESTART: [i.name for i in model.intentions],
            Action.CLEAR: sorted(
                t.name for t in model.all_transitions if t.kind is TransitionKind.EFFECT
            ),
            Action.CONFIRM: sorted(
                t.name for t in model.all_transitions if t.kind is TransitionKind.MAINTENANCE
            ),
            Action.ACK: sorted(
                t.name
                for t in model.all_transitions
                if t.kind is TransitionKind.EFFECT
                and t.resource in {r.name for r in model.resources if r.operator}
            ),
        }

    def script(self, root: Any) -> CommandScript:
        if root is None:
            return CommandScript()
        if not isinstance(root, CommentedMap) or list(root) != ["commands"]:
            where = Location(self.file, 1, 1)
            if isinstance(root, CommentedMap):
                extra = [k for k in root if k != "commands"]
                if extra:
                    where = self.key_at(root, str(extra[0]))
            self.error("a command script is a mapping with one key, `commands:`", where, "")
            return CommandScript()
        items = root["commands"]
        if items is None:
            return CommandScript()
        if not isinstance(items, CommentedSeq):
            self.error(
                "`commands:` is a list of commands", self.value_at(root, "commands"), "commands"
            )
            return CommandScript()
        found = [self.command(item, items, i) for i, item in enumerate(items)]
        return CommandScript(tuple(c for c in found if c is not None))

    def command(self, item: Any, items: CommentedSeq, index: int) -> Scripted | None:
        path = f"commands[{index}]"
        if not isinstance(item, CommentedMap):
            line, column = items.lc.item(index)
            self.error(
                "a command is a mapping like {at: 5s, hold: lift_frame}",
                self.at(line, column),
                path,
            )
            return None
        name = self.one_action(item, path, "command", ACTIONS, ("by", "why"), mention=True)
        if name is None:
            return None
        where = self.at(item.lc.line, item.lc.col)
        at = self.duration(item, "at", f"{path}.at") if "at" in item else None
        when = self.condition(item, f"{path}.when") if "when" in item else None
        texts = {k: self.text(item, k, path) for k in ("by", "why") if k in item}
        if name == EXPLAIN:
            return Scripted(None, at, when, where, self.subject(item, path))
        action = Action(name)
        target, values = "", {}
        if action is Action.CORRECT:
            values = self.assignments(
                item,
                "correct",
                path,
                (VarKind.ESTIMATED, VarKind.DECISION),
                "corrections are for estimated and decision variables",
            )
        else:
            target = self.target(item, action, path)
        command = Command(
            action, target, values, texts.get("by") or "operator", texts.get("why", "")
        )
        return Scripted(command, at, when, where)

    def subject(self, item: CommentedMap, path: str) -> str:
        value = item[EXPLAIN]
        known = {t.name for t in self.model.all_transitions}
        known |= {o.name for o in self.model.operations} | {i.name for i in self.model.intentions}
        known |= {t.name for o in self.model.operations for t in o.transitions()}
        name = str(value)
        base = name.split("#")[0] if "#" in name else name
        if not isinstance(value, str) or base not in known:
            self.error(
                f"`explain:` names a transition, operation or intention of the model, not '{name}'",
                self.value_at(item, EXPLAIN),
                f"{path}.{EXPLAIN}",
            )
        return name

    def text(self, item: CommentedMap, key: str, path: str) -> str:
        value = item[key]
        if not isinstance(value, str):
            self.error(f"`{key}:` is text", self.value_at(item, key), f"{path}.{key}")
            return ""
        return value

    def target(self, item: CommentedMap, action: Action, path: str) -> str:
        key = action.value
        value = item[key]
        known = self.names[action]
        shown = ", ".join(known[:10]) + (", ..." if len(known) > 10 else "") or "none"
        name = str(value)
        is_instance = action is Action.CANCEL and name.startswith("#") and name[1:].isdigit()
        if not isinstance(value, str) or not (name in known or is_instance):
            what = {
                Action.HOLD: "operation",
                Action.RELEASE: "operation",
                Action.CLEAR: "effect",
                Action.CONFIRM: "maintenance transition",
                Action.ACK: "effect of an operator resource",
            }.get(action, "intention")
            if action in (Action.PAUSE, Action.RESUME):
                message = f"`{key}:` takes `{CELL}` (the whole cell)"
            else:
                message = f"unknown {what} '{name}' (the model's: {shown})"
                if action is Action.CANCEL:
                    message += ", or an instance like #2"
            self.error(message, self.value_at(item, key), f"{path}.{key}")
        return name
