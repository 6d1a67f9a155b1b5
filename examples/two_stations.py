# ruff: noqa: E501 -- the templates below are lines of the YAML file, as long as its lines are
"""Writes examples/two_stations.yaml: two assembly stations sharing an AGV and an operator.

The model file is the user's model; this script is how it was written, because the two
stations repeat the same equipment and each bolt repeats the same few rules. Edit the
templates here and run

    .venv/bin/python examples/two_stations.py > examples/two_stations.yaml

(tests/test_two_stations.py checks that the checked-in file is what this script writes).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

FRAME_BOLTS = 16
SUMP_BOLTS = 24


@dataclass(frozen=True)
class Station:
    id: str  # st1, st2: a prefix of its resources and the AGV's stop there
    part: str  # the heavy part the robot and the operator lift onto the engine
    bolts: int  # how many bolts hold the part
    what: str  # a few words for comments

    def r(self, name: str) -> str:
        return f"{self.id}_{name}"

    @property
    def joint(self) -> str:
        return f"{self.part}_bolts"

    @property
    def bolt_names(self) -> list[str]:
        return [f"b{i}" for i in range(1, self.bolts + 1)]

    @property
    def left(self) -> list[str]:
        return self.bolt_names[: self.bolts // 2]

    @property
    def right(self) -> list[str]:
        return self.bolt_names[self.bolts // 2 :]

    @property
    def corners(self) -> list[str]:
        """The ends of each side: the robot's nutrunner tightens them (documented torque)."""
        return [self.left[0], self.left[-1], self.right[0], self.right[-1]]

    @property
    def left_tasks(self) -> list[str]:
        return [f"{self.id}_lift", f"{self.id}_place_bolts", f"{self.id}_bolts_left"]

    @property
    def right_tasks(self) -> list[str]:
        tasks = [f"{self.id}_bolts_right"]
        if self.id == "st2":
            tasks.append("st2_filters")
        return tasks


ST1 = Station("st1", "frame", FRAME_BOLTS, "the ladder frame")
ST2 = Station("st2", "sump", SUMP_BOLTS, "the oil sump")
STATIONS = (ST1, ST2)


def any_of(var: str, values: list[str]) -> str:
    return " || ".join(f"{var} == {v}" for v in values)


def header() -> list[str]:
    n1, n2 = FRAME_BOLTS, SUMP_BOLTS
    return f"""\
# Two final-assembly stations in a line, sharing one AGV and one operator: the assembly cell
# of examples/assembly_cell.yaml grown to a plant.
# Size: COUNTS.
#
# A truck engine arrives on the AGV and stops at station 1 (st1), where a robot and the
# operator lift the ladder frame onto it and {n1} bolts hold it; the AGV takes it on to
# station 2 (st2), where the robot there and the operator lift the oil sump onto it, {n2}
# bolts hold that, and the operator mounts the oil filters; then the AGV takes the engine out. Each station has its own robot with a tool
# changer, gripper, nutrunner (two stands) and camera, and a dock clamp that holds the AGV
# while people and robots work on the engine. The kit rack stands between the two stations
# and both robots reach into it: never both at once. Each station's `left` side is the one by
# the rack (station 2 is station 1 mirrored). Specifications coordinate the plant; they are
# not a safety function (the safety PLC keeps people safe).
#
# Guard extraction takes about a second on this model (the AGV and the operator couple the
# stations' specifications: cones of up to 83 variables); `seqplan guards`, which writes every
# guard out as people read them, takes about two minutes. `seqplan run` takes an engine
# through both stations in about 20 seconds: its long plans take seconds each.
#
# Written by examples/two_stations.py (the stations repeat the same equipment, and each bolt
# the same rules); change the script and write this file again rather than edit it by hand.
#
# Resources (stN_ is the station's, the others are shared):
# - agv: the engine's carrier, stopping at st1 and then st2. `drive` enables it, `dest` is the
#   next stop. When it docks at station 1, a new engine arrives with the kits of both stations:
#   the frame and the sump on the rack, their bolts out and loose, no filters.
# - stN_clamp: the dock clamp at station N, closed on the AGV (`close` commanded, `closed`
#   measured). Robots work over the engine only while it is clamped; the AGV drives only with
#   both clamps open.
# - stN_robot: a collaborative robot with a tool changer, moving between named poses: home,
#   the tool stands (gstand for the gripper, stand_a and stand_b for the nutrunner), the kit
#   rack, the set-down pose over the engine and one pose per bolt. `moving` is the
#   controller's memory of a commanded motion that has not arrived (estimated).
# - stN_gripper, stN_nutrunner, stN_camera: the robot's tools, and a fixed camera over the
#   nutrunner's stands (the tool changer locks onto the nutrunner only where it sees it).
# - frame and sump: the heavy parts, on the rack, carried, or on the engine;
#   frame_bolts and sump_bolts: their bolts as each station's torque controller reports them
#   (in, and each loose or tightened by the robot or by hand); engine: the oil filters.
# - operator (`operator: true`): the person serving both stations. `task` is the instruction
#   on the screens; where they stand (away, or a side of a station: left by the rack and the
#   first half of the bolts, right by the other half and the filters), whether they hold a
#   part (`guiding`), and the work they do are effects.
#
# Operations: bring_engine; at each station: stN_clamp, stN_locate_nutrunner (on stand A or
# B; station 2 looks while station 1 still works), stN_lift_PART, stN_place_bolts,
# stN_tighten_left and stN_tighten_right (each side's bolts, bolt by bolt as the plan has it:
# the two at the ends of a side only by the robot's nutrunner, whose torque is documented,
# the others by the robot or by hand), st2_mount_filters, stN_release; to_st2 between them;
# send_away.
# The intention `assemble` does one engine through both stations.
#
# Try:
#   seqplan show examples/two_stations.yaml
#   seqplan guards examples/two_stations.yaml
#   seqplan plan examples/two_stations.yaml --goal 'agv.at == st1 && !agv.drive && st1_clamp.closed'
#   seqplan check examples/two_stations.yaml
#   seqplan run examples/two_stations.yaml --until done --virtual
model: two_stations
defaults:
  effect_timeout: 10s
  max_steps: 40          # an engine's operation plan: a start and a completion per operation
  plan_budget: 30s       # a plant this size: some transition plans take seconds
resources:""".splitlines()


