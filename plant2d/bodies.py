"""The pymunk pieces the world is built of: collision types and filters, sensors that count
what is inside them, and joints that hang one body on another.

A sensor is a shape with `sensor = True`: it never pushes anything, it only gets the
`begin`/`separate` callbacks of `Space.on_collision`, which keep the set of shapes inside
it. Held things are hung on their carrier with a pivot joint (where) and a gear joint (no
turning), and put in one shape-filter group so a tool and what it holds do not fight.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pymunk

PRODUCT, SENSOR, TOOL, FRAME, PERSON = 1, 2, 3, 4, 5
"""Collision types."""
MOVABLE = (PRODUCT, TOOL, FRAME, PERSON)

SOLID_CATEGORY = 0b01
SENSOR_CATEGORY = 0b10
SOLID = pymunk.ShapeFilter(categories=SOLID_CATEGORY, mask=pymunk.ShapeFilter.ALL_MASKS())
SENSING = pymunk.ShapeFilter(categories=SENSOR_CATEGORY, mask=pymunk.ShapeFilter.ALL_MASKS())
GHOST = pymunk.ShapeFilter(categories=SOLID_CATEGORY, mask=SENSOR_CATEGORY)
"""A person: seen by sensors, pushing nothing (people step round the machines)."""
HELD_GROUP = 1


@dataclass
class Sensor:
    """A static (or carried) sensor shape and the movable shapes now inside it."""

    name: str
    shape: pymunk.Shape
    accepts: frozenset[int]
    inside: set[pymunk.Shape] = field(default_factory=set)

    def sees(self) -> bool:
        return bool(self.inside)


class Sensors:
    """Every sensor of a space, kept up to date by the space's collision callbacks."""

    def __init__(self, space: pymunk.Space) -> None:
        self.space = space
        self.by_shape: dict[pymunk.Shape, Sensor] = {}
        for kind in MOVABLE:
            space.on_collision(SENSOR, kind, begin=self._begin, separate=self._separate)

    def add(
        self,
        name: str,
        body: pymunk.Body,
        box: tuple[float, float, float, float],
        accepts: tuple[int, ...],
    ) -> Sensor:
        """A sensor over `box` (x_min, y_min, x_max, y_max, in `body`'s coordinates)."""
        x0, y0, x1, y1 = box
        shape = pymunk.Poly(body, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
        shape.sensor = True
        shape.collision_type = SENSOR
        shape.filter = SENSING
        if body.space is None:
            self.space.add(body)
        self.space.add(shape)
        sensor = Sensor(name, shape, frozenset(accepts))
        self.by_shape[shape] = sensor
        return sensor

    def remove(self, sensor: Sensor) -> None:
        self.by_shape.pop(sensor.shape, None)
        if sensor.shape in self.space.shapes:
            self.space.remove(sensor.shape)

    def _begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        sensor_shape, other = arbiter.shapes
        sensor = self.by_shape.get(sensor_shape)
        if sensor is not None and other.collision_type in sensor.accepts:
            sensor.inside.add(other)

    def _separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        sensor_shape, other = arbiter.shapes
        sensor = self.by_shape.get(sensor_shape)
        if sensor is not None:
            sensor.inside.discard(other)


def box_body(
    space: pymunk.Space,
    center: tuple[float, float],
    size: tuple[float, float],
    *,
    mass: float = 1.0,
    kind: int = PRODUCT,
    friction: float = 0.9,
    body_type: int = pymunk.Body.DYNAMIC,
) -> tuple[pymunk.Body, pymunk.Poly]:
    """A box body (dynamic unless told) with its shape, added to `space`."""
    if body_type == pymunk.Body.DYNAMIC:
        body = pymunk.Body(mass, pymunk.moment_for_box(mass, size))
    else:
        body = pymunk.Body(body_type=body_type)
    body.position = center
    shape = pymunk.Poly.create_box(body, size, radius=0.002)
    shape.friction = friction
    shape.collision_type = kind
    shape.filter = SOLID
    space.add(body, shape)
    return body, shape


def static_segment(
    space: pymunk.Space, a: tuple[float, float], b: tuple[float, float], radius: float = 0.02
) -> pymunk.Segment:
    shape = pymunk.Segment(space.static_body, a, b, radius)
    shape.friction = 1.0
    shape.filter = SOLID
    space.add(shape)
    return shape


@dataclass
class Hang:
    """One body hung under another (a tool on the flange, a product in the jaws)."""

    carrier: pymunk.Body
    body: pymunk.Body
    joints: tuple[pymunk.Constraint, ...]


def hang(
    space: pymunk.Space,
    carrier: pymunk.Body,
    at: tuple[float, float],
    body: pymunk.Body,
    anchor: tuple[float, float],
) -> Hang:
    """Hang `body` (by its local point `anchor`) from `carrier`'s local point `at`."""
    body.angle = carrier.angle
    body.position = carrier.local_to_world(at) - pymunk.Vec2d(*anchor).rotated(body.angle)
    body.velocity = carrier.velocity
    body.angular_velocity = 0.0
    pivot = pymunk.PivotJoint(carrier, body, at, anchor)
    gear = pymunk.GearJoint(carrier, body, 0.0, 1.0)
    pivot.collide_bodies = False
    pivot.error_bias = 0.01**60  # 90 % of the gap closed per 1/120 s step: a firm grip
    gear.collide_bodies = False
    space.add(pivot, gear)
    for shape in body.shapes:
        shape.filter = pymunk.ShapeFilter(
            group=HELD_GROUP, categories=shape.filter.categories, mask=shape.filter.mask
        )
    return Hang(carrier, body, (pivot, gear))


def let_go(space: pymunk.Space, held: Hang) -> None:
    present = set(space.constraints)
    space.remove(*(j for j in held.joints if j in present))
    for shape in held.body.shapes:
        shape.filter = pymunk.ShapeFilter(
            categories=shape.filter.categories, mask=shape.filter.mask
        )
