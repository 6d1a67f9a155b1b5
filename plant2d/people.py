"""The people of a plant2d world at work: where each walks, and the work they do there.

A person's task (the instruction on the screen, or work done unasked) becomes a `Job`: a
place to walk to and steps in order (guide the frame, place the bolts, tighten bolts, fit
the filters), each taking the person's `work` time (± `jitter`, drawn from the world's
seed). A step is skipped when what it does is done already, and waits while it cannot be
done (no frame held, no engine at the station).
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping

from seqplan.plant2d.layout import Point
from seqplan.plant2d.parts import Agv, Engine, Frame, Job, Person, Robot, Tool


def job_for(person: Person, task: str) -> Job | None:
    """The walk and the work in order for one of the person's tasks (None: not theirs)."""
    work = person.tasks.get(task)
    if work is None:
        return None
    steps: list[str] = []
    if work.get("guide"):
        steps.append(f"guide:{work['guide']}")
    if work.get("place_bolts"):
        steps.append("place_bolts")
    tighten = work.get("tighten")
    if isinstance(tighten, list):
        steps += [f"tighten:{b}" for b in tighten]
    if work.get("filters"):
        steps.append("filters")
    go = work.get("go")
    return Job(str(go) if go is not None else None, steps)


def station_engine(agvs: Mapping[str, Agv]) -> Engine | None:
    """The engine docked at the station, if one is."""
    for agv in agvs.values():
        if agv.at == "station" and agv.engine is not None:
            return agv.engine
    return None


def _takes(person: Person, step: str) -> float:
    if step.startswith("guide:"):
        return person.work / 2
    if step in ("place_bolts", "filters"):
        return person.work * 2
    return person.work


class Crew:
    """What the world's people do each step, over the world's own parts (shared, not
    copied: the world adds frames and engines as they come)."""

    def __init__(
        self,
        *,
        robots: Mapping[str, Robot],
        frames: Mapping[str, Frame],
        tools: Mapping[str, Tool],
        agvs: Mapping[str, Agv],
        frozen: set[str],
        dt: float,
        seeded: random.Random,
    ) -> None:
        self.robots = robots
        self.frames = frames
        self.tools = tools
        self.agvs = agvs
        self.frozen = frozen
        self.dt = dt
        self.random = seeded

    def step(self, person: Person, time: float) -> None:
        """One world step of a person: walk toward the work, then do it."""
        body = person.body
        if person.name in self.frozen:
            body.velocity = (0.0, 0.0)
            return
        if person.blocking > time and person.block_robot is not None:
            arm = self.robots[person.block_robot]
            goal: Point | None = (arm.poses[arm.target][0], body.position.y)
        else:
            person.block_robot = None
            job = person.job
            goal = None if job is None or job.go is None else person.places[job.go]
            if person.guiding and (
                job is None or not any(s.startswith("guide:") for s in job.steps)
            ):
                person.guiding = False  # let go of the frame when the task is over
        if goal is not None:
            dx = goal[0] - body.position.x
            if abs(dx) <= person.speed * self.dt:
                body.velocity = (dx / self.dt, 0.0)
            else:
                body.velocity = (math.copysign(person.speed, dx), 0.0)
        else:
            body.velocity = (0.0, 0.0)
        standing = goal is not None and abs(goal[0] - body.position.x) < 0.01
        if standing:
            for place, zone in person.zones.items():
                if zone.sees() and abs(person.places[place][0] - body.position.x) < 0.4:
                    person.at = place
        job = person.job
        if job is None or not standing or person.block_robot is not None:
            return
        if job.go is not None and person.at != job.go:
            return
        while job.steps and self._done(person, job.steps[0]):
            job.steps.pop(0)
            job.progress, job.takes = 0.0, None
        if not job.steps:
            if person.unasked:  # the unasked work is done: back to the instruction
                person.job = person.unasked.pop()
            return
        step = job.steps[0]
        if not self._can(person, step):
            return
        if job.takes is None:
            spread = person.jitter * (2 * self.random.random() - 1)
            job.takes = _takes(person, step) * (1 + spread)
        job.progress += self.dt
        if job.progress >= job.takes:
            self._finish(person, step)
            if not step.startswith("guide:"):
                job.steps.pop(0)
            job.progress, job.takes = 0.0, None

    def _done(self, person: Person, step: str) -> bool:
        engine = station_engine(self.agvs)
        if step.startswith("guide:"):
            frame = self.frames.get(step.split(":", 1)[1])
            if frame is None or frame.at == "engine":
                person.guiding = False  # the frame is down: let go
                return True
            return False
        if engine is None:
            return False
        if step == "place_bolts":
            return engine.bolts_in
        if step.startswith("tighten:"):
            return engine.state.get(step.split(":", 1)[1], "loose") != "loose"
        if step == "filters":
            return engine.filters
        return True

    def _can(self, person: Person, step: str) -> bool:
        engine = station_engine(self.agvs)
        if step.startswith("guide:"):
            frame = self.frames.get(step.split(":", 1)[1])
            held = frame is not None and any(
                t.held is not None and t.held.body is frame.body for t in self.tools.values()
            )
            return held and not person.guiding
        if engine is None:
            return False
        on = any(f.shape in engine.zone.inside for f in self.frames.values())
        if step == "place_bolts":
            return on
        if step.startswith("tighten:"):
            return engine.bolts_in
        if step == "filters":
            return on
        return False

    def _finish(self, person: Person, step: str) -> None:
        engine = station_engine(self.agvs)
        if step.startswith("guide:"):
            person.guiding = True
        elif engine is not None and step == "place_bolts":
            engine.bolts_in = True
        elif engine is not None and step.startswith("tighten:"):
            engine.state[step.split(":", 1)[1]] = "hand"
        elif engine is not None and step == "filters":
            engine.filters = True