def agv() -> list[str]:
    kit = ["frame.at := rack", "sump.at := rack", "engine.filters := false"]
    for s in STATIONS:
        kit.append(f"{s.joint}.bolts_in := false")
        kit += [f"{s.joint}.{b} := loose" for b in s.bolt_names]
    return f"""\
  agv:
    doc: "the AGV carrying the engine through both stations; a new engine comes with each docking at station 1"
    goal:     {{drive: bool = false, dest: "{{outside, st1, st2}} = outside"}}
    measured: {{at: "{{outside, to_st1, st1, to_st2, st2, to_outside}} = outside"}}
    controller_lost: {{drive: false}}
    controlled:
      go:         "!drive / drive := true"
      halt:       "drive / drive := false"
      to_st1:     "dest == outside && !drive / dest := st1"
      to_st2:     "dest == st1 && !drive / dest := st2"
      to_outside: "dest == st2 && !drive / dest := outside"
    effects:
      leave_outside: {{do: "drive && dest == st1 && at == outside / at := to_st1", timeout: 30s}}
      dock_st1:
        do: >-
          drive && dest == st1 && at == to_st1 / at := st1, {", ".join(kit)}
        timeout: 30s
        doc: "a new engine docks at station 1, with the kits of both stations on the rack"
      leave_st1:  {{do: "drive && dest == st2 && at == st1 / at := to_st2", timeout: 30s}}
      dock_st2:   {{do: "drive && dest == st2 && at == to_st2 / at := st2", timeout: 30s}}
      leave_st2:  {{do: "drive && dest == outside && at == st2 / at := to_outside", timeout: 30s}}
      reach_outside: {{do: "drive && dest == outside && at == to_outside / at := outside", timeout: 30s}}
    maintenance:
      push_out: {{do: "true / drive := false, dest := outside, at := outside", doc: "push the AGV out of the line by hand"}}
      push_to_st1: {{do: "true / drive := false, dest := st1, at := st1", doc: "push the AGV into station 1 by hand"}}
      push_to_st2: {{do: "true / drive := false, dest := st2, at := st2", doc: "push the AGV into station 2 by hand"}}
""".splitlines()


