# The final-assembly station of the thesis' section 5.2 (the UNIFICATION project), at about the
# thesis' size (8 resources, 81 transitions, 53 specifications, 12 operations; the thesis: 6
# resources, 84 transitions of which 30 from operations, 58 specifications). A truck engine
# arrives on an AGV; a robot and an operator lift a heavy ladder frame onto it together; the
# operator places the bolts; the robot tightens them with a nutrunner, or the operator does by
# hand, in any order the operation specifications allow; the operator mounts the oil filters;
# the AGV takes the engine away. Specifications coordinate the cell; they are not a safety
# function (the safety PLC keeps people safe).
#
# Resources:
# - agv: the engine's carrier. `drive` enables it, `dest` is where it goes. When it docks, the
#   next engine arrives with its kit: a frame on the rack, the bolts out and loose, no filters.
#   Without a controller it stops (`controller_lost`).
# - robot: a collaborative robot with a tool changer (`lock` commanded, `locked` and `tool`
#   measured) moving between named poses: home, the tool stands (gstand for the gripper,
#   stand_a and stand_b for the nutrunner), the kit rack, the frame's set-down pose over the
#   engine and one pose per bolt. `moving` is the controller's memory of a commanded motion
#   that has not arrived (estimated), so specifications can say "while the robot moves".
# - gripper and nutrunner: the robot's tools, each on a stand when not attached. The nutrunner
#   switches off without a controller.
# - camera: a fixed 3D camera over the nutrunner's two stands. While triggered it tracks where
#   the nutrunner lies; the tool changer locks onto the nutrunner only where the camera sees it.
# - frame: the ladder frame: on the kit rack, carried (by the robot and the operator together),
#   or on the engine.
# - operator (`operator: true`): a person. `task` is the instruction on the station's screen;
#   where they stand (away; left, by the rack and bolts b1-b3; right, by the filters and bolts
#   b4-b6), whether they hold the frame (`guiding`), the bolts they place and tighten and the
#   filters they mount are effects, seen by the station's sensors or acknowledged on a watch.
# - engine: what the torque controller and the station's sensors say about the engine at the
#   station: bolts in, each bolt loose or tightened (by the robot or by hand), filters on.
#
# Operations: bring_engine; locate_nutrunner (variants: on stand A or B); lift_frame;
# place_bolts; tighten_b1 .. tighten_b6, each with the variants robot and by_hand; mount_filters;
# send_away. Each variant is also an automatic transition, so a bolt the operator tightens out
# of the planned order still completes its operation. The intention `assemble` does one engine;
# started again, it resets the decision variables for the next one.
#
# Try:
#   seqplan show examples/assembly_cell.yaml
#   seqplan guards examples/assembly_cell.yaml
#   seqplan plan examples/assembly_cell.yaml --goal 'agv.at == station && !agv.drive'
#   seqplan plan examples/assembly_cell.yaml --goal 'engine.b1 == robot' --from agv.at=station \
#     --from agv.dest=station --from frame.at=engine --from engine.bolts_in=true
#   seqplan check examples/assembly_cell.yaml
model: assembly_cell
defaults:
  effect_timeout: 10s
  max_steps: 30
