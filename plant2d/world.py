"""The physics of a cell (pymunk, side view, metres, y up), built from its layout.

The world is stepped at a fixed `dt` with `Space.threads = 1` and randomness from one
seed, so the same layout, seed, commands and faults give the same run. The controller
reaches it only through *signals* (`belt.motor`, `eye_end.sees`, `robot.pose`): `command`
sets a commanded signal, `read` gives every measured one as the world now is. What lies on
the belt, the arm, its tools, the frame, the AGV and the person are real bodies; bolt torque
and the progress of a person's work are timed state inside the world.

Faults are methods (`lift`, `jam`, `drop_tool`, `freeze`, `stick`, `block`, `work`), which
the plant's fault script calls at their time.
"""

from __future__ import annotations

import math
import random

import pymunk

from seqplan.domains import Value
from seqplan.plant2d.bodies import (
    FRAME,
    GHOST,
    PERSON,
    PRODUCT,
    TOOL,
    Sensor,
    Sensors,
    box_body,
    hang,
    let_go,
    static_segment,
)
from seqplan.plant2d.layout import Component, Layout, Point
from seqplan.plant2d.parts import (
    Agv,
    Belt,
    Camera,
    Engine,
    Frame,
    Job,
    Person,
    Product,
    Robot,
    Tool,
    frame_height,
)
from seqplan.plant2d.people import Crew, job_for, station_engine
from seqplan.plant2d.scene import Circle, Item, Polygon, Scene, Segment

AT_POSE = 0.002
"""Metres from a pose at which the robot counts as there."""
COUPLE = 0.3
"""Seconds the tool changer, the jaws and the spindle take to lock, close or spin up."""
DOCKED = 0.005
"""Metres from the end of its track at which the AGV counts as there (and docks exactly)."""
CAMERA_TIME = 0.3
"""Seconds the camera takes for a picture."""


def _box(center: Point, size: Point) -> tuple[float, float, float, float]:
    return (
        center[0] - size[0] / 2,
        center[1] - size[1] / 2,
        center[0] + size[0] / 2,
        center[1] + size[1] / 2,
    )


def _corners(body: pymunk.Body, shape: pymunk.Shape) -> tuple[tuple[float, float], ...]:
    assert isinstance(shape, pymunk.Poly)
    return tuple((p.x, p.y) for p in (body.local_to_world(v) for v in shape.get_vertices()))


def _rect_polygon(rect: tuple[float, float, float, float]) -> Polygon:
    x0, y0, x1, y1 = rect
    return Polygon(((x0, y0), (x1, y0), (x1, y1), (x0, y1)))