def station(s: Station) -> list[str]:
    R, G, N, C, K, P, B = (s.r("robot"), s.r("gripper"), s.r("nutrunner"), s.r("camera"),
                           s.r("clamp"), s.part, s.joint)  # fmt: skip
    poses = ["home", "gstand", "stand_a", "stand_b", "rack", "engine", *s.bolt_names]
    domain = "{" + ", ".join(poses) + "}"
    out = [
        f"  # ---- station {s.id[-1]}: {s.what}, {s.bolts} bolts "
        + "-" * (70 - len(s.what) - len(str(s.bolts))),
        f"  {K}:",
        f'    doc: "the dock clamp holding the AGV at station {s.id[-1]}"',
        "    goal:     {close: bool = false}",
        "    measured: {closed: bool = false}",
        "    controlled:",
        '      clamp:   "!close / close := true"',
        '      unclamp: "close / close := false"',
        "    effects:",
        f'      closes: {{do: "close && !closed && agv.at == {s.id} && !agv.drive / closed := true", timeout: 2s}}',
        '      opens:  {do: "!close && closed / closed := false", timeout: 2s}',
        "    maintenance:",
        '      open_by_hand: {do: "true / close := false, closed := false", doc: "open the clamp with its hand valve"}',
        "    specs:",
        f'      on_a_docked_agv: {{invariant: "!(close && (agv.at != {s.id} || agv.drive))", doc: "the clamp closes only on a standing AGV"}}',
        "",
        f"  {R}:",
        "    goal:",
        f'      ref:  "{domain} = home"',
        "      lock: bool = false",
        "    measured:",
        f'      act:    "{domain} = home"',
        "      locked: bool = false",
        '      tool:   "{none, gripper, nutrunner} = none"',
        "    estimated:",
        '      moving: {domain: bool, initial: false, doc: "a motion was commanded and has not arrived yet"}',
        "    controlled:",
    ]
    width = max(len(p) for p in poses) + 4
    for p in poses:
        name = f"to_{p}:".ljust(width + 1)
        out.append(
            f'      {name} "!moving && lock == locked && ref != {p} / ref := {p}, moving := true"'
        )
    out += [
        f'      {"lock:".ljust(width + 1)} "!lock / lock := true"',
        f'      {"unlock:".ljust(width + 1)} "lock / lock := false"',
        "    effects:",
        '      arrive: "moving / act := ref, moving := false"',
        "      attach_gripper:",
        f'        do: "lock && !locked && tool == none && act == gstand && !moving && {G}.docked / locked := true, tool := gripper, {G}.docked := false"',
        "        timeout: 3s",
    ]
    for st in ("a", "b"):
        out += [
            f"      attach_nutrunner_{st}:",
            f'        do: "lock && !locked && tool == none && act == stand_{st} && !moving && {N}.at == stand_{st} / locked := true, tool := nutrunner, {N}.at := robot"',
            "        timeout: 3s",
        ]
    out += [
        "      detach_gripper:",
        f'        do: "!lock && locked && tool == gripper && act == gstand && !moving / locked := false, tool := none, {G}.docked := true"',
        "        timeout: 3s",
    ]
    for st in ("a", "b"):
        out += [
            f"      detach_nutrunner_{st}:",
            f'        do: "!lock && locked && tool == nutrunner && act == stand_{st} && !moving / locked := false, tool := none, {N}.at := stand_{st}"',
            "        timeout: 3s",
        ]
    out += [
        "    maintenance:",
        '      jog_home: {do: "true / ref := home, act := home, moving := false", doc: "an operator jogs the robot home"}',
        f'      hang_up_gripper: {{do: "true / lock := false, locked := false, tool := none, {G}.docked := true, {G}.close := false, {G}.holding := false", doc: "take the gripper off the robot and hang it on its stand"}}',
        "    specs:",
        '      gripper_left_on_its_stand: {invariant: "!(!lock && locked && tool == gripper && act != gstand)", doc: "the tool changer lets go of the gripper only on its stand"}',
        '      nutrunner_left_on_a_stand: {invariant: "!(!lock && locked && tool == nutrunner && act != stand_a && act != stand_b)", doc: "... and of the nutrunner only on one of its stands"}',
        '      still_while_coupling: {invariant: "!(moving && lock != locked)", doc: "no motion while the tool changer locks or unlocks"}',
        '      lock_only_at_a_stand: "!(lock && !locked && act != gstand && act != stand_a && act != stand_b)"',
        '      no_gripper_to_stand_a: {invariant: "!(ref == stand_a && tool == gripper)", doc: "the gripper would hit the nutrunner on its stand"}',
        '      no_gripper_to_stand_b: "!(ref == stand_b && tool == gripper)"',
        '      no_nutrunner_to_gstand: {invariant: "!(ref == gstand && tool == nutrunner)", doc: "the nutrunner would hit the gripper on its stand"}',
        '      rack_with_gripper: {invariant: "!(ref == rack && tool != gripper)", doc: "only the gripper reaches into the kit rack"}',
        f'      engine_clamped: {{invariant: "!((act == engine || ref == engine) && !{K}.closed)", doc: "over the engine only while the AGV is clamped"}}',
    ]
    for i, b in enumerate(s.bolt_names):
        if i == 0:
            out += [
                f'      {b}_pose: {{invariant: "!(ref == {b} && tool != nutrunner)", doc: "bolt poses only with the nutrunner (another tool would hit the {P})"}}',
                f'      {b}_clamped: {{invariant: "!((act == {b} || ref == {b}) && !{K}.closed)", doc: "at a bolt only while the AGV is clamped"}}',
                f'      {b}_after_placing: {{invariant: "!(ref == {b} && moving && !{B}.bolts_in)", doc: "to a bolt only once the bolts are in"}}',
                f'      {b}_skip_tight: {{invariant: "!(ref == {b} && moving && {B}.{b} != loose)", doc: "not to a bolt that is already tight"}}',
            ]
        else:
            out += [
                f'      {b}_pose: "!(ref == {b} && tool != nutrunner)"',
                f'      {b}_clamped: "!((act == {b} || ref == {b}) && !{K}.closed)"',
                f'      {b}_after_placing: "!(ref == {b} && moving && !{B}.bolts_in)"',
                f'      {b}_skip_tight: "!(ref == {b} && moving && {B}.{b} != loose)"',
            ]
    out += [
        "",
        f"  {G}:",
        "    goal:     {close: bool = false}",
        "    measured: {holding: bool = false, docked: bool = true}",
        "    controlled:",
        '      grip: "!close / close := true"',
        '      open: "close / close := false"',
        "    effects:",
        f'      grasp: {{do: "close && !holding && {R}.tool == gripper && {R}.act == rack && !{R}.moving && {P}.at == rack / holding := true", timeout: 1s}}',
        f'      set_down: {{do: "!close && holding && {P}.at == carried / holding := false, {P}.at := engine", timeout: 1s}}',
        f'      let_go_rack: {{do: "!close && holding && {P}.at == rack / holding := false", timeout: 1s}}',
        "    maintenance:",
        '      free_part: {do: "true / close := false, holding := false", doc: "open the jaws by hand (air valve)"}',
        "    specs:",
        '      powered_on_the_robot: {invariant: "!(close && docked)", doc: "a gripper on its stand has no air: never command it"}',
        f'      docked_open: {{invariant: "!(!{R}.lock && {R}.locked && {R}.tool == gripper && close)", doc: "the gripper goes back on its stand open"}}',
        f'      approach_rack_open: {{invariant: "!({R}.ref == rack && {R}.moving && close && !holding)", doc: "closed jaws would hit the {P}"}}',
        "",
        f"  {P}:",
        f'    doc: "{s.what}, lifted onto the engine at station {s.id[-1]}"',
        '    measured: {at: "{rack, carried, engine} = rack"}',
        "    effects:",
        f'      lift_off: {{do: "at == rack && {G}.holding && {R}.moving / at := carried", timeout: 2s, doc: "the {P} leaves the rack with the robot"}}',
        "    maintenance:",
        f'      restack: {{do: "true / at := rack", doc: "put the {P} back on the rack by hand"}}',
        "",
        f"  {N}:",
        "    goal:     {run: bool = false}",
        '    measured: {running: bool = false, at: "{stand_a, stand_b, robot} = stand_a"}',
        "    controller_lost: {run: false}",
        "    controlled:",
        '      start: "!run / run := true"',
        '      stop:  "run / run := false"',
        "    effects:",
        '      spin_up:   {do: "run && !running / running := true", timeout: 1s}',
        '      spin_down: {do: "!run && running / running := false", timeout: 1s}',
    ]
    for b in s.bolt_names:
        out.append(
            f'      tighten_{b}: {{do: "running && {R}.act == {b} && !{R}.moving && at == robot && {B}.bolts_in && {B}.{b} == loose / {B}.{b} := robot", timeout: 5s}}'
        )
    not_at_a_bolt = " && ".join(f"{R}.act != {b}" for b in s.bolt_names)
    out += [
        "    maintenance:",
        '      put_back: {do: "true / at := stand_a, run := false, running := false", doc: "put the nutrunner back on stand A by hand"}',
        '      to_stand_b_by_hand: {do: "at == stand_a / at := stand_b", doc: "an operator puts the nutrunner on stand B (after using it by hand)"}',
        f'      release_tool: {{do: "true / {R}.lock := false, {R}.locked := false, {R}.tool := none, at := stand_a", doc: "take the nutrunner off the robot and put it on stand A"}}',
        "    specs:",
        '      runs_on_the_robot: {invariant: "!(run && at != robot)", doc: "never switched on while on a stand"}',
        f'      runs_at_a_bolt: "!(run && {not_at_a_bolt})"',
        f'      still_robot: {{invariant: "!((run || running) && {R}.moving)", doc: "the spindle turns only while the robot stands still"}}',
        f'      not_released_running: "!(!{R}.lock && {R}.locked && {R}.tool == nutrunner && (run || running))"',
    ]
    for i, b in enumerate(s.bolt_names):
        body = f"!(run && !running && {R}.act == {b} && {B}.{b} != loose)"
        if i == 0:
            out.append(
                f'      {b}_once: {{invariant: "{body}", doc: "never started on a tight bolt (it would be torqued twice)"}}'
            )
        else:
            out.append(f'      {b}_once: "{body}"')
    out += [
        "",
        f"  {C}:",
        "    goal:     {trigger: bool = false}",
        '    measured: {found: "{none, stand_a, stand_b} = none"}',
        "    controller_lost: {trigger: false}",
        "    controlled:",
        '      snap: "!trigger / trigger := true"',
        '      done: "trigger / trigger := false"',
        "    effects:",
        f'      see_a: {{do: "trigger && found != stand_a && {N}.at == stand_a / found := stand_a", timeout: 2s}}',
        f'      see_b: {{do: "trigger && found != stand_b && {N}.at == stand_b / found := stand_b", timeout: 2s}}',
        f'      lose:  {{do: "trigger && found != none && {N}.at == robot / found := none", timeout: 2s}}',
        '      clear: {do: "!trigger && found != none / found := none", timeout: 1s}',
        "    maintenance:",
        '      recalibrate: {do: "true / trigger := false, found := none", doc: "restart the camera"}',
        "    specs:",
        f'      robot_still: {{invariant: "!(trigger && {R}.moving)", doc: "a moving robot blurs the image"}}',
        f'      view_clear: {{invariant: "!(trigger && {P}.at == carried)", doc: "the lifted {P} hides the stands"}}',
        "",
        f"  {B}:",
        f'    doc: "the bolts of {s.what}, as station {s.id[-1]}\'s torque controller and sensors report them"',
        "    measured:   # each bolt: loose, or tightened by the robot or by hand",
        "      bolts_in: bool = false",
    ]
    for b in s.bolt_names:
        out.append(f'      {b}: "{{robot, hand, loose}} = loose"')
    out.append("")
    return out