resources:
  agv:
    doc: "the AGV carrying the engine; the next engine comes with the next docking"
    goal:     {drive: bool = false, dest: "{outside, station} = outside"}
    measured: {at: "{outside, between, station} = outside"}
    controller_lost: {drive: false}
    controlled:
      go:         "!drive / drive := true"
      halt:       "drive / drive := false"
      to_station: "dest == outside && !drive / dest := station"
      to_outside: "dest == station && !drive / dest := outside"
    effects:
      leave_outside: {do: "drive && dest == station && at == outside / at := between", timeout: 30s}
      dock:
        do: >-
          drive && dest == station && at == between / at := station, frame.at := rack,
          engine.bolts_in := false, engine.b1 := loose, engine.b2 := loose,
          engine.b3 := loose, engine.b4 := loose, engine.b5 := loose, engine.b6 := loose,
          engine.filters := false
        timeout: 30s
        doc: "a new engine docks, with its kit (a frame on the rack and the bolts)"
      leave_station: {do: "drive && dest == outside && at == station / at := between", timeout: 30s}
      reach_outside: {do: "drive && dest == outside && at == between / at := outside", timeout: 30s}
    maintenance:
      push_out: {do: "true / drive := false, dest := outside, at := outside", doc: "push the AGV out of the station by hand"}
      push_in: {do: "true / drive := false, dest := station, at := station", doc: "push the AGV into the station by hand"}

  robot:
    goal:
      ref:  "{home, gstand, stand_a, stand_b, rack, engine, b1, b2, b3, b4, b5, b6} = home"
      lock: bool = false
    measured:
      act:    "{home, gstand, stand_a, stand_b, rack, engine, b1, b2, b3, b4, b5, b6} = home"
      locked: bool = false
      tool:   "{none, gripper, nutrunner} = none"
    estimated:
      moving: {domain: bool, initial: false, doc: "a motion was commanded and has not arrived yet"}
    controlled:
      to_home:      "!moving && lock == locked && ref != home / ref := home, moving := true"
      to_gstand:    "!moving && lock == locked && ref != gstand / ref := gstand, moving := true"
      to_stand_a:   "!moving && lock == locked && ref != stand_a / ref := stand_a, moving := true"
      to_stand_b:   "!moving && lock == locked && ref != stand_b / ref := stand_b, moving := true"
      to_rack:      "!moving && lock == locked && ref != rack / ref := rack, moving := true"
      to_engine:    "!moving && lock == locked && ref != engine / ref := engine, moving := true"
      to_b1:        "!moving && lock == locked && ref != b1 / ref := b1, moving := true"
      to_b2:        "!moving && lock == locked && ref != b2 / ref := b2, moving := true"
      to_b3:        "!moving && lock == locked && ref != b3 / ref := b3, moving := true"
      to_b4:        "!moving && lock == locked && ref != b4 / ref := b4, moving := true"
      to_b5:        "!moving && lock == locked && ref != b5 / ref := b5, moving := true"
      to_b6:        "!moving && lock == locked && ref != b6 / ref := b6, moving := true"
      lock:         "!lock / lock := true"
      unlock:       "lock / lock := false"
    effects:
      arrive: "moving / act := ref, moving := false"
      attach_gripper:
        do: "lock && !locked && tool == none && act == gstand && !moving && gripper.docked / locked := true, tool := gripper, gripper.docked := false"
        timeout: 3s
      attach_nutrunner_a:
        do: "lock && !locked && tool == none && act == stand_a && !moving && nutrunner.at == stand_a / locked := true, tool := nutrunner, nutrunner.at := robot"
        timeout: 3s
      attach_nutrunner_b:
        do: "lock && !locked && tool == none && act == stand_b && !moving && nutrunner.at == stand_b / locked := true, tool := nutrunner, nutrunner.at := robot"
        timeout: 3s
      detach_gripper:
        do: "!lock && locked && tool == gripper && act == gstand && !moving / locked := false, tool := none, gripper.docked := true"
        timeout: 3s
      detach_nutrunner_a:
        do: "!lock && locked && tool == nutrunner && act == stand_a && !moving / locked := false, tool := none, nutrunner.at := stand_a"
        timeout: 3s
      detach_nutrunner_b:
        do: "!lock && locked && tool == nutrunner && act == stand_b && !moving / locked := false, tool := none, nutrunner.at := stand_b"
        timeout: 3s
    maintenance:
      jog_home: {do: "true / ref := home, act := home, moving := false", doc: "an operator jogs the robot home"}
      hang_up_gripper: {do: "true / lock := false, locked := false, tool := none, gripper.docked := true, gripper.close := false, gripper.holding := false", doc: "take the gripper off the robot and hang it on its stand"}
    specs:
      gripper_left_on_its_stand: {invariant: "!(!lock && locked && tool == gripper && act != gstand)", doc: "the tool changer lets go of the gripper only on its stand"}
      nutrunner_left_on_a_stand: {invariant: "!(!lock && locked && tool == nutrunner && act != stand_a && act != stand_b)", doc: "... and of the nutrunner only on one of its stands"}
      still_while_coupling: {invariant: "!(moving && lock != locked)", doc: "no motion while the tool changer locks or unlocks"}
      lock_only_at_a_stand: "!(lock && !locked && act != gstand && act != stand_a && act != stand_b)"
      no_gripper_to_stand_a: {invariant: "!(ref == stand_a && tool == gripper)", doc: "the gripper would hit the nutrunner on its stand"}
      no_gripper_to_stand_b: "!(ref == stand_b && tool == gripper)"
      no_nutrunner_to_gstand: {invariant: "!(ref == gstand && tool == nutrunner)", doc: "the nutrunner would hit the gripper on its stand"}
      rack_with_gripper: {invariant: "!(ref == rack && tool != gripper)", doc: "only the gripper reaches into the kit rack"}
      b1_pose: {invariant: "!(ref == b1 && tool != nutrunner)", doc: "bolt poses only with the nutrunner (another tool would hit the frame)"}
      b2_pose: "!(ref == b2 && tool != nutrunner)"
      b3_pose: "!(ref == b3 && tool != nutrunner)"
      b4_pose: "!(ref == b4 && tool != nutrunner)"
      b5_pose: "!(ref == b5 && tool != nutrunner)"
      b6_pose: "!(ref == b6 && tool != nutrunner)"

  gripper:
    goal:     {close: bool = false}
    measured: {holding: bool = false, docked: bool = true}
    controlled:
      grip: "!close / close := true"
      open: "close / close := false"
    effects:
      grasp: {do: "close && !holding && robot.tool == gripper && robot.act == rack && !robot.moving && frame.at == rack / holding := true", timeout: 1s}
      set_down: {do: "!close && holding && frame.at == carried / holding := false, frame.at := engine", timeout: 1s}
      let_go_rack: {do: "!close && holding && frame.at == rack / holding := false", timeout: 1s}
    maintenance:
      free_frame: {do: "true / close := false, holding := false", doc: "open the jaws by hand (air valve)"}
    specs:
      powered_on_the_robot: {invariant: "!(close && docked)", doc: "a gripper on its stand has no air: never command it"}
      docked_open: {invariant: "!(!robot.lock && robot.locked && robot.tool == gripper && close)", doc: "the gripper goes back on its stand open"}
      approach_rack_open: {invariant: "!(robot.ref == rack && robot.moving && close && !holding)", doc: "closed jaws would hit the frame"}

  frame:
    measured: {at: "{rack, carried, engine} = rack"}
    effects:
      lift_off: {do: "at == rack && gripper.holding && robot.moving / at := carried", timeout: 2s, doc: "the frame leaves the rack with the robot"}
    maintenance:
      restack: {do: "true / at := rack", doc: "put the frame back on the rack by hand"}

  nutrunner:
    goal:     {run: bool = false}
    measured: {running: bool = false, at: "{stand_a, stand_b, robot} = stand_a"}
    controller_lost: {run: false}
    controlled:
      start: "!run / run := true"
      stop:  "run / run := false"
    effects:
      spin_up:   {do: "run && !running / running := true", timeout: 1s}
      spin_down: {do: "!run && running / running := false", timeout: 1s}
      tighten_b1: {do: "running && robot.act == b1 && !robot.moving && at == robot && engine.bolts_in && engine.b1 == loose / engine.b1 := robot", timeout: 5s}
      tighten_b2: {do: "running && robot.act == b2 && !robot.moving && at == robot && engine.bolts_in && engine.b2 == loose / engine.b2 := robot", timeout: 5s}
      tighten_b3: {do: "running && robot.act == b3 && !robot.moving && at == robot && engine.bolts_in && engine.b3 == loose / engine.b3 := robot", timeout: 5s}
      tighten_b4: {do: "running && robot.act == b4 && !robot.moving && at == robot && engine.bolts_in && engine.b4 == loose / engine.b4 := robot", timeout: 5s}
      tighten_b5: {do: "running && robot.act == b5 && !robot.moving && at == robot && engine.bolts_in && engine.b5 == loose / engine.b5 := robot", timeout: 5s}
      tighten_b6: {do: "running && robot.act == b6 && !robot.moving && at == robot && engine.bolts_in && engine.b6 == loose / engine.b6 := robot", timeout: 5s}
    maintenance:
      put_back: {do: "true / at := stand_a, run := false, running := false", doc: "put the nutrunner back on stand A by hand"}
      to_stand_b_by_hand: {do: "at == stand_a / at := stand_b", doc: "an operator puts the nutrunner on stand B (after using it by hand)"}
      release_tool: {do: "true / robot.lock := false, robot.locked := false, robot.tool := none, at := stand_a", doc: "take the nutrunner off the robot and put it on stand A"}
    specs:
      runs_on_the_robot: {invariant: "!(run && at != robot)", doc: "never switched on while on a stand"}
      runs_at_a_bolt: "!(run && robot.act != b1 && robot.act != b2 && robot.act != b3 && robot.act != b4 && robot.act != b5 && robot.act != b6)"
      still_robot: {invariant: "!((run || running) && robot.moving)", doc: "the spindle turns only while the robot stands still"}
      not_released_running: "!(!robot.lock && robot.locked && robot.tool == nutrunner && (run || running))"
      b1_once: {invariant: "!(run && !running && robot.act == b1 && engine.b1 != loose)", doc: "never started on a tight bolt (it would be torqued twice)"}
      b2_once: "!(run && !running && robot.act == b2 && engine.b2 != loose)"
      b3_once: "!(run && !running && robot.act == b3 && engine.b3 != loose)"
      b4_once: "!(run && !running && robot.act == b4 && engine.b4 != loose)"
      b5_once: "!(run && !running && robot.act == b5 && engine.b5 != loose)"
      b6_once: "!(run && !running && robot.act == b6 && engine.b6 != loose)"

  camera:
    goal:     {trigger: bool = false}
    measured: {found: "{none, stand_a, stand_b} = none"}
    controller_lost: {trigger: false}
    controlled:
      snap: "!trigger / trigger := true"
      done: "trigger / trigger := false"
    effects:
      see_a: {do: "trigger && found != stand_a && nutrunner.at == stand_a / found := stand_a", timeout: 2s}
      see_b: {do: "trigger && found != stand_b && nutrunner.at == stand_b / found := stand_b", timeout: 2s}
      lose:  {do: "trigger && found != none && nutrunner.at == robot / found := none", timeout: 2s}
      clear: {do: "!trigger && found != none / found := none", timeout: 1s}
    maintenance:
      recalibrate: {do: "true / trigger := false, found := none", doc: "restart the camera"}
    specs:
      robot_still: {invariant: "!(trigger && robot.moving)", doc: "a moving robot blurs the image"}
      view_clear: {invariant: "!(trigger && frame.at == carried)", doc: "the lifted frame hides the stands"}

  operator:
    operator: true
    doc: "the person at the station: instructions on a screen, acknowledgements on a watch"
    goal:     {task: "{none, lift, place_bolts, bolts_left, bolts_right, mount_filters} = none"}
    measured: {at: "{away, left, right} = away", guiding: bool = false}
    controller_lost: {task: none}
    controlled:
      ask_lift:        "task == none / task := lift"
      ask_place_bolts: "task == none / task := place_bolts"
      ask_bolts_left:  "task == none / task := bolts_left"
      ask_bolts_right: "task == none / task := bolts_right"
      ask_filters:     "task == none / task := mount_filters"
      thank:           "task != none / task := none"
    effects:
      go_left:  {do: "(task == lift || task == place_bolts || task == bolts_left) && at != left && !guiding / at := left", timeout: 1min}
      go_right: {do: "(task == bolts_right || task == mount_filters) && at != right && !guiding / at := right", timeout: 1min}
      go_away:  {do: "task == none && at != away && !guiding / at := away", timeout: 1min}
      take_frame: {do: "task == lift && at == left && !guiding && frame.at != engine && gripper.holding / guiding := true", timeout: 1min}
      let_go: {do: "guiding && (task != lift || frame.at == engine) / guiding := false", timeout: 30s}
      place_bolts: {do: "task == place_bolts && at == left && frame.at == engine && !engine.bolts_in / engine.bolts_in := true", timeout: 3min, doc: "acknowledged on the watch"}
      hand_b1: {do: "task == bolts_left && at == left && engine.bolts_in && engine.b1 == loose / engine.b1 := hand", timeout: 1min}
      hand_b2: {do: "task == bolts_left && at == left && engine.bolts_in && engine.b2 == loose / engine.b2 := hand", timeout: 1min}
      hand_b3: {do: "task == bolts_left && at == left && engine.bolts_in && engine.b3 == loose / engine.b3 := hand", timeout: 1min}
      hand_b4: {do: "task == bolts_right && at == right && engine.bolts_in && engine.b4 == loose / engine.b4 := hand", timeout: 1min}
      hand_b5: {do: "task == bolts_right && at == right && engine.bolts_in && engine.b5 == loose / engine.b5 := hand", timeout: 1min}
      hand_b6: {do: "task == bolts_right && at == right && engine.bolts_in && engine.b6 == loose / engine.b6 := hand", timeout: 1min}
      mount_filters: {do: "task == mount_filters && at == right && frame.at == engine && !engine.filters / engine.filters := true", timeout: 3min}
    maintenance:
      step_back: {do: "true / at := away, guiding := false", doc: "the operator steps out of the cell"}
    specs:
      lift_with_the_robot: {invariant: "!(task == lift && robot.tool != gripper)", doc: "call the operator to lift only once the robot has the gripper"}
      lift_at_the_engine: "!(task == lift && agv.at != station)"
      place_on_the_frame: {invariant: "!(task == place_bolts && frame.at != engine)", doc: "instructions the person can carry out"}
      bolts_after_placing: "!((task == bolts_left || task == bolts_right) && !engine.bolts_in)"
      filters_at_the_engine: "!(task == mount_filters && agv.at != station)"

  engine:
    doc: "the engine at the station, as the torque controller and the station's sensors report it"
    measured:   # each bolt: loose, or tightened by the robot or by hand (loose last: one bit says "tight")
      bolts_in: bool = false
      b1: "{robot, hand, loose} = loose"
      b2: "{robot, hand, loose} = loose"
      b3: "{robot, hand, loose} = loose"
      b4: "{robot, hand, loose} = loose"
      b5: "{robot, hand, loose} = loose"
      b6: "{robot, hand, loose} = loose"
      filters: bool = false

