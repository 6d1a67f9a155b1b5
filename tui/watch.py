"""`seqplan run --watch`: the model file is watched while the cell runs (SEMANTICS §11).

Every half second of the run's clock the file's modification time is looked at. A changed
file is loaded and its guards extracted (in a worker thread in real time, so the loop never
waits for it; inline in virtual time, where the loop's clock does not move meanwhile); a
model that loads is given to the engine, which takes it or refuses it whole, and the
plant follows it. A model that does not load, or a change the engine refuses, is reported
with its located errors on standard error, and the old model runs on.
"""

from __future__ import annotations

import asyncio
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from seqplan.adhoc import with_goal_intention
from seqplan.backends import with_guards
from seqplan.errors import ModelErrors
from seqplan.model import Model
from seqplan.python_models import load_any_model
from seqplan.runtime import events as ev
from seqplan.runtime.discrete_plant import DiscretePlant
from seqplan.runtime.engine import Engine

PERIOD = 0.5
"""Seconds of the run's clock between two looks at the file."""


class ModelWatcher:
    def __init__(
        self,
        path: Path,
        plant: DiscretePlant,
        *,
        goal: str | None,
        virtual: bool,
        errors: TextIO | None = None,
    ) -> None:
        self.path = path
        self.plant = plant
        self.goal = goal
        self.virtual = virtual
        self.errors = errors or sys.stderr
        self._seen = self._stamp()
        self._busy = False

    def _stamp(self) -> float | None:
        try:
            return self.path.stat().st_mtime
        except OSError:
            return None

    def attach(self, engine: Engine) -> None:
        def listen(event: ev.Event) -> None:
            if isinstance(event, ev.EngineStarted):
                asyncio.get_running_loop().call_later(PERIOD, self._look, engine)

        engine.bus.listen(listen)

    def _look(self, engine: Engine) -> None:
        loop = asyncio.get_running_loop()
        loop.call_later(PERIOD, self._look, engine)
        stamp = self._stamp()
        if stamp is None or stamp == self._seen or self._busy:
            return
        self._seen = stamp
        if self.virtual:
            self._apply(engine, self._load)
            return
        self._busy = True
        future = loop.run_in_executor(None, self._load)
        future.add_done_callback(lambda done: self._landed(engine, done))

    def _landed(self, engine: Engine, done: asyncio.Future[Model | ModelErrors]) -> None:
        self._busy = False
        result = done.result()
        self._apply(engine, lambda: result)

    def _load(self) -> Model | ModelErrors:
        """The changed model, with the run's `--goal` and its guards; or its errors."""
        try:
            model = load_any_model(self.path)
            if self.goal is not None:
                model, _ = with_goal_intention(model, self.goal)
            return with_guards(model)
        except ModelErrors as errors:
            return errors

    def _apply(self, engine: Engine, load: Callable[[], Model | ModelErrors]) -> None:
        loaded = load()
        if isinstance(loaded, ModelErrors):
            self._report("the changed model does not load; the old one runs on", loaded)
            return
        try:
            engine.change_model(loaded, by=f"{self.path} (changed)")
        except ModelErrors as errors:
            self._report("the engine refused the changed model; the old one runs on", errors)
            return
        self.plant.change_model(loaded)
        engine.drivers_changed()

    def _report(self, what: str, errors: ModelErrors) -> None:
        self.errors.write(f"{what}:\n{errors.render()}\n")
        self.errors.flush()