def engine() -> list[str]:
    return [
        "  engine:",
        '    doc: "the engine on the AGV, as station 2\'s sensors report it"',
        "    measured: {filters: bool = false}",
        "",
    ]


def operator() -> list[str]:
    tasks = ["none"]
    for s in STATIONS:
        tasks += s.left_tasks + s.right_tasks
    places = ["away"] + [f"{s.id}_{side}" for s in STATIONS for side in ("left", "right")]
    out = [
        "  operator:",
        "    operator: true",
        '    doc: "the person serving both stations: instructions on the screens, acknowledgements on a watch"',
        f'    goal:     {{task: "{{{", ".join(tasks)}}} = none"}}',
        f'    measured: {{at: "{{{", ".join(places)}}} = away", guiding: bool = false}}',
        "    controller_lost: {task: none}",
        "    controlled:",
    ]
    for t in tasks[1:]:
        out.append(f'      ask_{t}: "task == none / task := {t}"')
    out.append('      thank: "task != none / task := none"')
    out.append("    effects:")
    for s in STATIONS:
        for side, ts in (("left", s.left_tasks), ("right", s.right_tasks)):
            place = f"{s.id}_{side}"
            out.append(
                f'      go_{place}: {{do: "({any_of("task", ts)}) && at != {place} && !guiding / at := {place}", timeout: 1min}}'
            )
    out.append(
        '      go_away: {do: "task == none && at != away && !guiding / at := away", timeout: 1min}'
    )
    released = []
    for s in STATIONS:
        G, P = s.r("gripper"), s.part
        out.append(
            f'      take_{P}: {{do: "task == {s.id}_lift && at == {s.id}_left && !guiding && {P}.at != engine && {G}.holding / guiding := true", timeout: 1min}}'
        )
        released.append(f"(task != {s.id}_lift || {P}.at == engine)")
    out.append(
        f'      let_go: {{do: "guiding && {" && ".join(released)} / guiding := false", timeout: 30s}}'
    )
    for s in STATIONS:
        B, P = s.joint, s.part
        out.append(
            f'      place_{s.id}_bolts: {{do: "task == {s.id}_place_bolts && at == {s.id}_left && {P}.at == engine && !{B}.bolts_in / {B}.bolts_in := true", timeout: 3min, doc: "acknowledged on the watch"}}'
        )
    for s in STATIONS:
        B = s.joint
        for side, bolts in (("left", s.left), ("right", s.right)):
            for b in bolts:
                if b in s.corners:
                    continue
                out.append(
                    f'      hand_{s.id}_{b}: {{do: "task == {s.id}_bolts_{side} && at == {s.id}_{side} && {B}.bolts_in && {B}.{b} == loose / {B}.{b} := hand", timeout: 1min}}'
                )
    out += [
        '      mount_filters: {do: "task == st2_filters && at == st2_right && sump.at == engine && !engine.filters / engine.filters := true", timeout: 3min}',
        "    maintenance:",
        '      step_back: {do: "true / at := away, guiding := false", doc: "the operator steps out of the line"}',
        "    specs:",
    ]
    for s in STATIONS:
        R, P, B = s.r("robot"), s.part, s.joint
        first = s is ST1

        def d(text: str, first: bool = first) -> str:  # the first station's specs say why
            return f', doc: "{text}"}}' if first else "}"

        out += [
            f'      {s.id}_lift_with_the_robot: {{invariant: "!(task == {s.id}_lift && {R}.tool != gripper)"'
            + d("call the operator to lift only once the robot has the gripper"),
            f'      {s.id}_lift_at_the_engine: "!(task == {s.id}_lift && agv.at != {s.id})"',
            f'      {s.id}_place_on_the_{P}: {{invariant: "!(task == {s.id}_place_bolts && {P}.at != engine)"'
            + d("instructions the person can carry out"),
            f'      {s.id}_bolts_after_placing: "!((task == {s.id}_bolts_left || task == {s.id}_bolts_right) && !{B}.bolts_in)"',
        ]
    out += [
        '      filters_at_the_engine: "!(task == st2_filters && agv.at != st2)"',
        "",
    ]
    return out