specs:
  # the AGV moves the engine only when nobody works on it
  agv_still_robot: "!(agv.drive && (robot.act == rack || robot.act == engine || robot.act == b1 || robot.act == b2 || robot.act == b3 || robot.act == b4 || robot.act == b5 || robot.act == b6 || robot.ref == rack || robot.ref == engine || robot.ref == b1 || robot.ref == b2 || robot.ref == b3 || robot.ref == b4 || robot.ref == b5 || robot.ref == b6))"
  agv_still_bolting: "!(agv.drive && (nutrunner.run || nutrunner.running))"
  agv_still_operator: "!(agv.drive && operator.at != away)"
  agv_no_instructions: {invariant: "!(agv.drive && operator.task != none)", doc: "nobody is called in while the engine moves"}
  agv_still_frame: "!(agv.drive && frame.at == carried)"
  # the ladder frame
  frame_over_engine: {invariant: "!(frame.at == carried && agv.at != station)", doc: "the frame leaves the rack only with an engine to put it on"}
  frame_released_on_engine: "!(!gripper.close && gripper.holding && frame.at == carried && (robot.act != engine || robot.moving))"
  frame_goes_to_engine: "!(frame.at == carried && robot.ref != engine)"
  frame_lifted_together: {invariant: "!(robot.moving && gripper.holding && !operator.guiding)", doc: "the heavy frame moves only with the operator holding the other end"}
  # the robot and the operator share the space over the engine
  engine_pose_shared: {invariant: "!(robot.moving && robot.ref == engine && !operator.guiding && (operator.at != away || operator.task != none))", doc: "the robot comes down over the engine only with nobody there or called, or carrying the frame with the operator"}
  rack_shared: "!(robot.moving && robot.ref == rack && (operator.at == left || operator.task == lift || operator.task == place_bolts || operator.task == bolts_left))"
  b1_operator_side: {invariant: "!((operator.at == left || operator.task == lift || operator.task == place_bolts || operator.task == bolts_left) && (robot.act == b1 || robot.ref == b1))", doc: "the robot keeps off the side where the operator works or is sent to"}
  b2_operator_side: "!((operator.at == left || operator.task == lift || operator.task == place_bolts || operator.task == bolts_left) && (robot.act == b2 || robot.ref == b2))"
  b3_operator_side: "!((operator.at == left || operator.task == lift || operator.task == place_bolts || operator.task == bolts_left) && (robot.act == b3 || robot.ref == b3))"
  b4_operator_side: "!((operator.at == right || operator.task == bolts_right || operator.task == mount_filters) && (robot.act == b4 || robot.ref == b4))"
  b5_operator_side: "!((operator.at == right || operator.task == bolts_right || operator.task == mount_filters) && (robot.act == b5 || robot.ref == b5))"
  b6_operator_side: "!((operator.at == right || operator.task == bolts_right || operator.task == mount_filters) && (robot.act == b6 || robot.ref == b6))"
  # the camera shows the tool changer where the nutrunner is
  lock_where_seen_a: "!(robot.lock && !robot.locked && robot.act == stand_a && !(camera.trigger && camera.found == stand_a))"
  lock_where_seen_b: "!(robot.lock && !robot.locked && robot.act == stand_b && !(camera.trigger && camera.found == stand_b))"