class World:
    """The cell's physics; see the module docstring."""

    def __init__(self, layout: Layout, *, seed: int = 0) -> None:
        self.layout = layout
        self.random = random.Random(seed)
        self.dt = layout.dt
        self.time = 0.0
        self.steps = 0
        self.space = pymunk.Space(threaded=False)
        self.space.threads = 1
        self.space.iterations = 20
        self.space.collision_slop = 0.0005  # metres: pymunk's default (0.1) is for pixels
        self.space.gravity = (0.0, -layout.gravity)
        self.sensors = Sensors(self.space)
        self.stuck: dict[str, Value] = {}
        """Signal → the value it reads while stuck (a fault)."""
        self.frozen: set[str] = set()
        self.belts: dict[str, Belt] = {}
        self.products: dict[str, Product] = {}
        self.eyes: dict[str, Sensor] = {}
        self.bins: dict[str, Sensor] = {}
        self.walls: list[pymunk.Segment] = []
        self.stands: dict[str, tuple[Point, float, Sensor]] = {}
        self.tools: dict[str, Tool] = {}
        self.robots: dict[str, Robot] = {}
        self.cameras: dict[str, Camera] = {}
        self.agvs: dict[str, Agv] = {}
        self.racks: dict[str, tuple[Point, float, Sensor]] = {}
        self.frames: dict[str, Frame] = {}
        self.frame_specs: dict[str, Component] = {}
        self.engine_specs: dict[str, Component] = {}
        self.people: dict[str, Person] = {}
        self.zones: dict[str, Sensor] = {}
        self._products_made = 0
        self.crew = Crew(
            robots=self.robots,
            frames=self.frames,
            tools=self.tools,
            agvs=self.agvs,
            frozen=self.frozen,
            dt=self.dt,
            seeded=self.random,
        )
        if layout.floor is not None:
            x0, _, x1, _ = layout.bounds
            self.walls.append(
                static_segment(self.space, (x0 - 5, layout.floor), (x1 + 5, layout.floor))
            )
        for c in layout.components:
            getattr(self, f"_build_{c.section}")(c)
        for frame in self.frames.values():
            frame.at = self._frame_at(frame)
        for agv in self.agvs.values():
            if agv.engine is not None:
                agv.station_engine = self._engine_values(agv.engine)
        self.space.step(self.dt)  # the sensors find what lies in them; the clock still says 0
        self._observe()

    # building ----------------------------------------------------------------------------

    def _build_belts(self, c: Component) -> None:
        shape = static_segment(self.space, c.values["from"], c.values["to"], 0.02)
        self.belts[c.name] = Belt(c.name, shape, c.values["speed"])

    def _build_walls(self, c: Component) -> None:
        self.walls.append(static_segment(self.space, c.values["from"], c.values["to"], 0.01))

    def _build_products(self, c: Component) -> None:
        color = c.get("color", "none")
        if color == "random":  # drawn from the run's seed, among what the cameras can tell
            colors = [k for cam in self.layout.section("cameras") for k in cam.get("colors", [])]
            color = self.random.choice(colors or ["red", "green"])
        self.add_product(c.name, c.values["at"], c.values["size"], color, c.get("mass", 1.0))

    def add_product(
        self, name: str, at: Point, size: Point, color: str = "none", mass: float = 1.0
    ) -> Product:
        body, shape = box_body(self.space, at, size, mass=mass, kind=PRODUCT)
        product = Product(name, body, shape, color, size)
        self.products[name] = product
        return product

    def _build_eyes(self, c: Component) -> None:
        box = _box(c.values["at"], c.values["size"])
        self.eyes[c.name] = self.sensors.add(
            c.name, self.space.static_body, box, (PRODUCT, FRAME, TOOL)
        )

    def _build_bins(self, c: Component) -> None:
        (x, y), (w, h) = c.values["at"], c.values["size"]
        for a, b in (
            ((x - w / 2, y - h / 2), (x + w / 2, y - h / 2)),
            ((x - w / 2, y - h / 2), (x - w / 2, y + h / 2)),
            ((x + w / 2, y - h / 2), (x + w / 2, y + h / 2)),
        ):
            self.walls.append(static_segment(self.space, a, b, 0.01))
        self.bins[c.name] = self.sensors.add(
            c.name, self.space.static_body, _box((x, y), (w - 0.04, h - 0.04)), (PRODUCT,)
        )

    def _build_stands(self, c: Component) -> None:
        (x, y), w = c.values["at"], c.get("width", 0.3)
        self.walls.append(static_segment(self.space, (x - w / 2, y), (x + w / 2, y), 0.01))
        zone = self.sensors.add(
            c.name, self.space.static_body, (x - w / 2, y, x + w / 2, y + 0.1), (TOOL,)
        )
        self.stands[c.name] = ((x, y), w, zone)

    def _build_racks(self, c: Component) -> None:
        (x, y), w = c.values["at"], c.get("width", 1.2)
        self.walls.append(static_segment(self.space, (x - w / 2, y), (x + w / 2, y), 0.01))
        zone = self.sensors.add(
            c.name, self.space.static_body, (x - w / 2, y, x + w / 2, y + 0.1), (FRAME,)
        )
        self.racks[c.name] = ((x, y), w, zone)

    def _build_tools(self, c: Component) -> None:
        (x, y), _, _ = self.stands[c.values["stand"]]
        size = c.values["size"]
        body, shape = box_body(self.space, (x, y + 0.011 + size[1] / 2), size, mass=2.0, kind=TOOL)
        stands = tuple(c.get("stands") or [c.values["stand"]])
        tool = Tool(c.name, c.values["kind"], c.values["stand"], stands, body, shape, size)
        tool.last_at = c.values["stand"]
        self.tools[c.name] = tool

    def _build_robots(self, c: Component) -> None:
        home = c.values["poses"][c.values["home"]]
        body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        body.position = home
        shape = pymunk.Poly.create_box(body, (0.12, 0.06))
        shape.sensor = True
        shape.filter = GHOST
        self.space.add(body, shape)
        self.robots[c.name] = Robot(
            c.name,
            body,
            dict(c.values["poses"]),
            c.values["speed"],
            c.get("travel"),
            c.get("clearance", 0.5),
            c.get("reach", 0.1),
            c.values["home"],
            c.values["home"],
        )

    def _build_cameras(self, c: Component) -> None:
        self.cameras[c.name] = Camera(c.name, c.values["view"], tuple(c.get("stands") or ()))

    def _build_agvs(self, c: Component) -> None:
        size = c.values["size"]
        y = c.get("y", size[1] / 2 + (self.layout.floor or 0.0))
        body, shape = box_body(
            self.space, (c.values["outside"], y), size, kind=0, body_type=pymunk.Body.KINEMATIC
        )
        self.agvs[c.name] = Agv(
            c.name,
            body,
            shape,
            c.values["outside"],
            c.values["station"],
            c.values["speed"],
            c.get("accel", 0.8),
            size,
        )

    def _build_engines(self, c: Component) -> None:
        self.engine_specs[c.values["agv"]] = c
        self._new_engine(self.agvs[c.values["agv"]])

    def _new_engine(self, agv: Agv) -> None:
        c = self.engine_specs[agv.name]
        size = c.values["size"]
        center = (agv.body.position.x, agv.body.position.y + agv.size[1] / 2 + size[1] / 2)
        body, shape = box_body(self.space, center, size, kind=0, body_type=pymunk.Body.KINEMATIC)
        w, h = size
        zone = self.sensors.add(
            f"{agv.name}_engine", body, (-w / 2, h / 2, w / 2, h / 2 + 0.05), (FRAME,)
        )
        bolts = dict(c.get("bolts") or {})
        agv.engine = Engine(body, shape, size, zone, bolts, {b: "loose" for b in bolts})

    def _build_frames(self, c: Component) -> None:
        self.frame_specs[c.name] = c
        self._new_frame(c.name)

    def _new_frame(self, name: str) -> None:
        c = self.frame_specs[name]
        (x, y), _, _ = self.racks[c.values["rack"]]
        size = c.values["size"]
        body, shape = box_body(self.space, (x, y + 0.011 + size[1] / 2), size, mass=8.0, kind=FRAME)
        self.frames[name] = Frame(name, body, shape, size, "rack")

    def _build_operators(self, c: Component) -> None:
        body = pymunk.Body(70.0, float("inf"))
        body.position = c.values["start"]
        body.velocity_func = _walking
        shape = pymunk.Circle(body, 0.2)
        shape.collision_type = PERSON
        shape.filter = GHOST
        self.space.add(body, shape)
        places = dict(c.values["places"])
        zones = {
            name: self.sensors.add(
                f"{c.name}_{name}",
                self.space.static_body,
                (x - 0.4, y - 0.5, x + 0.4, y + 0.5),
                (PERSON,),
            )
            for name, (x, y) in places.items()
        }
        first = next(
            (n for n, (x, y) in places.items() if abs(x - c.values["start"][0]) < 0.4), "away"
        )
        self.people[c.name] = Person(
            c.name,
            body,
            shape,
            places,
            zones,
            c.values["speed"],
            c.get("work", 2.0),
            dict(c.get("tasks") or {}),
            c.get("jitter", 0.0),
            at=first,
        )
        person = self.people[c.name]
        person.job = job_for(person, person.task)  # where the person goes by default

    def _build_zones(self, c: Component) -> None:
        self.zones[c.name] = self.sensors.add(
            c.name, self.space.static_body, c.values["rect"], (PERSON,)
        )

    # the controller's side ---------------------------------------------------------------

    def command(self, signal: str, value: Value) -> None:
        """A commanded signal (`belt.motor`) takes `value`; a frozen thing ignores it."""
        name, key = signal.split(".", 1)
        if name in self.frozen:
            return
        if name in self.belts and key == "motor":
            self.belts[name].motor = bool(value)
        elif name in self.robots:
            robot = self.robots[name]
            if key == "target" and value != robot.target:
                robot.target = str(value)
                robot.waypoints = self._route(robot, robot.poses[str(value)])
            elif key == "grip" and bool(value) != robot.grip:
                robot.grip, robot.grip_since = bool(value), self.time
            elif key == "lock" and bool(value) != robot.lock:
                robot.lock, robot.lock_since = bool(value), self.time
        elif name in self.tools:
            tool = self.tools[name]
            if key == "close" and bool(value) != tool.close:
                tool.close, tool.since = bool(value), self.time
            elif key == "run" and bool(value) != tool.run:
                tool.run, tool.since = bool(value), self.time
        elif name in self.cameras and key == "trigger":
            camera = self.cameras[name]
            if bool(value) != camera.trigger:
                camera.trigger, camera.since = bool(value), self.time
        elif name in self.agvs:
            agv = self.agvs[name]
            if key == "drive":
                agv.drive = bool(value)
            elif key == "dest":
                agv.dest = str(value)
        elif name in self.people and key == "task":
            person = self.people[name]
            if value != person.task:
                person.task = str(value)
                job = job_for(person, str(value))
                if person.unasked:  # doing work unasked: the new instruction comes after
                    person.unasked[0] = job
                else:
                    person.job = job

    def read(self) -> dict[str, Value]:
        """Every measured signal as the world now is (stuck ones as they are stuck)."""
        values: dict[str, Value] = {}
        for name, eye in self.eyes.items():
            values[f"{name}.sees"] = eye.sees()
        for name, zone in self.bins.items():
            values[f"{name}.full"] = zone.sees()
        for name, robot in self.robots.items():
            values[f"{name}.pose"] = robot.pose
            values[f"{name}.holding"] = robot.gripped is not None
            values[f"{name}.locked"] = robot.tool is not None
            values[f"{name}.tool"] = robot.tool_name
        for name, tool in self.tools.items():
            values[f"{name}.holding"] = tool.held is not None
            values[f"{name}.docked"] = (
                self._attached_to(tool) is None and tool.shape in self.stands[tool.stand][2].inside
            )
            values[f"{name}.running"] = tool.running
            values[f"{name}.at"] = tool.last_at
        for name, camera in self.cameras.items():
            values[f"{name}.color"] = camera.color
            values[f"{name}.found"] = camera.found
        for name, agv in self.agvs.items():
            values[f"{name}.at"] = agv.at
            for key, value in agv.station_engine.items():
                values[f"{self.engine_specs[name].name}.{key}"] = value
        for name, frame in self.frames.items():
            values[f"{name}.at"] = frame.at
        for name, person in self.people.items():
            values[f"{name}.at"] = person.at
            values[f"{name}.guiding"] = person.guiding
        values.update({k: v for k, v in self.stuck.items() if k in values})
        return values

    # faults ------------------------------------------------------------------------------

    def lift(self, product: str) -> bool:
        """A person takes `product` away (off the belt, out of the jaws); False: no such one."""
        found = self.products.pop(product, None)
        if found is None:
            return False
        for robot in self.robots.values():
            if robot.gripped is not None and robot.gripped.body is found.body:
                let_go(self.space, robot.gripped)
                robot.gripped = None
        self.space.remove(found.body, found.shape)
        return True

    def jam(self, belt: str, jammed: bool = True) -> None:
        self.belts[belt].jammed = jammed

    def drop_tool(self, name: str) -> str:
        """A robot's tool changer lets go of its tool wherever it is (`name` a robot), or a
        tool is knocked down, off the arm or off its stand (`name` a tool); what fell, or
        ''."""
        if name in self.robots:
            arm = self.robots[name]
            if arm.tool is None:
                return ""
            fallen = arm.tool_name
            let_go(self.space, arm.tool)
            arm.tool, arm.tool_name = None, "none"
            return fallen
        tool = self.tools[name]
        robot = self._attached_to(tool)
        if robot is not None:
            return self.drop_tool(robot.name)
        body = tool.body  # pushed off its stand: it lands on the floor beside it
        floor = self.layout.floor if self.layout.floor is not None else self.layout.bounds[1]
        (x, _), width, _ = self.stands[tool.stand]
        body.position = (x + width, floor + tool.size[1] / 2 + 0.01)
        body.velocity = (0.0, 0.0)
        return name

    def by_hand(self, signal: str, value: Value) -> bool:
        """A person makes a measured signal read `value` (a maintenance step: a tool hung
        back on its stand, the frame put back on the rack, the AGV pushed, the robot
        jogged); False where the world has no way to do that by hand."""
        name, key = signal.split(".", 1)
        if name in self.tools and (key, value) in (("docked", True), ("holding", False)):
            tool = self.tools[name]
            if key == "holding":
                tool.close = False
                return True
            self._put_on_stand(tool, tool.stand)
            return True
        if name in self.tools and key == "at" and value in self.stands:
            self._put_on_stand(self.tools[name], str(value))
            return True
        if name in self.tools and key == "running" and value is False:
            self.tools[name].run = False
            return True
        if name in self.frames and key == "at" and value == "rack":
            frame = self.frames[name]
            for tool in self.tools.values():
                if tool.held is not None and tool.held.body is frame.body:
                    let_go(self.space, tool.held)
                    tool.held = None
            (x, y), _, _ = self.racks[self.frame_specs[name].values["rack"]]
            frame.body.position = (x, y + 0.011 + frame.size[1] / 2)
            frame.body.velocity, frame.body.angle = (0.0, 0.0), 0.0
            return True
        if name in self.agvs and key == "at" and value in ("station", "outside"):
            agv = self.agvs[name]
            agv.body.position = (
                agv.station if value == "station" else agv.outside,
                agv.body.position.y,
            )
            agv.drive = False
            return True
        if name in self.robots and key == "pose":
            robot = self.robots[name]
            robot.target = robot.pose = str(value)
            robot.waypoints = self._route(robot, robot.poses[str(value)])
            return True
        if name in self.robots and key in ("locked", "tool") and value in (False, "none"):
            self.drop_tool(name)
            return True
        if name in self.robots and key == "holding" and value is False:
            robot = self.robots[name]
            if robot.gripped is not None:
                let_go(self.space, robot.gripped)
                robot.gripped = None
            return True
        if name in self.people and key in ("at", "guiding"):
            person = self.people[name]
            person.guiding = False
            if key == "at" and value in person.places:
                person.job = Job(str(value), [])
            return True
        if name in self.cameras and key in ("found", "color") and value == "none":
            camera = self.cameras[name]
            camera.trigger, camera.found, camera.color = False, "none", "none"
            return True
        return False

    def _put_on_stand(self, tool: Tool, stand: str) -> None:
        robot = self._attached_to(tool)
        if robot is not None:
            self.drop_tool(robot.name)
        (x, y), _, _ = self.stands[stand]
        tool.body.position = (x, y + 0.011 + tool.size[1] / 2)
        tool.body.velocity, tool.body.angle, tool.body.angular_velocity = (0.0, 0.0), 0.0, 0.0
        tool.close = tool.run = False

    def freeze(self, thing: str, frozen: bool = True) -> None:
        """A device hangs: it stops where it is and ignores commands."""
        if frozen:
            self.frozen.add(thing)
        else:
            self.frozen.discard(thing)

    def stick(self, signal: str, value: Value | None) -> None:
        """A sensor reads `value` whatever happens (None: it works again)."""
        if value is None:
            self.stuck.pop(signal, None)
        else:
            self.stuck[signal] = value

    def block(self, person: str, robot: str, seconds: float) -> None:
        """`person` walks into `robot`'s way (where it goes next) and stays `seconds`."""
        who = self.people[person]
        who.block_robot = robot
        who.blocking = self.time + seconds

    def instructed(self, person: str, first: list[str]) -> None:
        """The instruction names work in an order (bolts `first`): the person does that
        work first, then the rest of their task."""
        job = self.people[person].job
        if job is None:
            return
        wanted = [f"tighten:{b}" for b in first if f"tighten:{b}" in job.steps]
        if wanted:
            rest = [s for s in job.steps if s not in wanted]
            head = [s for s in rest if not s.startswith("tighten:")]
            job.steps = head + wanted + [s for s in rest if s.startswith("tighten:")]
            job.progress, job.takes = 0.0, None

    def work(self, person: str, task: str) -> None:
        """`person` does `task`'s work without being asked (out of sequence)."""
        who = self.people[person]
        job = job_for(who, task)
        if job is not None:
            who.unasked.append(who.job)  # back to it afterwards
            who.job = job

    # stepping ----------------------------------------------------------------------------

    def step(self, count: int = 1) -> None:
        for _ in range(count):
            self._control()
            self.space.step(self.dt)
            self.steps += 1
            self.time = self.steps * self.dt
            self._observe()

    def _control(self) -> None:
        for belt in self.belts.values():
            if belt.name not in self.frozen:
                belt.update()
        for person in self.people.values():
            self.crew.step(person, self.time)
        for robot in self.robots.values():
            self._move(robot)
            self._couple(robot)
        for tool in self.tools.values():
            self._tool(tool)
        for agv in self.agvs.values():
            self._drive(agv)

    def _route(self, robot: Robot, goal: Point) -> list[Point]:
        here = robot.body.position
        if robot.travel is None or abs(here.x - goal[0]) < 0.01:
            return [goal]
        return [(here.x, robot.travel), (goal[0], robot.travel), goal]

    def _in_the_way(self, robot: Robot) -> bool:
        """A person (not guiding with it) under the arm while it is below travel height: the
        safety scanner stops it (above, it passes over people's heads)."""
        if robot.travel is not None and robot.flange.y >= robot.travel - 0.05:
            return False
        for person in self.people.values():
            if person.guiding:
                continue
            if abs(person.body.position.x - robot.body.position.x) < robot.clearance:
                return True
        return False

    def _move(self, robot: Robot) -> None:
        body = robot.body
        if not robot.waypoints or robot.name in self.frozen:
            body.velocity = (0.0, 0.0)
            return
        if self._in_the_way(robot):  # the safety scanner stops the arm
            body.velocity = (0.0, 0.0)
            robot.halted += self.dt
            return
        x, y = robot.waypoints[0]
        dx, dy = x - body.position.x, y - body.position.y
        distance = math.hypot(dx, dy)
        if distance <= robot.speed * self.dt:
            body.velocity = (dx / self.dt, dy / self.dt)
            robot.waypoints.pop(0)
            robot.still_since = self.time + self.dt
            return
        body.velocity = (dx / distance * robot.speed, dy / distance * robot.speed)

    def _couple(self, robot: Robot) -> None:
        if robot.name in self.frozen:
            return
        ready = self.time - robot.lock_since >= COUPLE
        if robot.lock and robot.tool is None and ready and robot.lock_since > 0:
            for tool in self.tools.values():
                if self._attached_to(tool) is None and tool.top.get_distance(robot.flange) < 0.03:
                    robot.tool = hang(
                        self.space, robot.body, (0, 0), tool.body, (0, tool.size[1] / 2)
                    )
                    robot.tool_name = tool.name
                    tool.last_at = "robot"
                    break
            robot.lock_since = 0.0  # one try per lock
        elif not robot.lock and robot.tool is not None and ready:
            let_go(self.space, robot.tool)
            robot.tool, robot.tool_name = None, "none"
        grip_ready = self.time - robot.grip_since >= COUPLE
        settled = not robot.waypoints and self.time - robot.still_since >= COUPLE
        if robot.grip and robot.gripped is None and grip_ready and settled:
            for product in self.products.values():  # suction: takes what it rests on
                top = product.body.local_to_world((0, product.size[1] / 2))
                if top.get_distance(robot.flange) < robot.reach:
                    robot.gripped = hang(
                        self.space, robot.body, (0, 0), product.body, (0, product.size[1] / 2)
                    )
                    break
        elif not robot.grip and robot.gripped is not None and grip_ready:
            let_go(self.space, robot.gripped)
            robot.gripped = None

    def _attached_to(self, tool: Tool) -> Robot | None:
        for robot in self.robots.values():
            if robot.tool is not None and robot.tool.body is tool.body:
                return robot
        return None

    def _tool(self, tool: Tool) -> None:
        robot = self._attached_to(tool)
        ready = self.time - tool.since >= COUPLE
        if tool.name in self.frozen:
            return
        if tool.kind == "gripper":
            still = (
                robot is not None
                and not robot.waypoints
                and self.time - robot.still_since >= COUPLE
            )
            if tool.close and still and tool.held is None and ready:
                tool.closed = True
                for frame in self.frames.values():
                    top = frame.body.local_to_world((0, frame_height(frame) / 2))
                    if top.get_distance(tool.tip) < 0.05:
                        tool.held = hang(
                            self.space,
                            tool.body,
                            (0, -tool.size[1] / 2),
                            frame.body,
                            (0, frame_height(frame) / 2),
                        )
                        break
            elif not tool.close and ready:
                tool.closed = False
                if tool.held is not None:
                    let_go(self.space, tool.held)
                    tool.held = None
        else:
            powered = robot is not None and tool.run
            if powered and ready:
                tool.running = True
            elif not powered and (ready or robot is None):
                tool.running = False
            if tool.running:
                self._tighten(tool)
        if robot is None:
            for stand in tool.stands:
                if tool.shape in self.stands[stand][2].inside:
                    tool.last_at = stand

    def _tighten(self, tool: Tool) -> None:
        for name, agv in self.agvs.items():
            engine = agv.engine
            if engine is None or not engine.bolts_in:
                continue
            spec = self.engine_specs[name]
            for bolt, offset in engine.bolts.items():
                point = engine.body.local_to_world(offset)
                if engine.state[bolt] == "loose" and point.get_distance(tool.tip) < 0.03:
                    engine.torque[bolt] = engine.torque.get(bolt, 0.0) + self.dt
                    if engine.torque[bolt] >= spec.get("tighten", 2.0):
                        engine.state[bolt] = "robot"

    def _drive(self, agv: Agv) -> None:
        """Toward its destination at up to `speed`, speeding up and braking at `accel` so
        that it stops at the end of its track; a frozen AGV stands at once."""
        body = agv.body
        goal = agv.station if agv.dest == "station" else agv.outside
        dx = goal - body.position.x
        v = body.velocity.x
        if agv.name in self.frozen:
            v = 0.0
        else:
            want = 0.0
            if agv.drive and abs(dx) > 1e-6:
                braking = max(0.02, math.sqrt(2 * agv.accel * abs(dx)))
                want = math.copysign(min(agv.speed, braking), dx)
            change = agv.accel * self.dt
            v = want if abs(want - v) <= change else v + math.copysign(change, want - v)
            if agv.drive and abs(dx) <= max(abs(v) * self.dt, DOCKED):
                v = dx / self.dt  # the last bit: it docks exactly
        body.velocity = (v, 0.0)
        if agv.engine is not None:
            engine = agv.engine
            offset = agv.size[1] / 2 + engine.size[1] / 2
            engine.body.velocity = body.velocity
            engine.body.position = (body.position.x, body.position.y + offset)

    def _observe(self) -> None:
        """What the sensors and the devices report after a step."""
        for robot in self.robots.values():
            target = robot.poses[robot.target]
            if not robot.waypoints and robot.flange.get_distance(target) < AT_POSE:
                robot.pose = robot.target
        for camera in self.cameras.values():
            self._look(camera)
        for agv in self.agvs.values():
            x = agv.body.position.x
            was = agv.at
            agv.at = (
                "station"
                if abs(x - agv.station) < DOCKED
                else "outside"
                if abs(x - agv.outside) < DOCKED
                else "between"
            )
            if agv.at == "station" and agv.engine is not None:
                if was != "station":  # a new engine docks: its kit goes on the rack
                    for name in self.frame_specs:
                        if name not in self.frames:
                            self._new_frame(name)
                agv.station_engine = self._engine_values(agv.engine)
            elif agv.at == "outside" and was == "between":
                self._engine_leaves(agv)
        for frame in self.frames.values():
            frame.at = self._frame_at(frame)

    def _engine_values(self, engine: Engine) -> dict[str, Value]:
        values: dict[str, Value] = {"bolts_in": engine.bolts_in, "filters": engine.filters}
        values.update(engine.state)
        return values

    def _engine_leaves(self, agv: Agv) -> None:
        """The finished engine goes with its frame; the next one comes on the AGV."""
        engine = agv.engine
        if engine is None:
            return
        for name, frame in list(self.frames.items()):
            if frame.shape in engine.zone.inside:
                self.space.remove(frame.body, frame.shape)
                del self.frames[name]
        self.sensors.by_shape.pop(engine.zone.shape, None)
        self.space.remove(engine.body, *engine.body.shapes)
        self._new_engine(agv)

    def _frame_at(self, frame: Frame) -> str:
        if any(frame.shape in zone.inside for _, _, zone in self.racks.values()):
            return "rack"
        if any(
            tool.held is not None and tool.held.body is frame.body for tool in self.tools.values()
        ):
            return "carried"
        for agv in self.agvs.values():
            if agv.engine is not None and frame.shape in agv.engine.zone.inside:
                return "engine"
        return frame.at

    def _look(self, camera: Camera) -> None:
        if not camera.trigger:
            if self.time - camera.since >= CAMERA_TIME / 2:
                camera.color, camera.found = "none", "none"
            return
        if self.time - camera.since < CAMERA_TIME:
            return
        x0, y0, x1, y1 = camera.view
        color = "none"
        for product in self.products.values():
            p = product.body.position
            if x0 <= p.x <= x1 and y0 <= p.y <= y1:
                color = product.color
        if camera.color == "none":  # one picture per trigger: the colour stays until released
            camera.color = color
        found = "none"
        for tool in self.tools.values():
            if tool.kind != "nutrunner" or self._attached_to(tool) is not None:
                continue
            for stand in camera.stands:
                if tool.shape in self.stands[stand][2].inside:
                    found = stand
        camera.found = found

    # pictures ------------------------------------------------------------------------------

    def scene(self) -> Scene:
        """The world as labelled shapes, back to front (see `plant2d.scene`)."""
        items: list[Item] = []
        for name, zone in self.zones.items():
            items.append(Item("zone", name, _rect_polygon(_bb(zone.shape)), zone.sees()))
        for name, belt in self.belts.items():
            items.append(
                Item(
                    "belt",
                    name,
                    Segment(_v(belt.shape.a), _v(belt.shape.b), belt.shape.radius),
                    belt.motor and not belt.jammed,
                    belt.jammed or name in self.frozen,
                )
            )
        for name, ((x, y), w, zone) in self.racks.items():
            items.append(
                Item("rack", name, Segment((x - w / 2, y), (x + w / 2, y), 0.02), zone.sees())
            )
        for name, ((x, y), w, zone) in self.stands.items():
            items.append(
                Item("stand", name, Segment((x - w / 2, y), (x + w / 2, y), 0.02), zone.sees())
            )
        for name, zone in self.bins.items():
            items.append(Item("bin", name, _rect_polygon(_bb(zone.shape)), zone.sees()))
        for name, agv in self.agvs.items():
            items.append(
                Item(
                    "agv",
                    name,
                    Polygon(_corners(agv.body, agv.shape)),
                    agv.drive,
                    name in self.frozen,
                    agv.at,
                )
            )
            engine = agv.engine
            if engine is not None:
                items.append(
                    Item(
                        "engine",
                        f"{name}_engine",
                        Polygon(_corners(engine.body, engine.shape)),
                        engine.bolts_in,
                    )
                )
        for name, frame in self.frames.items():
            items.append(
                Item(
                    "frame",
                    name,
                    Polygon(_corners(frame.body, frame.shape)),
                    frame.at == "carried",
                    label=frame.at,
                )
            )
        engine = station_engine(self.agvs) or next(
            (a.engine for a in self.agvs.values() if a.engine), None
        )
        if engine is not None and engine.bolts_in:
            for bolt, offset in engine.bolts.items():
                p = engine.body.local_to_world(offset)
                items.append(
                    Item(
                        "bolt",
                        bolt,
                        Circle((p.x, p.y), 0.02),
                        engine.state[bolt] != "loose",
                        label=engine.state[bolt],
                    )
                )
        if engine is not None and engine.filters:
            x, y = engine.body.position
            items.append(Item("filter", "filters", Circle((x + 0.3, y), 0.06), True))
        for name, product in self.products.items():
            items.append(
                Item(
                    "product",
                    name,
                    Polygon(_corners(product.body, product.shape)),
                    False,
                    label=product.color,
                )
            )
        seen = self.read()
        for name, eye in self.eyes.items():
            fault = any(k.startswith(f"{name}.") for k in self.stuck)
            items.append(
                Item(
                    "sensor",
                    name,
                    _rect_polygon(_bb(eye.shape)),
                    bool(seen[f"{name}.sees"]),
                    fault,
                )
            )
        for name, camera in self.cameras.items():
            x0, _, x1, y1 = camera.view  # the camera itself, over the middle of what it sees
            middle = (x0 + x1) / 2
            items.append(
                Item(
                    "camera",
                    name,
                    _rect_polygon((middle - 0.08, y1, middle + 0.08, y1 + 0.1)),
                    camera.trigger,
                    name in self.frozen,
                    camera.color if camera.color != "none" else camera.found,
                )
            )
        for name, tool in self.tools.items():
            items.append(
                Item(
                    "tool",
                    name,
                    Polygon(_corners(tool.body, tool.shape)),
                    self._attached_to(tool) is not None,
                    name in self.frozen,
                    label=tool.kind,
                )
            )
        for name, robot in self.robots.items():
            x, y = robot.flange
            top = robot.travel if robot.travel is not None else self.layout.bounds[3]
            items.append(
                Item(
                    "arm",
                    f"{name}_mast",
                    Segment((x, y), (x, max(top, y) + 0.1), 0.02),
                    bool(robot.waypoints),
                    name in self.frozen,
                )
            )
            items.append(
                Item(
                    "arm",
                    name,
                    Polygon(_corners(robot.body, next(iter(robot.body.shapes)))),
                    robot.tool is not None or robot.gripped is not None,
                    name in self.frozen,
                    robot.pose,
                )
            )
        for name, person in self.people.items():
            x, y = person.body.position
            items.append(
                Item(
                    "operator",
                    name,
                    Circle((x, y), person.shape.radius),
                    person.guiding,
                    person.block_robot is not None,
                    person.task,
                )
            )
        return Scene(self.time, self.layout.bounds, tuple(items))


def _bb(shape: pymunk.Shape) -> tuple[float, float, float, float]:
    bb = shape.bb
    return (bb.left, bb.bottom, bb.right, bb.top)


def _v(vector: pymunk.Vec2d) -> tuple[float, float]:
    return (vector.x, vector.y)


def _walking(body: pymunk.Body, gravity: tuple[float, float], damping: float, dt: float) -> None:
    """A person walks on the floor: gravity does not pull them down through the picture."""
    pymunk.Body.update_velocity(body, (0.0, 0.0), 1.0, dt)