def model_specs() -> list[str]:
    out = [
        "specs:",
        "  # the AGV moves the engine only when nobody works on it",
        '  agv_unclamped_st1: {invariant: "!(agv.drive && (st1_clamp.close || st1_clamp.closed))", doc: "the AGV drives only with both dock clamps open"}',
        '  agv_unclamped_st2: "!(agv.drive && (st2_clamp.close || st2_clamp.closed))"',
        '  agv_still_operator: "!(agv.drive && operator.at != away)"',
        '  agv_no_instructions: {invariant: "!(agv.drive && operator.task != none)", doc: "nobody is called in while the engine moves"}',
        '  agv_still_frame: "!(agv.drive && frame.at == carried)"',
        '  agv_still_sump: "!(agv.drive && sump.at == carried)"',
        "  # the shared kit rack between the stations",
        '  one_robot_at_the_rack: {invariant: "!((st1_robot.act == rack || st1_robot.ref == rack) && (st2_robot.act == rack || st2_robot.ref == rack))", doc: "both robots reach into the rack: one at a time"}',
    ]
    for s in STATIONS:
        R, G, P, C = s.r("robot"), s.r("gripper"), s.part, s.r("camera")
        first = s is ST1
        here = f"(operator.guiding && operator.at == {s.id}_left)"
        at_station = f"operator.at == {s.id}_left || operator.at == {s.id}_right"
        called = " || ".join(f"operator.task == {t}" for t in s.left_tasks + s.right_tasks)
        left = f"operator.at == {s.id}_left || " + " || ".join(
            f"operator.task == {t}" for t in s.left_tasks
        )
        right = f"operator.at == {s.id}_right || " + " || ".join(
            f"operator.task == {t}" for t in s.right_tasks
        )

        def spec(name: str, body: str, doc: str, first: bool = first) -> str:
            if first and doc:
                return f'  {name}: {{invariant: "{body}", doc: "{doc}"}}'
            return f'  {name}: "{body}"'

        out += [
            f"  # station {s.id[-1]}: {s.what}",
            spec(f"{s.id}_{P}_over_engine", f"!({P}.at == carried && agv.at != {s.id})",
                 f"the {P} leaves the rack only with an engine to put it on"),
            spec(f"{s.id}_{P}_released_on_engine",
                 f"!(!{G}.close && {G}.holding && {P}.at == carried && ({R}.act != engine || {R}.moving))", ""),
            spec(f"{s.id}_{P}_goes_to_engine", f"!({P}.at == carried && {R}.ref != engine)", ""),
            spec(f"{s.id}_{P}_lifted_together", f"!({R}.moving && {G}.holding && !{here})",
                 "the heavy part moves only with the operator holding the other end"),
            spec(f"{s.id}_engine_pose_shared",
                 f"!({R}.moving && {R}.ref == engine && !{here} && ({at_station} || {called}))",
                 "the robot comes down over the engine only with nobody at the station or called to it, or carrying the part with the operator"),
            spec(f"{s.id}_rack_shared", f"!({R}.moving && {R}.ref == rack && ({left}))", ""),
        ]  # fmt: skip
        for side, bolts, who in (("left", s.left, left), ("right", s.right, right)):
            for i, b in enumerate(bolts):
                doc = "the robot keeps off the side where the operator works or is sent to"
                out.append(
                    spec(f"{s.id}_{b}_operator_side",
                         f"!(({who}) && ({R}.act == {b} || {R}.ref == {b}))",
                         doc if side == "left" and i == 0 else "")
                )  # fmt: skip
        out += [
            f"  # the camera shows station {s.id[-1]}'s tool changer where the nutrunner is",
            f'  {s.id}_lock_where_seen_a: "!({R}.lock && !{R}.locked && {R}.act == stand_a && !({C}.trigger && {C}.found == stand_a))"',
            f'  {s.id}_lock_where_seen_b: "!({R}.lock && !{R}.locked && {R}.act == stand_b && !({C}.trigger && {C}.found == stand_b))"',
        ]
    out.append("")
    return out