decisions:
  engine_at:    "{coming, here, gone} = coming"
  nutrunner_at: "{unknown, stand_a, stand_b} = unknown"
  frame_on:     bool = false
  bolts_in:     bool = false
  tight1: bool = false
  tight2: bool = false
  tight3: bool = false
  tight4: bool = false
  tight5: bool = false
  tight6: bool = false
  filters_on: bool = false

operations:
  bring_engine: {pre: "engine_at == coming", goal: "agv.at == station && !agv.drive", effects: "engine_at := here"}
  locate_nutrunner:
    pre: "engine_at == here && nutrunner_at == unknown"
    variants:
      on_stand_a: {goal: "camera.found == stand_a", effects: "nutrunner_at := stand_a"}
      on_stand_b: {goal: "camera.found == stand_b", effects: "nutrunner_at := stand_b"}
  lift_frame:
    pre: "engine_at == here && !frame_on"
    goal: "frame.at == engine && !gripper.holding && !operator.guiding"
    effects: "frame_on := true"
  place_bolts: {pre: "frame_on && !bolts_in", goal: "engine.bolts_in", effects: "bolts_in := true"}
  tighten_b1:
    pre: "bolts_in && !tight1"
    variants:
      robot:   {goal: "engine.b1 == robot", effects: "tight1 := true"}
      by_hand: {goal: "engine.b1 == hand", effects: "tight1 := true"}
  tighten_b2:
    pre: "bolts_in && !tight2"
    variants:
      robot:   {goal: "engine.b2 == robot", effects: "tight2 := true"}
      by_hand: {goal: "engine.b2 == hand", effects: "tight2 := true"}
  tighten_b3:
    pre: "bolts_in && !tight3"
    variants:
      robot:   {goal: "engine.b3 == robot", effects: "tight3 := true"}
      by_hand: {goal: "engine.b3 == hand", effects: "tight3 := true"}
  tighten_b4:
    pre: "bolts_in && !tight4"
    variants:
      robot:   {goal: "engine.b4 == robot", effects: "tight4 := true"}
      by_hand: {goal: "engine.b4 == hand", effects: "tight4 := true"}
  tighten_b5:
    pre: "bolts_in && !tight5"
    variants:
      robot:   {goal: "engine.b5 == robot", effects: "tight5 := true"}
      by_hand: {goal: "engine.b5 == hand", effects: "tight5 := true"}
  tighten_b6:
    pre: "bolts_in && !tight6"
    variants:
      robot:   {goal: "engine.b6 == robot", effects: "tight6 := true"}
      by_hand: {goal: "engine.b6 == hand", effects: "tight6 := true"}
  mount_filters: {pre: "frame_on && !filters_on", goal: "engine.filters", effects: "filters_on := true"}
  send_away:
    pre: "engine_at == here && tight1 && tight2 && tight3 && tight4 && tight5 && tight6 && filters_on"
    goal: "agv.at == outside && !agv.drive"
    effects: "engine_at := gone"

