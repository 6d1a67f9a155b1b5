"""The things in a plant2d world: each a record of its pymunk bodies and the state the
world keeps for it (a belt's motor, a tool's grip, a person's job). `World` moves them and
draws them (`World.scene`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pymunk

from seqplan.domains import Value
from seqplan.plant2d.bodies import Hang, Sensor
from seqplan.plant2d.layout import Point


@dataclass
class Belt:
    name: str
    shape: pymunk.Segment
    speed: float
    motor: bool = False
    jammed: bool = False

    def update(self) -> None:
        a, b = self.shape.a, self.shape.b
        length = max(1e-9, math.dist((a.x, a.y), (b.x, b.y)))
        running = self.motor and not self.jammed
        v = self.speed if running else 0.0
        self.shape.surface_velocity = ((b.x - a.x) / length * v, (b.y - a.y) / length * v)


@dataclass
class Product:
    name: str
    body: pymunk.Body
    shape: pymunk.Poly
    color: str
    size: Point


@dataclass
class Tool:
    name: str
    kind: str
    stand: str
    stands: tuple[str, ...]
    body: pymunk.Body
    shape: pymunk.Poly
    size: Point
    close: bool = False
    closed: bool = False
    run: bool = False
    running: bool = False
    since: float = 0.0
    """When `close` or `run` last changed (the jaws and the spindle take `COUPLE`)."""
    held: Hang | None = None
    """What the jaws hold."""
    last_at: str = ""

    @property
    def top(self) -> pymunk.Vec2d:
        return self.body.local_to_world((0, self.size[1] / 2))

    @property
    def tip(self) -> pymunk.Vec2d:
        return self.body.local_to_world((0, -self.size[1] / 2))


@dataclass
class Robot:
    name: str
    body: pymunk.Body
    poses: dict[str, Point]
    speed: float
    travel: float | None
    clearance: float
    reach: float
    target: str
    pose: str
    waypoints: list[Point] = field(default_factory=list)
    grip: bool = False
    """The fixed gripper (a cell without a tool changer)."""
    gripped: Hang | None = None
    grip_since: float = 0.0
    lock: bool = False
    lock_since: float = 0.0
    tool: Hang | None = None
    tool_name: str = "none"
    still_since: float = 0.0
    """When it last came to rest (jaws and suction take `COUPLE` to hold after that)."""
    halted: float = 0.0
    """Seconds it stood still because a person was in its way."""
    frozen: bool = False

    @property
    def flange(self) -> pymunk.Vec2d:
        return self.body.position


@dataclass
class Camera:
    name: str
    view: tuple[float, float, float, float]
    stands: tuple[str, ...]
    trigger: bool = False
    since: float = 0.0
    color: str = "none"
    found: str = "none"


@dataclass
class Engine:
    body: pymunk.Body
    shape: pymunk.Poly
    size: Point
    zone: Sensor
    bolts: dict[str, Point]
    state: dict[str, str]
    bolts_in: bool = False
    filters: bool = False
    torque: dict[str, float] = field(default_factory=dict)


@dataclass
class Agv:
    name: str
    body: pymunk.Body
    shape: pymunk.Poly
    outside: float
    station: float
    speed: float
    accel: float
    size: Point
    drive: bool = False
    dest: str = "outside"
    at: str = "outside"
    engine: Engine | None = None
    station_engine: dict[str, Value] = field(default_factory=dict)
    """The engine as the station's sensors last saw it (kept while no engine is there)."""
    frozen: bool = False


@dataclass
class Frame:
    name: str
    body: pymunk.Body
    shape: pymunk.Poly
    size: Point
    at: str = "rack"


@dataclass
class Job:
    """What a person does for one task: walk somewhere, then the work in order."""

    go: str | None
    steps: list[str]
    progress: float = 0.0
    takes: float | None = None
    """How long the step under way takes (drawn from the seed when it starts)."""


@dataclass
class Person:
    name: str
    body: pymunk.Body
    shape: pymunk.Circle
    places: dict[str, Point]
    zones: dict[str, Sensor]
    speed: float
    work: float
    tasks: dict[str, dict[str, object]]
    jitter: float = 0.0
    """Each piece of work takes its time × (1 ± up to this), drawn from the seed."""
    task: str = "none"
    at: str = "away"
    guiding: bool = False
    job: Job | None = None
    goal: Point | None = None
    blocking: float = 0.0
    """Until when the person stands in a robot's way (a fault)."""
    block_robot: str | None = None
    """The robot whose way they stand in (they follow where it goes next)."""
    unasked: list[Job | None] = field(default_factory=list)
    """The jobs interrupted by work done without an instruction (out of sequence: a
    fault), to go back to."""


def frame_height(frame: Frame) -> float:
    return frame.size[1]