def decisions() -> list[str]:
    out = ["decisions:", '  engine_at: "{coming, st1, st2, gone} = coming"']
    for s in STATIONS:
        out += [
            f"  {s.id}_clamped: bool = false",
            f'  {s.id}_nutrunner_at: "{{unknown, stand_a, stand_b}} = unknown"',
            f"  {s.id}_{s.part}_on: bool = false",
            f"  {s.id}_bolts_in: bool = false",
        ]
        out += [f"  {s.id}_tight_left: bool = false", f"  {s.id}_tight_right: bool = false"]
        if s is ST2:
            out.append("  filters_on: bool = false")
        out.append(f"  {s.id}_released: bool = false")
    out.append("")
    return out


def decision_names() -> list[str]:
    return [line.split(":")[0].strip() for line in decisions()[1:] if line]


def operations() -> list[str]:
    out = [
        "operations:",
        '  bring_engine: {pre: "engine_at == coming", goal: "agv.at == st1 && !agv.drive", effects: "engine_at := st1"}',
    ]
    for s in STATIONS:
        G, P, B, C, K = s.r("gripper"), s.part, s.joint, s.r("camera"), s.r("clamp")
        d = s.id
        where = "engine_at == st1" if s is ST1 else "(engine_at == st1 || engine_at == st2)"
        out += [
            f"  # station {d[-1]}",
            f'  {d}_clamp: {{pre: "engine_at == {d} && !{d}_clamped", goal: "{K}.closed", effects: "{d}_clamped := true"}}',
            f"  {d}_locate_nutrunner:",
            f'    pre: "{where} && {d}_nutrunner_at == unknown"',
            "    variants:",
            f'      on_stand_a: {{goal: "{C}.found == stand_a", effects: "{d}_nutrunner_at := stand_a"}}',
            f'      on_stand_b: {{goal: "{C}.found == stand_b", effects: "{d}_nutrunner_at := stand_b"}}',
            f"  {d}_lift_{P}:",
            f'    pre: "{d}_clamped && !{d}_{P}_on"',
            f'    goal: "{P}.at == engine && !{G}.holding && !operator.guiding"',
            f'    effects: "{d}_{P}_on := true"',
            f'  {d}_place_bolts: {{pre: "{d}_{P}_on && !{d}_bolts_in", goal: "{B}.bolts_in", effects: "{d}_bolts_in := true"}}',
        ]
        for side, bolts in (("left", s.left), ("right", s.right)):
            tight = " && ".join(f"{B}.{b} != loose" for b in bolts)
            out += [
                f"  {d}_tighten_{side}:",
                f'    pre: "{d}_bolts_in && !{d}_tight_{side}"',
                f'    goal: "{tight}"',
                f'    effects: "{d}_tight_{side} := true"',
            ]
        done = [f"{d}_tight_left", f"{d}_tight_right"]
        if s is ST2:
            out.append(
                f'  st2_mount_filters: {{pre: "st2_{P}_on && !filters_on", goal: "engine.filters", effects: "filters_on := true"}}'
            )
            done.append("filters_on")
        out += [
            f"  {d}_release:",
            f'    pre: "{d}_clamped && !{d}_released && {" && ".join(done)}"',
            f'    goal: "!{K}.close && !{K}.closed"',
            f'    effects: "{d}_released := true"',
        ]
        if s is ST1:
            out.append(
                '  to_st2: {pre: "engine_at == st1 && st1_released", goal: "agv.at == st2 && !agv.drive", effects: "engine_at := st2"}'
            )
    out += [
        '  send_away: {pre: "engine_at == st2 && st2_released", goal: "agv.at == outside && !agv.drive", effects: "engine_at := gone"}',
        "",
        "intentions:",
        "  assemble:",
        '    goal: "engine_at == gone"',
        "    start: true",
        f"    reset: [{', '.join(decision_names())}]",
        '    doc: "one engine, from docking at station 1 to leaving station 2"',
        "",
        "operation_specs:",
    ]
    for s in STATIONS:
        d, P = s.id, s.part
        out.append(
            f"  {d}_look_before_lifting: {{before: [{d}_locate_nutrunner, {d}_lift_{P}]}}   # the lifted {P} hides the stands"
        )
    out += [
        "  filters_on_bolted_sump: {before: [st2_place_bolts, st2_mount_filters]}",
        '  one_job_for_the_operator: "!(op.st2_place_bolts == executing && op.st2_mount_filters == executing)"',
        "",
    ]
    return out