intentions:
  assemble:
    goal: "engine_at == gone"
    start: true
    reset: [engine_at, nutrunner_at, frame_on, bolts_in, tight1, tight2, tight3, tight4, tight5, tight6, filters_on]
    doc: "one engine, from docking to leaving"

operation_specs:
  look_before_lifting: {before: [locate_nutrunner, lift_frame]}   # the lifted frame hides the stands
  corners_first_b1: {before: [tighten_b1, tighten_b2]}            # the corners hold the frame flat
  corners_first_b3: {before: [tighten_b3, tighten_b2]}
  corners_first_b4: {before: [tighten_b4, tighten_b5]}
  corners_first_b6: {before: [tighten_b6, tighten_b5]}
  filters_on_bolted_frame: {before: [place_bolts, mount_filters]}
  one_job_for_the_operator: "!(op.place_bolts == executing && op.mount_filters == executing)"

# Invariants, proven by k-induction (SAT). CTL and LTL properties are not listed: NuSMV does not
# finish building this model's BDDs (minutes, not seconds), so they would only come out unknown.
# The ones worth checking once it does:
#   can_finish:     {ctl: "AG (engine_at == here -> EF engine_at == gone)"}
#   frame_stays_on: {ltl: "G (frame.at == engine -> (agv.at == between R frame.at == engine))"}
verify:
  leaves_assembled:
    invar: "engine_at == gone -> tight1 && tight2 && tight3 && tight4 && tight5 && tight6 && filters_on"
    doc: "the AGV takes the engine away only when every bolt is tight and the filters are on"
  bolts_on_the_frame:
    invar: "(engine.bolts_in || (engine.b1 == loose && engine.b2 == loose && engine.b3 == loose && engine.b4 == loose && engine.b5 == loose && engine.b6 == loose)) && (!engine.bolts_in || frame.at == engine)"
    doc: "no bolt is tightened before the bolts are in, nor are they put in before the frame is on"
  frame_carried_is_held:
    invar: "frame.at == carried -> gripper.holding"
  tool_changer_locked_on_a_tool:
    invar: "robot.locked <-> robot.tool != none"
  one_nutrunner:
    invar: "(robot.tool == nutrunner <-> nutrunner.at == robot) && (robot.tool == gripper <-> !gripper.docked)"
    doc: "each tool is either on the robot or on a stand, never both or neither"