def verify() -> list[str]:
    out = [
        "# Invariants, proven by k-induction (SAT).",
        "verify:",
        "  leaves_assembled:",
        '    invar: "(engine_at == st2 || engine_at == gone -> st1_released) && (engine_at == gone -> st2_released) && (st2_released -> filters_on)"',
        '    doc: "the AGV takes the engine on only when station 1 has released it, and out only when station 2 has"',
    ]
    for s in STATIONS:
        R, G, N, P = s.r("robot"), s.r("gripper"), s.r("nutrunner"), s.part
        B = s.joint
        loose = " && ".join(f"{B}.{b} == loose" for b in s.bolt_names)
        out += [
            f"  {s.id}_bolts_on_the_{P}:",
            f'    invar: "({B}.bolts_in || ({loose})) && (!{B}.bolts_in || {P}.at == engine)"',
            f"  {s.id}_{P}_carried_is_held:",
            f'    invar: "{P}.at == carried -> {G}.holding"',
            f"  {s.id}_tool_changer_locked_on_a_tool:",
            f'    invar: "{R}.locked <-> {R}.tool != none"',
            f"  {s.id}_one_nutrunner:",
            f'    invar: "({R}.tool == nutrunner <-> {N}.at == robot) && ({R}.tool == gripper <-> !{G}.docked)"',
        ]
    out.append(
        '  one_robot_at_the_rack: {invar: "!(st1_robot.act == rack && st2_robot.act == rack)"}'
    )
    return out


def model_text() -> str:
    lines = [*header(), *agv()]
    for s in STATIONS:
        lines += station(s)
    lines += [*operator(), *engine(), *model_specs(), *decisions(), *operations(), *verify()]
    return "\n".join(lines).replace("  # ---- ", "\n  # ---- ").rstrip() + "\n"


def with_counts(text: str) -> str:
    from seqplan import load_model_text

    model = load_model_text(text, "two_stations.yaml")
    counts = (
        f"{len(model.resources)} resources, {len(model.all_transitions)} transitions, "
        f"{len(model.all_specs)} specifications, {len(model.operations)} operations"
    )
    return text.replace("COUNTS", counts, 1)


if __name__ == "__main__":
    sys.stdout.write(with_counts(model_text()))
