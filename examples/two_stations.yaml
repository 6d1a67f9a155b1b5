# Two final-assembly stations in a line, sharing one AGV and one operator: the assembly cell
# of examples/assembly_cell.yaml grown to a plant.
# Size: 17 resources, 236 transitions, 310 specifications, 18 operations.
#
# A truck engine arrives on the AGV and stops at station 1 (st1), where a robot and the
# operator lift the ladder frame onto it and 16 bolts hold it; the AGV takes it on to
# station 2 (st2), where the robot there and the operator lift the oil sump onto it, 24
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
resources:
  agv:
    doc: "the AGV carrying the engine through both stations; a new engine comes with each docking at station 1"
    goal:     {drive: bool = false, dest: "{outside, st1, st2} = outside"}
    measured: {at: "{outside, to_st1, st1, to_st2, st2, to_outside} = outside"}
    controller_lost: {drive: false}
    controlled:
      go:         "!drive / drive := true"
      halt:       "drive / drive := false"
      to_st1:     "dest == outside && !drive / dest := st1"
      to_st2:     "dest == st1 && !drive / dest := st2"
      to_outside: "dest == st2 && !drive / dest := outside"
    effects:
      leave_outside: {do: "drive && dest == st1 && at == outside / at := to_st1", timeout: 30s}
      dock_st1:
        do: >-
          drive && dest == st1 && at == to_st1 / at := st1, frame.at := rack, sump.at := rack, engine.filters := false, frame_bolts.bolts_in := false, frame_bolts.b1 := loose, frame_bolts.b2 := loose, frame_bolts.b3 := loose, frame_bolts.b4 := loose, frame_bolts.b5 := loose, frame_bolts.b6 := loose, frame_bolts.b7 := loose, frame_bolts.b8 := loose, frame_bolts.b9 := loose, frame_bolts.b10 := loose, frame_bolts.b11 := loose, frame_bolts.b12 := loose, frame_bolts.b13 := loose, frame_bolts.b14 := loose, frame_bolts.b15 := loose, frame_bolts.b16 := loose, sump_bolts.bolts_in := false, sump_bolts.b1 := loose, sump_bolts.b2 := loose, sump_bolts.b3 := loose, sump_bolts.b4 := loose, sump_bolts.b5 := loose, sump_bolts.b6 := loose, sump_bolts.b7 := loose, sump_bolts.b8 := loose, sump_bolts.b9 := loose, sump_bolts.b10 := loose, sump_bolts.b11 := loose, sump_bolts.b12 := loose, sump_bolts.b13 := loose, sump_bolts.b14 := loose, sump_bolts.b15 := loose, sump_bolts.b16 := loose, sump_bolts.b17 := loose, sump_bolts.b18 := loose, sump_bolts.b19 := loose, sump_bolts.b20 := loose, sump_bolts.b21 := loose, sump_bolts.b22 := loose, sump_bolts.b23 := loose, sump_bolts.b24 := loose
        timeout: 30s
        doc: "a new engine docks at station 1, with the kits of both stations on the rack"
      leave_st1:  {do: "drive && dest == st2 && at == st1 / at := to_st2", timeout: 30s}
      dock_st2:   {do: "drive && dest == st2 && at == to_st2 / at := st2", timeout: 30s}
      leave_st2:  {do: "drive && dest == outside && at == st2 / at := to_outside", timeout: 30s}
      reach_outside: {do: "drive && dest == outside && at == to_outside / at := outside", timeout: 30s}
    maintenance:
      push_out: {do: "true / drive := false, dest := outside, at := outside", doc: "push the AGV out of the line by hand"}
      push_to_st1: {do: "true / drive := false, dest := st1, at := st1", doc: "push the AGV into station 1 by hand"}
      push_to_st2: {do: "true / drive := false, dest := st2, at := st2", doc: "push the AGV into station 2 by hand"}

  # ---- station 1: the ladder frame, 16 bolts ----------------------------------------------------
  st1_clamp:
    doc: "the dock clamp holding the AGV at station 1"
    goal:     {close: bool = false}
    measured: {closed: bool = false}
    controlled:
      clamp:   "!close / close := true"
      unclamp: "close / close := false"
    effects:
      closes: {do: "close && !closed && agv.at == st1 && !agv.drive / closed := true", timeout: 2s}
      opens:  {do: "!close && closed / closed := false", timeout: 2s}
    maintenance:
      open_by_hand: {do: "true / close := false, closed := false", doc: "open the clamp with its hand valve"}
    specs:
      on_a_docked_agv: {invariant: "!(close && (agv.at != st1 || agv.drive))", doc: "the clamp closes only on a standing AGV"}

  st1_robot:
    goal:
      ref:  "{home, gstand, stand_a, stand_b, rack, engine, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12, b13, b14, b15, b16} = home"
      lock: bool = false
    measured:
      act:    "{home, gstand, stand_a, stand_b, rack, engine, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12, b13, b14, b15, b16} = home"
      locked: bool = false
      tool:   "{none, gripper, nutrunner} = none"
    estimated:
      moving: {domain: bool, initial: false, doc: "a motion was commanded and has not arrived yet"}
    controlled:
      to_home:     "!moving && lock == locked && ref != home / ref := home, moving := true"
      to_gstand:   "!moving && lock == locked && ref != gstand / ref := gstand, moving := true"
      to_stand_a:  "!moving && lock == locked && ref != stand_a / ref := stand_a, moving := true"
      to_stand_b:  "!moving && lock == locked && ref != stand_b / ref := stand_b, moving := true"
      to_rack:     "!moving && lock == locked && ref != rack / ref := rack, moving := true"
      to_engine:   "!moving && lock == locked && ref != engine / ref := engine, moving := true"
      to_b1:       "!moving && lock == locked && ref != b1 / ref := b1, moving := true"
      to_b2:       "!moving && lock == locked && ref != b2 / ref := b2, moving := true"
      to_b3:       "!moving && lock == locked && ref != b3 / ref := b3, moving := true"
      to_b4:       "!moving && lock == locked && ref != b4 / ref := b4, moving := true"
      to_b5:       "!moving && lock == locked && ref != b5 / ref := b5, moving := true"
      to_b6:       "!moving && lock == locked && ref != b6 / ref := b6, moving := true"
      to_b7:       "!moving && lock == locked && ref != b7 / ref := b7, moving := true"
      to_b8:       "!moving && lock == locked && ref != b8 / ref := b8, moving := true"
      to_b9:       "!moving && lock == locked && ref != b9 / ref := b9, moving := true"
      to_b10:      "!moving && lock == locked && ref != b10 / ref := b10, moving := true"
      to_b11:      "!moving && lock == locked && ref != b11 / ref := b11, moving := true"
      to_b12:      "!moving && lock == locked && ref != b12 / ref := b12, moving := true"
      to_b13:      "!moving && lock == locked && ref != b13 / ref := b13, moving := true"
      to_b14:      "!moving && lock == locked && ref != b14 / ref := b14, moving := true"
      to_b15:      "!moving && lock == locked && ref != b15 / ref := b15, moving := true"
      to_b16:      "!moving && lock == locked && ref != b16 / ref := b16, moving := true"
      lock:        "!lock / lock := true"
      unlock:      "lock / lock := false"
    effects:
      arrive: "moving / act := ref, moving := false"
      attach_gripper:
        do: "lock && !locked && tool == none && act == gstand && !moving && st1_gripper.docked / locked := true, tool := gripper, st1_gripper.docked := false"
        timeout: 3s
      attach_nutrunner_a:
        do: "lock && !locked && tool == none && act == stand_a && !moving && st1_nutrunner.at == stand_a / locked := true, tool := nutrunner, st1_nutrunner.at := robot"
        timeout: 3s
      attach_nutrunner_b:
        do: "lock && !locked && tool == none && act == stand_b && !moving && st1_nutrunner.at == stand_b / locked := true, tool := nutrunner, st1_nutrunner.at := robot"
        timeout: 3s
      detach_gripper:
        do: "!lock && locked && tool == gripper && act == gstand && !moving / locked := false, tool := none, st1_gripper.docked := true"
        timeout: 3s
      detach_nutrunner_a:
        do: "!lock && locked && tool == nutrunner && act == stand_a && !moving / locked := false, tool := none, st1_nutrunner.at := stand_a"
        timeout: 3s
      detach_nutrunner_b:
        do: "!lock && locked && tool == nutrunner && act == stand_b && !moving / locked := false, tool := none, st1_nutrunner.at := stand_b"
        timeout: 3s
    maintenance:
      jog_home: {do: "true / ref := home, act := home, moving := false", doc: "an operator jogs the robot home"}
      hang_up_gripper: {do: "true / lock := false, locked := false, tool := none, st1_gripper.docked := true, st1_gripper.close := false, st1_gripper.holding := false", doc: "take the gripper off the robot and hang it on its stand"}
    specs:
      gripper_left_on_its_stand: {invariant: "!(!lock && locked && tool == gripper && act != gstand)", doc: "the tool changer lets go of the gripper only on its stand"}
      nutrunner_left_on_a_stand: {invariant: "!(!lock && locked && tool == nutrunner && act != stand_a && act != stand_b)", doc: "... and of the nutrunner only on one of its stands"}
      still_while_coupling: {invariant: "!(moving && lock != locked)", doc: "no motion while the tool changer locks or unlocks"}
      lock_only_at_a_stand: "!(lock && !locked && act != gstand && act != stand_a && act != stand_b)"
      no_gripper_to_stand_a: {invariant: "!(ref == stand_a && tool == gripper)", doc: "the gripper would hit the nutrunner on its stand"}
      no_gripper_to_stand_b: "!(ref == stand_b && tool == gripper)"
      no_nutrunner_to_gstand: {invariant: "!(ref == gstand && tool == nutrunner)", doc: "the nutrunner would hit the gripper on its stand"}
      rack_with_gripper: {invariant: "!(ref == rack && tool != gripper)", doc: "only the gripper reaches into the kit rack"}
      engine_clamped: {invariant: "!((act == engine || ref == engine) && !st1_clamp.closed)", doc: "over the engine only while the AGV is clamped"}
      b1_pose: {invariant: "!(ref == b1 && tool != nutrunner)", doc: "bolt poses only with the nutrunner (another tool would hit the frame)"}
      b1_clamped: {invariant: "!((act == b1 || ref == b1) && !st1_clamp.closed)", doc: "at a bolt only while the AGV is clamped"}
      b1_after_placing: {invariant: "!(ref == b1 && moving && !frame_bolts.bolts_in)", doc: "to a bolt only once the bolts are in"}
      b1_skip_tight: {invariant: "!(ref == b1 && moving && frame_bolts.b1 != loose)", doc: "not to a bolt that is already tight"}
      b2_pose: "!(ref == b2 && tool != nutrunner)"
      b2_clamped: "!((act == b2 || ref == b2) && !st1_clamp.closed)"
      b2_after_placing: "!(ref == b2 && moving && !frame_bolts.bolts_in)"
      b2_skip_tight: "!(ref == b2 && moving && frame_bolts.b2 != loose)"
      b3_pose: "!(ref == b3 && tool != nutrunner)"
      b3_clamped: "!((act == b3 || ref == b3) && !st1_clamp.closed)"
      b3_after_placing: "!(ref == b3 && moving && !frame_bolts.bolts_in)"
      b3_skip_tight: "!(ref == b3 && moving && frame_bolts.b3 != loose)"
      b4_pose: "!(ref == b4 && tool != nutrunner)"
      b4_clamped: "!((act == b4 || ref == b4) && !st1_clamp.closed)"
      b4_after_placing: "!(ref == b4 && moving && !frame_bolts.bolts_in)"
      b4_skip_tight: "!(ref == b4 && moving && frame_bolts.b4 != loose)"
      b5_pose: "!(ref == b5 && tool != nutrunner)"
      b5_clamped: "!((act == b5 || ref == b5) && !st1_clamp.closed)"
      b5_after_placing: "!(ref == b5 && moving && !frame_bolts.bolts_in)"
      b5_skip_tight: "!(ref == b5 && moving && frame_bolts.b5 != loose)"
      b6_pose: "!(ref == b6 && tool != nutrunner)"
      b6_clamped: "!((act == b6 || ref == b6) && !st1_clamp.closed)"
      b6_after_placing: "!(ref == b6 && moving && !frame_bolts.bolts_in)"
      b6_skip_tight: "!(ref == b6 && moving && frame_bolts.b6 != loose)"
      b7_pose: "!(ref == b7 && tool != nutrunner)"
      b7_clamped: "!((act == b7 || ref == b7) && !st1_clamp.closed)"
      b7_after_placing: "!(ref == b7 && moving && !frame_bolts.bolts_in)"
      b7_skip_tight: "!(ref == b7 && moving && frame_bolts.b7 != loose)"
      b8_pose: "!(ref == b8 && tool != nutrunner)"
      b8_clamped: "!((act == b8 || ref == b8) && !st1_clamp.closed)"
      b8_after_placing: "!(ref == b8 && moving && !frame_bolts.bolts_in)"
      b8_skip_tight: "!(ref == b8 && moving && frame_bolts.b8 != loose)"
      b9_pose: "!(ref == b9 && tool != nutrunner)"
      b9_clamped: "!((act == b9 || ref == b9) && !st1_clamp.closed)"
      b9_after_placing: "!(ref == b9 && moving && !frame_bolts.bolts_in)"
      b9_skip_tight: "!(ref == b9 && moving && frame_bolts.b9 != loose)"
      b10_pose: "!(ref == b10 && tool != nutrunner)"
      b10_clamped: "!((act == b10 || ref == b10) && !st1_clamp.closed)"
      b10_after_placing: "!(ref == b10 && moving && !frame_bolts.bolts_in)"
      b10_skip_tight: "!(ref == b10 && moving && frame_bolts.b10 != loose)"
      b11_pose: "!(ref == b11 && tool != nutrunner)"
      b11_clamped: "!((act == b11 || ref == b11) && !st1_clamp.closed)"
      b11_after_placing: "!(ref == b11 && moving && !frame_bolts.bolts_in)"
      b11_skip_tight: "!(ref == b11 && moving && frame_bolts.b11 != loose)"
      b12_pose: "!(ref == b12 && tool != nutrunner)"
      b12_clamped: "!((act == b12 || ref == b12) && !st1_clamp.closed)"
      b12_after_placing: "!(ref == b12 && moving && !frame_bolts.bolts_in)"
      b12_skip_tight: "!(ref == b12 && moving && frame_bolts.b12 != loose)"
      b13_pose: "!(ref == b13 && tool != nutrunner)"
      b13_clamped: "!((act == b13 || ref == b13) && !st1_clamp.closed)"
      b13_after_placing: "!(ref == b13 && moving && !frame_bolts.bolts_in)"
      b13_skip_tight: "!(ref == b13 && moving && frame_bolts.b13 != loose)"
      b14_pose: "!(ref == b14 && tool != nutrunner)"
      b14_clamped: "!((act == b14 || ref == b14) && !st1_clamp.closed)"
      b14_after_placing: "!(ref == b14 && moving && !frame_bolts.bolts_in)"
      b14_skip_tight: "!(ref == b14 && moving && frame_bolts.b14 != loose)"
      b15_pose: "!(ref == b15 && tool != nutrunner)"
      b15_clamped: "!((act == b15 || ref == b15) && !st1_clamp.closed)"
      b15_after_placing: "!(ref == b15 && moving && !frame_bolts.bolts_in)"
      b15_skip_tight: "!(ref == b15 && moving && frame_bolts.b15 != loose)"
      b16_pose: "!(ref == b16 && tool != nutrunner)"
      b16_clamped: "!((act == b16 || ref == b16) && !st1_clamp.closed)"
      b16_after_placing: "!(ref == b16 && moving && !frame_bolts.bolts_in)"
      b16_skip_tight: "!(ref == b16 && moving && frame_bolts.b16 != loose)"

  st1_gripper:
    goal:     {close: bool = false}
    measured: {holding: bool = false, docked: bool = true}
    controlled:
      grip: "!close / close := true"
      open: "close / close := false"
    effects:
      grasp: {do: "close && !holding && st1_robot.tool == gripper && st1_robot.act == rack && !st1_robot.moving && frame.at == rack / holding := true", timeout: 1s}
      set_down: {do: "!close && holding && frame.at == carried / holding := false, frame.at := engine", timeout: 1s}
      let_go_rack: {do: "!close && holding && frame.at == rack / holding := false", timeout: 1s}
    maintenance:
      free_part: {do: "true / close := false, holding := false", doc: "open the jaws by hand (air valve)"}
    specs:
      powered_on_the_robot: {invariant: "!(close && docked)", doc: "a gripper on its stand has no air: never command it"}
      docked_open: {invariant: "!(!st1_robot.lock && st1_robot.locked && st1_robot.tool == gripper && close)", doc: "the gripper goes back on its stand open"}
      approach_rack_open: {invariant: "!(st1_robot.ref == rack && st1_robot.moving && close && !holding)", doc: "closed jaws would hit the frame"}

  frame:
    doc: "the ladder frame, lifted onto the engine at station 1"
    measured: {at: "{rack, carried, engine} = rack"}
    effects:
      lift_off: {do: "at == rack && st1_gripper.holding && st1_robot.moving / at := carried", timeout: 2s, doc: "the frame leaves the rack with the robot"}
    maintenance:
      restack: {do: "true / at := rack", doc: "put the frame back on the rack by hand"}

  st1_nutrunner:
    goal:     {run: bool = false}
    measured: {running: bool = false, at: "{stand_a, stand_b, robot} = stand_a"}
    controller_lost: {run: false}
    controlled:
      start: "!run / run := true"
      stop:  "run / run := false"
    effects:
      spin_up:   {do: "run && !running / running := true", timeout: 1s}
      spin_down: {do: "!run && running / running := false", timeout: 1s}
      tighten_b1: {do: "running && st1_robot.act == b1 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b1 == loose / frame_bolts.b1 := robot", timeout: 5s}
      tighten_b2: {do: "running && st1_robot.act == b2 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b2 == loose / frame_bolts.b2 := robot", timeout: 5s}
      tighten_b3: {do: "running && st1_robot.act == b3 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b3 == loose / frame_bolts.b3 := robot", timeout: 5s}
      tighten_b4: {do: "running && st1_robot.act == b4 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b4 == loose / frame_bolts.b4 := robot", timeout: 5s}
      tighten_b5: {do: "running && st1_robot.act == b5 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b5 == loose / frame_bolts.b5 := robot", timeout: 5s}
      tighten_b6: {do: "running && st1_robot.act == b6 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b6 == loose / frame_bolts.b6 := robot", timeout: 5s}
      tighten_b7: {do: "running && st1_robot.act == b7 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b7 == loose / frame_bolts.b7 := robot", timeout: 5s}
      tighten_b8: {do: "running && st1_robot.act == b8 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b8 == loose / frame_bolts.b8 := robot", timeout: 5s}
      tighten_b9: {do: "running && st1_robot.act == b9 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b9 == loose / frame_bolts.b9 := robot", timeout: 5s}
      tighten_b10: {do: "running && st1_robot.act == b10 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b10 == loose / frame_bolts.b10 := robot", timeout: 5s}
      tighten_b11: {do: "running && st1_robot.act == b11 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b11 == loose / frame_bolts.b11 := robot", timeout: 5s}
      tighten_b12: {do: "running && st1_robot.act == b12 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b12 == loose / frame_bolts.b12 := robot", timeout: 5s}
      tighten_b13: {do: "running && st1_robot.act == b13 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b13 == loose / frame_bolts.b13 := robot", timeout: 5s}
      tighten_b14: {do: "running && st1_robot.act == b14 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b14 == loose / frame_bolts.b14 := robot", timeout: 5s}
      tighten_b15: {do: "running && st1_robot.act == b15 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b15 == loose / frame_bolts.b15 := robot", timeout: 5s}
      tighten_b16: {do: "running && st1_robot.act == b16 && !st1_robot.moving && at == robot && frame_bolts.bolts_in && frame_bolts.b16 == loose / frame_bolts.b16 := robot", timeout: 5s}
    maintenance:
      put_back: {do: "true / at := stand_a, run := false, running := false", doc: "put the nutrunner back on stand A by hand"}
      to_stand_b_by_hand: {do: "at == stand_a / at := stand_b", doc: "an operator puts the nutrunner on stand B (after using it by hand)"}
      release_tool: {do: "true / st1_robot.lock := false, st1_robot.locked := false, st1_robot.tool := none, at := stand_a", doc: "take the nutrunner off the robot and put it on stand A"}
    specs:
      runs_on_the_robot: {invariant: "!(run && at != robot)", doc: "never switched on while on a stand"}
      runs_at_a_bolt: "!(run && st1_robot.act != b1 && st1_robot.act != b2 && st1_robot.act != b3 && st1_robot.act != b4 && st1_robot.act != b5 && st1_robot.act != b6 && st1_robot.act != b7 && st1_robot.act != b8 && st1_robot.act != b9 && st1_robot.act != b10 && st1_robot.act != b11 && st1_robot.act != b12 && st1_robot.act != b13 && st1_robot.act != b14 && st1_robot.act != b15 && st1_robot.act != b16)"
      still_robot: {invariant: "!((run || running) && st1_robot.moving)", doc: "the spindle turns only while the robot stands still"}
      not_released_running: "!(!st1_robot.lock && st1_robot.locked && st1_robot.tool == nutrunner && (run || running))"
      b1_once: {invariant: "!(run && !running && st1_robot.act == b1 && frame_bolts.b1 != loose)", doc: "never started on a tight bolt (it would be torqued twice)"}
      b2_once: "!(run && !running && st1_robot.act == b2 && frame_bolts.b2 != loose)"
      b3_once: "!(run && !running && st1_robot.act == b3 && frame_bolts.b3 != loose)"
      b4_once: "!(run && !running && st1_robot.act == b4 && frame_bolts.b4 != loose)"
      b5_once: "!(run && !running && st1_robot.act == b5 && frame_bolts.b5 != loose)"
      b6_once: "!(run && !running && st1_robot.act == b6 && frame_bolts.b6 != loose)"
      b7_once: "!(run && !running && st1_robot.act == b7 && frame_bolts.b7 != loose)"
      b8_once: "!(run && !running && st1_robot.act == b8 && frame_bolts.b8 != loose)"
      b9_once: "!(run && !running && st1_robot.act == b9 && frame_bolts.b9 != loose)"
      b10_once: "!(run && !running && st1_robot.act == b10 && frame_bolts.b10 != loose)"
      b11_once: "!(run && !running && st1_robot.act == b11 && frame_bolts.b11 != loose)"
      b12_once: "!(run && !running && st1_robot.act == b12 && frame_bolts.b12 != loose)"
      b13_once: "!(run && !running && st1_robot.act == b13 && frame_bolts.b13 != loose)"
      b14_once: "!(run && !running && st1_robot.act == b14 && frame_bolts.b14 != loose)"
      b15_once: "!(run && !running && st1_robot.act == b15 && frame_bolts.b15 != loose)"
      b16_once: "!(run && !running && st1_robot.act == b16 && frame_bolts.b16 != loose)"

  st1_camera:
    goal:     {trigger: bool = false}
    measured: {found: "{none, stand_a, stand_b} = none"}
    controller_lost: {trigger: false}
    controlled:
      snap: "!trigger / trigger := true"
      done: "trigger / trigger := false"
    effects:
      see_a: {do: "trigger && found != stand_a && st1_nutrunner.at == stand_a / found := stand_a", timeout: 2s}
      see_b: {do: "trigger && found != stand_b && st1_nutrunner.at == stand_b / found := stand_b", timeout: 2s}
      lose:  {do: "trigger && found != none && st1_nutrunner.at == robot / found := none", timeout: 2s}
      clear: {do: "!trigger && found != none / found := none", timeout: 1s}
    maintenance:
      recalibrate: {do: "true / trigger := false, found := none", doc: "restart the camera"}
    specs:
      robot_still: {invariant: "!(trigger && st1_robot.moving)", doc: "a moving robot blurs the image"}
      view_clear: {invariant: "!(trigger && frame.at == carried)", doc: "the lifted frame hides the stands"}

  frame_bolts:
    doc: "the bolts of the ladder frame, as station 1's torque controller and sensors report them"
    measured:   # each bolt: loose, or tightened by the robot or by hand
      bolts_in: bool = false
      b1: "{robot, hand, loose} = loose"
      b2: "{robot, hand, loose} = loose"
      b3: "{robot, hand, loose} = loose"
      b4: "{robot, hand, loose} = loose"
      b5: "{robot, hand, loose} = loose"
      b6: "{robot, hand, loose} = loose"
      b7: "{robot, hand, loose} = loose"
      b8: "{robot, hand, loose} = loose"
      b9: "{robot, hand, loose} = loose"
      b10: "{robot, hand, loose} = loose"
      b11: "{robot, hand, loose} = loose"
      b12: "{robot, hand, loose} = loose"
      b13: "{robot, hand, loose} = loose"
      b14: "{robot, hand, loose} = loose"
      b15: "{robot, hand, loose} = loose"
      b16: "{robot, hand, loose} = loose"


  # ---- station 2: the oil sump, 24 bolts --------------------------------------------------------
  st2_clamp:
    doc: "the dock clamp holding the AGV at station 2"
    goal:     {close: bool = false}
    measured: {closed: bool = false}
    controlled:
      clamp:   "!close / close := true"
      unclamp: "close / close := false"
    effects:
      closes: {do: "close && !closed && agv.at == st2 && !agv.drive / closed := true", timeout: 2s}
      opens:  {do: "!close && closed / closed := false", timeout: 2s}
    maintenance:
      open_by_hand: {do: "true / close := false, closed := false", doc: "open the clamp with its hand valve"}
    specs:
      on_a_docked_agv: {invariant: "!(close && (agv.at != st2 || agv.drive))", doc: "the clamp closes only on a standing AGV"}

  st2_robot:
    goal:
      ref:  "{home, gstand, stand_a, stand_b, rack, engine, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12, b13, b14, b15, b16, b17, b18, b19, b20, b21, b22, b23, b24} = home"
      lock: bool = false
    measured:
      act:    "{home, gstand, stand_a, stand_b, rack, engine, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12, b13, b14, b15, b16, b17, b18, b19, b20, b21, b22, b23, b24} = home"
      locked: bool = false
      tool:   "{none, gripper, nutrunner} = none"
    estimated:
      moving: {domain: bool, initial: false, doc: "a motion was commanded and has not arrived yet"}
    controlled:
      to_home:     "!moving && lock == locked && ref != home / ref := home, moving := true"
      to_gstand:   "!moving && lock == locked && ref != gstand / ref := gstand, moving := true"
      to_stand_a:  "!moving && lock == locked && ref != stand_a / ref := stand_a, moving := true"
      to_stand_b:  "!moving && lock == locked && ref != stand_b / ref := stand_b, moving := true"
      to_rack:     "!moving && lock == locked && ref != rack / ref := rack, moving := true"
      to_engine:   "!moving && lock == locked && ref != engine / ref := engine, moving := true"
      to_b1:       "!moving && lock == locked && ref != b1 / ref := b1, moving := true"
      to_b2:       "!moving && lock == locked && ref != b2 / ref := b2, moving := true"
      to_b3:       "!moving && lock == locked && ref != b3 / ref := b3, moving := true"
      to_b4:       "!moving && lock == locked && ref != b4 / ref := b4, moving := true"
      to_b5:       "!moving && lock == locked && ref != b5 / ref := b5, moving := true"
      to_b6:       "!moving && lock == locked && ref != b6 / ref := b6, moving := true"
      to_b7:       "!moving && lock == locked && ref != b7 / ref := b7, moving := true"
      to_b8:       "!moving && lock == locked && ref != b8 / ref := b8, moving := true"
      to_b9:       "!moving && lock == locked && ref != b9 / ref := b9, moving := true"
      to_b10:      "!moving && lock == locked && ref != b10 / ref := b10, moving := true"
      to_b11:      "!moving && lock == locked && ref != b11 / ref := b11, moving := true"
      to_b12:      "!moving && lock == locked && ref != b12 / ref := b12, moving := true"
      to_b13:      "!moving && lock == locked && ref != b13 / ref := b13, moving := true"
      to_b14:      "!moving && lock == locked && ref != b14 / ref := b14, moving := true"
      to_b15:      "!moving && lock == locked && ref != b15 / ref := b15, moving := true"
      to_b16:      "!moving && lock == locked && ref != b16 / ref := b16, moving := true"
      to_b17:      "!moving && lock == locked && ref != b17 / ref := b17, moving := true"
      to_b18:      "!moving && lock == locked && ref != b18 / ref := b18, moving := true"
      to_b19:      "!moving && lock == locked && ref != b19 / ref := b19, moving := true"
      to_b20:      "!moving && lock == locked && ref != b20 / ref := b20, moving := true"
      to_b21:      "!moving && lock == locked && ref != b21 / ref := b21, moving := true"
      to_b22:      "!moving && lock == locked && ref != b22 / ref := b22, moving := true"
      to_b23:      "!moving && lock == locked && ref != b23 / ref := b23, moving := true"
      to_b24:      "!moving && lock == locked && ref != b24 / ref := b24, moving := true"
      lock:        "!lock / lock := true"
      unlock:      "lock / lock := false"
    effects:
      arrive: "moving / act := ref, moving := false"
      attach_gripper:
        do: "lock && !locked && tool == none && act == gstand && !moving && st2_gripper.docked / locked := true, tool := gripper, st2_gripper.docked := false"
        timeout: 3s
      attach_nutrunner_a:
        do: "lock && !locked && tool == none && act == stand_a && !moving && st2_nutrunner.at == stand_a / locked := true, tool := nutrunner, st2_nutrunner.at := robot"
        timeout: 3s
      attach_nutrunner_b:
        do: "lock && !locked && tool == none && act == stand_b && !moving && st2_nutrunner.at == stand_b / locked := true, tool := nutrunner, st2_nutrunner.at := robot"
        timeout: 3s
      detach_gripper:
        do: "!lock && locked && tool == gripper && act == gstand && !moving / locked := false, tool := none, st2_gripper.docked := true"
        timeout: 3s
      detach_nutrunner_a:
        do: "!lock && locked && tool == nutrunner && act == stand_a && !moving / locked := false, tool := none, st2_nutrunner.at := stand_a"
        timeout: 3s
      detach_nutrunner_b:
        do: "!lock && locked && tool == nutrunner && act == stand_b && !moving / locked := false, tool := none, st2_nutrunner.at := stand_b"
        timeout: 3s
    maintenance:
      jog_home: {do: "true / ref := home, act := home, moving := false", doc: "an operator jogs the robot home"}
      hang_up_gripper: {do: "true / lock := false, locked := false, tool := none, st2_gripper.docked := true, st2_gripper.close := false, st2_gripper.holding := false", doc: "take the gripper off the robot and hang it on its stand"}
    specs:
      gripper_left_on_its_stand: {invariant: "!(!lock && locked && tool == gripper && act != gstand)", doc: "the tool changer lets go of the gripper only on its stand"}
      nutrunner_left_on_a_stand: {invariant: "!(!lock && locked && tool == nutrunner && act != stand_a && act != stand_b)", doc: "... and of the nutrunner only on one of its stands"}
      still_while_coupling: {invariant: "!(moving && lock != locked)", doc: "no motion while the tool changer locks or unlocks"}
      lock_only_at_a_stand: "!(lock && !locked && act != gstand && act != stand_a && act != stand_b)"
      no_gripper_to_stand_a: {invariant: "!(ref == stand_a && tool == gripper)", doc: "the gripper would hit the nutrunner on its stand"}
      no_gripper_to_stand_b: "!(ref == stand_b && tool == gripper)"
      no_nutrunner_to_gstand: {invariant: "!(ref == gstand && tool == nutrunner)", doc: "the nutrunner would hit the gripper on its stand"}
      rack_with_gripper: {invariant: "!(ref == rack && tool != gripper)", doc: "only the gripper reaches into the kit rack"}
      engine_clamped: {invariant: "!((act == engine || ref == engine) && !st2_clamp.closed)", doc: "over the engine only while the AGV is clamped"}
      b1_pose: {invariant: "!(ref == b1 && tool != nutrunner)", doc: "bolt poses only with the nutrunner (another tool would hit the sump)"}
      b1_clamped: {invariant: "!((act == b1 || ref == b1) && !st2_clamp.closed)", doc: "at a bolt only while the AGV is clamped"}
      b1_after_placing: {invariant: "!(ref == b1 && moving && !sump_bolts.bolts_in)", doc: "to a bolt only once the bolts are in"}
      b1_skip_tight: {invariant: "!(ref == b1 && moving && sump_bolts.b1 != loose)", doc: "not to a bolt that is already tight"}
      b2_pose: "!(ref == b2 && tool != nutrunner)"
      b2_clamped: "!((act == b2 || ref == b2) && !st2_clamp.closed)"
      b2_after_placing: "!(ref == b2 && moving && !sump_bolts.bolts_in)"
      b2_skip_tight: "!(ref == b2 && moving && sump_bolts.b2 != loose)"
      b3_pose: "!(ref == b3 && tool != nutrunner)"
      b3_clamped: "!((act == b3 || ref == b3) && !st2_clamp.closed)"
      b3_after_placing: "!(ref == b3 && moving && !sump_bolts.bolts_in)"
      b3_skip_tight: "!(ref == b3 && moving && sump_bolts.b3 != loose)"
      b4_pose: "!(ref == b4 && tool != nutrunner)"
      b4_clamped: "!((act == b4 || ref == b4) && !st2_clamp.closed)"
      b4_after_placing: "!(ref == b4 && moving && !sump_bolts.bolts_in)"
      b4_skip_tight: "!(ref == b4 && moving && sump_bolts.b4 != loose)"
      b5_pose: "!(ref == b5 && tool != nutrunner)"
      b5_clamped: "!((act == b5 || ref == b5) && !st2_clamp.closed)"
      b5_after_placing: "!(ref == b5 && moving && !sump_bolts.bolts_in)"
      b5_skip_tight: "!(ref == b5 && moving && sump_bolts.b5 != loose)"
      b6_pose: "!(ref == b6 && tool != nutrunner)"
      b6_clamped: "!((act == b6 || ref == b6) && !st2_clamp.closed)"
      b6_after_placing: "!(ref == b6 && moving && !sump_bolts.bolts_in)"
      b6_skip_tight: "!(ref == b6 && moving && sump_bolts.b6 != loose)"
      b7_pose: "!(ref == b7 && tool != nutrunner)"
      b7_clamped: "!((act == b7 || ref == b7) && !st2_clamp.closed)"
      b7_after_placing: "!(ref == b7 && moving && !sump_bolts.bolts_in)"
      b7_skip_tight: "!(ref == b7 && moving && sump_bolts.b7 != loose)"
      b8_pose: "!(ref == b8 && tool != nutrunner)"
      b8_clamped: "!((act == b8 || ref == b8) && !st2_clamp.closed)"
      b8_after_placing: "!(ref == b8 && moving && !sump_bolts.bolts_in)"
      b8_skip_tight: "!(ref == b8 && moving && sump_bolts.b8 != loose)"
      b9_pose: "!(ref == b9 && tool != nutrunner)"
      b9_clamped: "!((act == b9 || ref == b9) && !st2_clamp.closed)"
      b9_after_placing: "!(ref == b9 && moving && !sump_bolts.bolts_in)"
      b9_skip_tight: "!(ref == b9 && moving && sump_bolts.b9 != loose)"
      b10_pose: "!(ref == b10 && tool != nutrunner)"
      b10_clamped: "!((act == b10 || ref == b10) && !st2_clamp.closed)"
      b10_after_placing: "!(ref == b10 && moving && !sump_bolts.bolts_in)"
      b10_skip_tight: "!(ref == b10 && moving && sump_bolts.b10 != loose)"
      b11_pose: "!(ref == b11 && tool != nutrunner)"
      b11_clamped: "!((act == b11 || ref == b11) && !st2_clamp.closed)"
      b11_after_placing: "!(ref == b11 && moving && !sump_bolts.bolts_in)"
      b11_skip_tight: "!(ref == b11 && moving && sump_bolts.b11 != loose)"
      b12_pose: "!(ref == b12 && tool != nutrunner)"
      b12_clamped: "!((act == b12 || ref == b12) && !st2_clamp.closed)"
      b12_after_placing: "!(ref == b12 && moving && !sump_bolts.bolts_in)"
      b12_skip_tight: "!(ref == b12 && moving && sump_bolts.b12 != loose)"
      b13_pose: "!(ref == b13 && tool != nutrunner)"
      b13_clamped: "!((act == b13 || ref == b13) && !st2_clamp.closed)"
      b13_after_placing: "!(ref == b13 && moving && !sump_bolts.bolts_in)"
      b13_skip_tight: "!(ref == b13 && moving && sump_bolts.b13 != loose)"
      b14_pose: "!(ref == b14 && tool != nutrunner)"
      b14_clamped: "!((act == b14 || ref == b14) && !st2_clamp.closed)"
      b14_after_placing: "!(ref == b14 && moving && !sump_bolts.bolts_in)"
      b14_skip_tight: "!(ref == b14 && moving && sump_bolts.b14 != loose)"
      b15_pose: "!(ref == b15 && tool != nutrunner)"
      b15_clamped: "!((act == b15 || ref == b15) && !st2_clamp.closed)"
      b15_after_placing: "!(ref == b15 && moving && !sump_bolts.bolts_in)"
      b15_skip_tight: "!(ref == b15 && moving && sump_bolts.b15 != loose)"
      b16_pose: "!(ref == b16 && tool != nutrunner)"
      b16_clamped: "!((act == b16 || ref == b16) && !st2_clamp.closed)"
      b16_after_placing: "!(ref == b16 && moving && !sump_bolts.bolts_in)"
      b16_skip_tight: "!(ref == b16 && moving && sump_bolts.b16 != loose)"
      b17_pose: "!(ref == b17 && tool != nutrunner)"
      b17_clamped: "!((act == b17 || ref == b17) && !st2_clamp.closed)"
      b17_after_placing: "!(ref == b17 && moving && !sump_bolts.bolts_in)"
      b17_skip_tight: "!(ref == b17 && moving && sump_bolts.b17 != loose)"
      b18_pose: "!(ref == b18 && tool != nutrunner)"
      b18_clamped: "!((act == b18 || ref == b18) && !st2_clamp.closed)"
      b18_after_placing: "!(ref == b18 && moving && !sump_bolts.bolts_in)"
      b18_skip_tight: "!(ref == b18 && moving && sump_bolts.b18 != loose)"
      b19_pose: "!(ref == b19 && tool != nutrunner)"
      b19_clamped: "!((act == b19 || ref == b19) && !st2_clamp.closed)"
      b19_after_placing: "!(ref == b19 && moving && !sump_bolts.bolts_in)"
      b19_skip_tight: "!(ref == b19 && moving && sump_bolts.b19 != loose)"
      b20_pose: "!(ref == b20 && tool != nutrunner)"
      b20_clamped: "!((act == b20 || ref == b20) && !st2_clamp.closed)"
      b20_after_placing: "!(ref == b20 && moving && !sump_bolts.bolts_in)"
      b20_skip_tight: "!(ref == b20 && moving && sump_bolts.b20 != loose)"
      b21_pose: "!(ref == b21 && tool != nutrunner)"
      b21_clamped: "!((act == b21 || ref == b21) && !st2_clamp.closed)"
      b21_after_placing: "!(ref == b21 && moving && !sump_bolts.bolts_in)"
      b21_skip_tight: "!(ref == b21 && moving && sump_bolts.b21 != loose)"
      b22_pose: "!(ref == b22 && tool != nutrunner)"
      b22_clamped: "!((act == b22 || ref == b22) && !st2_clamp.closed)"
      b22_after_placing: "!(ref == b22 && moving && !sump_bolts.bolts_in)"
      b22_skip_tight: "!(ref == b22 && moving && sump_bolts.b22 != loose)"
      b23_pose: "!(ref == b23 && tool != nutrunner)"
      b23_clamped: "!((act == b23 || ref == b23) && !st2_clamp.closed)"
      b23_after_placing: "!(ref == b23 && moving && !sump_bolts.bolts_in)"
      b23_skip_tight: "!(ref == b23 && moving && sump_bolts.b23 != loose)"
      b24_pose: "!(ref == b24 && tool != nutrunner)"
      b24_clamped: "!((act == b24 || ref == b24) && !st2_clamp.closed)"
      b24_after_placing: "!(ref == b24 && moving && !sump_bolts.bolts_in)"
      b24_skip_tight: "!(ref == b24 && moving && sump_bolts.b24 != loose)"

  st2_gripper:
    goal:     {close: bool = false}
    measured: {holding: bool = false, docked: bool = true}
    controlled:
      grip: "!close / close := true"
      open: "close / close := false"
    effects:
      grasp: {do: "close && !holding && st2_robot.tool == gripper && st2_robot.act == rack && !st2_robot.moving && sump.at == rack / holding := true", timeout: 1s}
      set_down: {do: "!close && holding && sump.at == carried / holding := false, sump.at := engine", timeout: 1s}
      let_go_rack: {do: "!close && holding && sump.at == rack / holding := false", timeout: 1s}
    maintenance:
      free_part: {do: "true / close := false, holding := false", doc: "open the jaws by hand (air valve)"}
    specs:
      powered_on_the_robot: {invariant: "!(close && docked)", doc: "a gripper on its stand has no air: never command it"}
      docked_open: {invariant: "!(!st2_robot.lock && st2_robot.locked && st2_robot.tool == gripper && close)", doc: "the gripper goes back on its stand open"}
      approach_rack_open: {invariant: "!(st2_robot.ref == rack && st2_robot.moving && close && !holding)", doc: "closed jaws would hit the sump"}

  sump:
    doc: "the oil sump, lifted onto the engine at station 2"
    measured: {at: "{rack, carried, engine} = rack"}
    effects:
      lift_off: {do: "at == rack && st2_gripper.holding && st2_robot.moving / at := carried", timeout: 2s, doc: "the sump leaves the rack with the robot"}
    maintenance:
      restack: {do: "true / at := rack", doc: "put the sump back on the rack by hand"}

  st2_nutrunner:
    goal:     {run: bool = false}
    measured: {running: bool = false, at: "{stand_a, stand_b, robot} = stand_a"}
    controller_lost: {run: false}
    controlled:
      start: "!run / run := true"
      stop:  "run / run := false"
    effects:
      spin_up:   {do: "run && !running / running := true", timeout: 1s}
      spin_down: {do: "!run && running / running := false", timeout: 1s}
      tighten_b1: {do: "running && st2_robot.act == b1 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b1 == loose / sump_bolts.b1 := robot", timeout: 5s}
      tighten_b2: {do: "running && st2_robot.act == b2 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b2 == loose / sump_bolts.b2 := robot", timeout: 5s}
      tighten_b3: {do: "running && st2_robot.act == b3 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b3 == loose / sump_bolts.b3 := robot", timeout: 5s}
      tighten_b4: {do: "running && st2_robot.act == b4 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b4 == loose / sump_bolts.b4 := robot", timeout: 5s}
      tighten_b5: {do: "running && st2_robot.act == b5 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b5 == loose / sump_bolts.b5 := robot", timeout: 5s}
      tighten_b6: {do: "running && st2_robot.act == b6 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b6 == loose / sump_bolts.b6 := robot", timeout: 5s}
      tighten_b7: {do: "running && st2_robot.act == b7 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b7 == loose / sump_bolts.b7 := robot", timeout: 5s}
      tighten_b8: {do: "running && st2_robot.act == b8 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b8 == loose / sump_bolts.b8 := robot", timeout: 5s}
      tighten_b9: {do: "running && st2_robot.act == b9 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b9 == loose / sump_bolts.b9 := robot", timeout: 5s}
      tighten_b10: {do: "running && st2_robot.act == b10 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b10 == loose / sump_bolts.b10 := robot", timeout: 5s}
      tighten_b11: {do: "running && st2_robot.act == b11 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b11 == loose / sump_bolts.b11 := robot", timeout: 5s}
      tighten_b12: {do: "running && st2_robot.act == b12 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b12 == loose / sump_bolts.b12 := robot", timeout: 5s}
      tighten_b13: {do: "running && st2_robot.act == b13 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b13 == loose / sump_bolts.b13 := robot", timeout: 5s}
      tighten_b14: {do: "running && st2_robot.act == b14 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b14 == loose / sump_bolts.b14 := robot", timeout: 5s}
      tighten_b15: {do: "running && st2_robot.act == b15 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b15 == loose / sump_bolts.b15 := robot", timeout: 5s}
      tighten_b16: {do: "running && st2_robot.act == b16 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b16 == loose / sump_bolts.b16 := robot", timeout: 5s}
      tighten_b17: {do: "running && st2_robot.act == b17 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b17 == loose / sump_bolts.b17 := robot", timeout: 5s}
      tighten_b18: {do: "running && st2_robot.act == b18 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b18 == loose / sump_bolts.b18 := robot", timeout: 5s}
      tighten_b19: {do: "running && st2_robot.act == b19 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b19 == loose / sump_bolts.b19 := robot", timeout: 5s}
      tighten_b20: {do: "running && st2_robot.act == b20 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b20 == loose / sump_bolts.b20 := robot", timeout: 5s}
      tighten_b21: {do: "running && st2_robot.act == b21 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b21 == loose / sump_bolts.b21 := robot", timeout: 5s}
      tighten_b22: {do: "running && st2_robot.act == b22 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b22 == loose / sump_bolts.b22 := robot", timeout: 5s}
      tighten_b23: {do: "running && st2_robot.act == b23 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b23 == loose / sump_bolts.b23 := robot", timeout: 5s}
      tighten_b24: {do: "running && st2_robot.act == b24 && !st2_robot.moving && at == robot && sump_bolts.bolts_in && sump_bolts.b24 == loose / sump_bolts.b24 := robot", timeout: 5s}
    maintenance:
      put_back: {do: "true / at := stand_a, run := false, running := false", doc: "put the nutrunner back on stand A by hand"}
      to_stand_b_by_hand: {do: "at == stand_a / at := stand_b", doc: "an operator puts the nutrunner on stand B (after using it by hand)"}
      release_tool: {do: "true / st2_robot.lock := false, st2_robot.locked := false, st2_robot.tool := none, at := stand_a", doc: "take the nutrunner off the robot and put it on stand A"}
    specs:
      runs_on_the_robot: {invariant: "!(run && at != robot)", doc: "never switched on while on a stand"}
      runs_at_a_bolt: "!(run && st2_robot.act != b1 && st2_robot.act != b2 && st2_robot.act != b3 && st2_robot.act != b4 && st2_robot.act != b5 && st2_robot.act != b6 && st2_robot.act != b7 && st2_robot.act != b8 && st2_robot.act != b9 && st2_robot.act != b10 && st2_robot.act != b11 && st2_robot.act != b12 && st2_robot.act != b13 && st2_robot.act != b14 && st2_robot.act != b15 && st2_robot.act != b16 && st2_robot.act != b17 && st2_robot.act != b18 && st2_robot.act != b19 && st2_robot.act != b20 && st2_robot.act != b21 && st2_robot.act != b22 && st2_robot.act != b23 && st2_robot.act != b24)"
      still_robot: {invariant: "!((run || running) && st2_robot.moving)", doc: "the spindle turns only while the robot stands still"}
      not_released_running: "!(!st2_robot.lock && st2_robot.locked && st2_robot.tool == nutrunner && (run || running))"
      b1_once: {invariant: "!(run && !running && st2_robot.act == b1 && sump_bolts.b1 != loose)", doc: "never started on a tight bolt (it would be torqued twice)"}
      b2_once: "!(run && !running && st2_robot.act == b2 && sump_bolts.b2 != loose)"
      b3_once: "!(run && !running && st2_robot.act == b3 && sump_bolts.b3 != loose)"
      b4_once: "!(run && !running && st2_robot.act == b4 && sump_bolts.b4 != loose)"
      b5_once: "!(run && !running && st2_robot.act == b5 && sump_bolts.b5 != loose)"
      b6_once: "!(run && !running && st2_robot.act == b6 && sump_bolts.b6 != loose)"
      b7_once: "!(run && !running && st2_robot.act == b7 && sump_bolts.b7 != loose)"
      b8_once: "!(run && !running && st2_robot.act == b8 && sump_bolts.b8 != loose)"
      b9_once: "!(run && !running && st2_robot.act == b9 && sump_bolts.b9 != loose)"
      b10_once: "!(run && !running && st2_robot.act == b10 && sump_bolts.b10 != loose)"
      b11_once: "!(run && !running && st2_robot.act == b11 && sump_bolts.b11 != loose)"
      b12_once: "!(run && !running && st2_robot.act == b12 && sump_bolts.b12 != loose)"
      b13_once: "!(run && !running && st2_robot.act == b13 && sump_bolts.b13 != loose)"
      b14_once: "!(run && !running && st2_robot.act == b14 && sump_bolts.b14 != loose)"
      b15_once: "!(run && !running && st2_robot.act == b15 && sump_bolts.b15 != loose)"
      b16_once: "!(run && !running && st2_robot.act == b16 && sump_bolts.b16 != loose)"
      b17_once: "!(run && !running && st2_robot.act == b17 && sump_bolts.b17 != loose)"
      b18_once: "!(run && !running && st2_robot.act == b18 && sump_bolts.b18 != loose)"
      b19_once: "!(run && !running && st2_robot.act == b19 && sump_bolts.b19 != loose)"
      b20_once: "!(run && !running && st2_robot.act == b20 && sump_bolts.b20 != loose)"
      b21_once: "!(run && !running && st2_robot.act == b21 && sump_bolts.b21 != loose)"
      b22_once: "!(run && !running && st2_robot.act == b22 && sump_bolts.b22 != loose)"
      b23_once: "!(run && !running && st2_robot.act == b23 && sump_bolts.b23 != loose)"
      b24_once: "!(run && !running && st2_robot.act == b24 && sump_bolts.b24 != loose)"

  st2_camera:
    goal:     {trigger: bool = false}
    measured: {found: "{none, stand_a, stand_b} = none"}
    controller_lost: {trigger: false}
    controlled:
      snap: "!trigger / trigger := true"
      done: "trigger / trigger := false"
    effects:
      see_a: {do: "trigger && found != stand_a && st2_nutrunner.at == stand_a / found := stand_a", timeout: 2s}
      see_b: {do: "trigger && found != stand_b && st2_nutrunner.at == stand_b / found := stand_b", timeout: 2s}
      lose:  {do: "trigger && found != none && st2_nutrunner.at == robot / found := none", timeout: 2s}
      clear: {do: "!trigger && found != none / found := none", timeout: 1s}
    maintenance:
      recalibrate: {do: "true / trigger := false, found := none", doc: "restart the camera"}
    specs:
      robot_still: {invariant: "!(trigger && st2_robot.moving)", doc: "a moving robot blurs the image"}
      view_clear: {invariant: "!(trigger && sump.at == carried)", doc: "the lifted sump hides the stands"}

  sump_bolts:
    doc: "the bolts of the oil sump, as station 2's torque controller and sensors report them"
    measured:   # each bolt: loose, or tightened by the robot or by hand
      bolts_in: bool = false
      b1: "{robot, hand, loose} = loose"
      b2: "{robot, hand, loose} = loose"
      b3: "{robot, hand, loose} = loose"
      b4: "{robot, hand, loose} = loose"
      b5: "{robot, hand, loose} = loose"
      b6: "{robot, hand, loose} = loose"
      b7: "{robot, hand, loose} = loose"
      b8: "{robot, hand, loose} = loose"
      b9: "{robot, hand, loose} = loose"
      b10: "{robot, hand, loose} = loose"
      b11: "{robot, hand, loose} = loose"
      b12: "{robot, hand, loose} = loose"
      b13: "{robot, hand, loose} = loose"
      b14: "{robot, hand, loose} = loose"
      b15: "{robot, hand, loose} = loose"
      b16: "{robot, hand, loose} = loose"
      b17: "{robot, hand, loose} = loose"
      b18: "{robot, hand, loose} = loose"
      b19: "{robot, hand, loose} = loose"
      b20: "{robot, hand, loose} = loose"
      b21: "{robot, hand, loose} = loose"
      b22: "{robot, hand, loose} = loose"
      b23: "{robot, hand, loose} = loose"
      b24: "{robot, hand, loose} = loose"

  operator:
    operator: true
    doc: "the person serving both stations: instructions on the screens, acknowledgements on a watch"
    goal:     {task: "{none, st1_lift, st1_place_bolts, st1_bolts_left, st1_bolts_right, st2_lift, st2_place_bolts, st2_bolts_left, st2_bolts_right, st2_filters} = none"}
    measured: {at: "{away, st1_left, st1_right, st2_left, st2_right} = away", guiding: bool = false}
    controller_lost: {task: none}
    controlled:
      ask_st1_lift: "task == none / task := st1_lift"
      ask_st1_place_bolts: "task == none / task := st1_place_bolts"
      ask_st1_bolts_left: "task == none / task := st1_bolts_left"
      ask_st1_bolts_right: "task == none / task := st1_bolts_right"
      ask_st2_lift: "task == none / task := st2_lift"
      ask_st2_place_bolts: "task == none / task := st2_place_bolts"
      ask_st2_bolts_left: "task == none / task := st2_bolts_left"
      ask_st2_bolts_right: "task == none / task := st2_bolts_right"
      ask_st2_filters: "task == none / task := st2_filters"
      thank: "task != none / task := none"
    effects:
      go_st1_left: {do: "(task == st1_lift || task == st1_place_bolts || task == st1_bolts_left) && at != st1_left && !guiding / at := st1_left", timeout: 1min}
      go_st1_right: {do: "(task == st1_bolts_right) && at != st1_right && !guiding / at := st1_right", timeout: 1min}
      go_st2_left: {do: "(task == st2_lift || task == st2_place_bolts || task == st2_bolts_left) && at != st2_left && !guiding / at := st2_left", timeout: 1min}
      go_st2_right: {do: "(task == st2_bolts_right || task == st2_filters) && at != st2_right && !guiding / at := st2_right", timeout: 1min}
      go_away: {do: "task == none && at != away && !guiding / at := away", timeout: 1min}
      take_frame: {do: "task == st1_lift && at == st1_left && !guiding && frame.at != engine && st1_gripper.holding / guiding := true", timeout: 1min}
      take_sump: {do: "task == st2_lift && at == st2_left && !guiding && sump.at != engine && st2_gripper.holding / guiding := true", timeout: 1min}
      let_go: {do: "guiding && (task != st1_lift || frame.at == engine) && (task != st2_lift || sump.at == engine) / guiding := false", timeout: 30s}
      place_st1_bolts: {do: "task == st1_place_bolts && at == st1_left && frame.at == engine && !frame_bolts.bolts_in / frame_bolts.bolts_in := true", timeout: 3min, doc: "acknowledged on the watch"}
      place_st2_bolts: {do: "task == st2_place_bolts && at == st2_left && sump.at == engine && !sump_bolts.bolts_in / sump_bolts.bolts_in := true", timeout: 3min, doc: "acknowledged on the watch"}
      hand_st1_b2: {do: "task == st1_bolts_left && at == st1_left && frame_bolts.bolts_in && frame_bolts.b2 == loose / frame_bolts.b2 := hand", timeout: 1min}
      hand_st1_b3: {do: "task == st1_bolts_left && at == st1_left && frame_bolts.bolts_in && frame_bolts.b3 == loose / frame_bolts.b3 := hand", timeout: 1min}
      hand_st1_b4: {do: "task == st1_bolts_left && at == st1_left && frame_bolts.bolts_in && frame_bolts.b4 == loose / frame_bolts.b4 := hand", timeout: 1min}
      hand_st1_b5: {do: "task == st1_bolts_left && at == st1_left && frame_bolts.bolts_in && frame_bolts.b5 == loose / frame_bolts.b5 := hand", timeout: 1min}
      hand_st1_b6: {do: "task == st1_bolts_left && at == st1_left && frame_bolts.bolts_in && frame_bolts.b6 == loose / frame_bolts.b6 := hand", timeout: 1min}
      hand_st1_b7: {do: "task == st1_bolts_left && at == st1_left && frame_bolts.bolts_in && frame_bolts.b7 == loose / frame_bolts.b7 := hand", timeout: 1min}
      hand_st1_b10: {do: "task == st1_bolts_right && at == st1_right && frame_bolts.bolts_in && frame_bolts.b10 == loose / frame_bolts.b10 := hand", timeout: 1min}
      hand_st1_b11: {do: "task == st1_bolts_right && at == st1_right && frame_bolts.bolts_in && frame_bolts.b11 == loose / frame_bolts.b11 := hand", timeout: 1min}
      hand_st1_b12: {do: "task == st1_bolts_right && at == st1_right && frame_bolts.bolts_in && frame_bolts.b12 == loose / frame_bolts.b12 := hand", timeout: 1min}
      hand_st1_b13: {do: "task == st1_bolts_right && at == st1_right && frame_bolts.bolts_in && frame_bolts.b13 == loose / frame_bolts.b13 := hand", timeout: 1min}
      hand_st1_b14: {do: "task == st1_bolts_right && at == st1_right && frame_bolts.bolts_in && frame_bolts.b14 == loose / frame_bolts.b14 := hand", timeout: 1min}
      hand_st1_b15: {do: "task == st1_bolts_right && at == st1_right && frame_bolts.bolts_in && frame_bolts.b15 == loose / frame_bolts.b15 := hand", timeout: 1min}
      hand_st2_b2: {do: "task == st2_bolts_left && at == st2_left && sump_bolts.bolts_in && sump_bolts.b2 == loose / sump_bolts.b2 := hand", timeout: 1min}
      hand_st2_b3: {do: "task == st2_bolts_left && at == st2_left && sump_bolts.bolts_in && sump_bolts.b3 == loose / sump_bolts.b3 := hand", timeout: 1min}
      hand_st2_b4: {do: "task == st2_bolts_left && at == st2_left && sump_bolts.bolts_in && sump_bolts.b4 == loose / sump_bolts.b4 := hand", timeout: 1min}
      hand_st2_b5: {do: "task == st2_bolts_left && at == st2_left && sump_bolts.bolts_in && sump_bolts.b5 == loose / sump_bolts.b5 := hand", timeout: 1min}
      hand_st2_b6: {do: "task == st2_bolts_left && at == st2_left && sump_bolts.bolts_in && sump_bolts.b6 == loose / sump_bolts.b6 := hand", timeout: 1min}
      hand_st2_b7: {do: "task == st2_bolts_left && at == st2_left && sump_bolts.bolts_in && sump_bolts.b7 == loose / sump_bolts.b7 := hand", timeout: 1min}
      hand_st2_b8: {do: "task == st2_bolts_left && at == st2_left && sump_bolts.bolts_in && sump_bolts.b8 == loose / sump_bolts.b8 := hand", timeout: 1min}
      hand_st2_b9: {do: "task == st2_bolts_left && at == st2_left && sump_bolts.bolts_in && sump_bolts.b9 == loose / sump_bolts.b9 := hand", timeout: 1min}
      hand_st2_b10: {do: "task == st2_bolts_left && at == st2_left && sump_bolts.bolts_in && sump_bolts.b10 == loose / sump_bolts.b10 := hand", timeout: 1min}
      hand_st2_b11: {do: "task == st2_bolts_left && at == st2_left && sump_bolts.bolts_in && sump_bolts.b11 == loose / sump_bolts.b11 := hand", timeout: 1min}
      hand_st2_b14: {do: "task == st2_bolts_right && at == st2_right && sump_bolts.bolts_in && sump_bolts.b14 == loose / sump_bolts.b14 := hand", timeout: 1min}
      hand_st2_b15: {do: "task == st2_bolts_right && at == st2_right && sump_bolts.bolts_in && sump_bolts.b15 == loose / sump_bolts.b15 := hand", timeout: 1min}
      hand_st2_b16: {do: "task == st2_bolts_right && at == st2_right && sump_bolts.bolts_in && sump_bolts.b16 == loose / sump_bolts.b16 := hand", timeout: 1min}
      hand_st2_b17: {do: "task == st2_bolts_right && at == st2_right && sump_bolts.bolts_in && sump_bolts.b17 == loose / sump_bolts.b17 := hand", timeout: 1min}
      hand_st2_b18: {do: "task == st2_bolts_right && at == st2_right && sump_bolts.bolts_in && sump_bolts.b18 == loose / sump_bolts.b18 := hand", timeout: 1min}
      hand_st2_b19: {do: "task == st2_bolts_right && at == st2_right && sump_bolts.bolts_in && sump_bolts.b19 == loose / sump_bolts.b19 := hand", timeout: 1min}
      hand_st2_b20: {do: "task == st2_bolts_right && at == st2_right && sump_bolts.bolts_in && sump_bolts.b20 == loose / sump_bolts.b20 := hand", timeout: 1min}
      hand_st2_b21: {do: "task == st2_bolts_right && at == st2_right && sump_bolts.bolts_in && sump_bolts.b21 == loose / sump_bolts.b21 := hand", timeout: 1min}
      hand_st2_b22: {do: "task == st2_bolts_right && at == st2_right && sump_bolts.bolts_in && sump_bolts.b22 == loose / sump_bolts.b22 := hand", timeout: 1min}
      hand_st2_b23: {do: "task == st2_bolts_right && at == st2_right && sump_bolts.bolts_in && sump_bolts.b23 == loose / sump_bolts.b23 := hand", timeout: 1min}
      mount_filters: {do: "task == st2_filters && at == st2_right && sump.at == engine && !engine.filters / engine.filters := true", timeout: 3min}
    maintenance:
      step_back: {do: "true / at := away, guiding := false", doc: "the operator steps out of the line"}
    specs:
      st1_lift_with_the_robot: {invariant: "!(task == st1_lift && st1_robot.tool != gripper)", doc: "call the operator to lift only once the robot has the gripper"}
      st1_lift_at_the_engine: "!(task == st1_lift && agv.at != st1)"
      st1_place_on_the_frame: {invariant: "!(task == st1_place_bolts && frame.at != engine)", doc: "instructions the person can carry out"}
      st1_bolts_after_placing: "!((task == st1_bolts_left || task == st1_bolts_right) && !frame_bolts.bolts_in)"
      st2_lift_with_the_robot: {invariant: "!(task == st2_lift && st2_robot.tool != gripper)"}
      st2_lift_at_the_engine: "!(task == st2_lift && agv.at != st2)"
      st2_place_on_the_sump: {invariant: "!(task == st2_place_bolts && sump.at != engine)"}
      st2_bolts_after_placing: "!((task == st2_bolts_left || task == st2_bolts_right) && !sump_bolts.bolts_in)"
      filters_at_the_engine: "!(task == st2_filters && agv.at != st2)"

  engine:
    doc: "the engine on the AGV, as station 2's sensors report it"
    measured: {filters: bool = false}

specs:
  # the AGV moves the engine only when nobody works on it
  agv_unclamped_st1: {invariant: "!(agv.drive && (st1_clamp.close || st1_clamp.closed))", doc: "the AGV drives only with both dock clamps open"}
  agv_unclamped_st2: "!(agv.drive && (st2_clamp.close || st2_clamp.closed))"
  agv_still_operator: "!(agv.drive && operator.at != away)"
  agv_no_instructions: {invariant: "!(agv.drive && operator.task != none)", doc: "nobody is called in while the engine moves"}
  agv_still_frame: "!(agv.drive && frame.at == carried)"
  agv_still_sump: "!(agv.drive && sump.at == carried)"
  # the shared kit rack between the stations
  one_robot_at_the_rack: {invariant: "!((st1_robot.act == rack || st1_robot.ref == rack) && (st2_robot.act == rack || st2_robot.ref == rack))", doc: "both robots reach into the rack: one at a time"}
  # station 1: the ladder frame
  st1_frame_over_engine: {invariant: "!(frame.at == carried && agv.at != st1)", doc: "the frame leaves the rack only with an engine to put it on"}
  st1_frame_released_on_engine: "!(!st1_gripper.close && st1_gripper.holding && frame.at == carried && (st1_robot.act != engine || st1_robot.moving))"
  st1_frame_goes_to_engine: "!(frame.at == carried && st1_robot.ref != engine)"
  st1_frame_lifted_together: {invariant: "!(st1_robot.moving && st1_gripper.holding && !(operator.guiding && operator.at == st1_left))", doc: "the heavy part moves only with the operator holding the other end"}
  st1_engine_pose_shared: {invariant: "!(st1_robot.moving && st1_robot.ref == engine && !(operator.guiding && operator.at == st1_left) && (operator.at == st1_left || operator.at == st1_right || operator.task == st1_lift || operator.task == st1_place_bolts || operator.task == st1_bolts_left || operator.task == st1_bolts_right))", doc: "the robot comes down over the engine only with nobody at the station or called to it, or carrying the part with the operator"}
  st1_rack_shared: "!(st1_robot.moving && st1_robot.ref == rack && (operator.at == st1_left || operator.task == st1_lift || operator.task == st1_place_bolts || operator.task == st1_bolts_left))"
  st1_b1_operator_side: {invariant: "!((operator.at == st1_left || operator.task == st1_lift || operator.task == st1_place_bolts || operator.task == st1_bolts_left) && (st1_robot.act == b1 || st1_robot.ref == b1))", doc: "the robot keeps off the side where the operator works or is sent to"}
  st1_b2_operator_side: "!((operator.at == st1_left || operator.task == st1_lift || operator.task == st1_place_bolts || operator.task == st1_bolts_left) && (st1_robot.act == b2 || st1_robot.ref == b2))"
  st1_b3_operator_side: "!((operator.at == st1_left || operator.task == st1_lift || operator.task == st1_place_bolts || operator.task == st1_bolts_left) && (st1_robot.act == b3 || st1_robot.ref == b3))"
  st1_b4_operator_side: "!((operator.at == st1_left || operator.task == st1_lift || operator.task == st1_place_bolts || operator.task == st1_bolts_left) && (st1_robot.act == b4 || st1_robot.ref == b4))"
  st1_b5_operator_side: "!((operator.at == st1_left || operator.task == st1_lift || operator.task == st1_place_bolts || operator.task == st1_bolts_left) && (st1_robot.act == b5 || st1_robot.ref == b5))"
  st1_b6_operator_side: "!((operator.at == st1_left || operator.task == st1_lift || operator.task == st1_place_bolts || operator.task == st1_bolts_left) && (st1_robot.act == b6 || st1_robot.ref == b6))"
  st1_b7_operator_side: "!((operator.at == st1_left || operator.task == st1_lift || operator.task == st1_place_bolts || operator.task == st1_bolts_left) && (st1_robot.act == b7 || st1_robot.ref == b7))"
  st1_b8_operator_side: "!((operator.at == st1_left || operator.task == st1_lift || operator.task == st1_place_bolts || operator.task == st1_bolts_left) && (st1_robot.act == b8 || st1_robot.ref == b8))"
  st1_b9_operator_side: "!((operator.at == st1_right || operator.task == st1_bolts_right) && (st1_robot.act == b9 || st1_robot.ref == b9))"
  st1_b10_operator_side: "!((operator.at == st1_right || operator.task == st1_bolts_right) && (st1_robot.act == b10 || st1_robot.ref == b10))"
  st1_b11_operator_side: "!((operator.at == st1_right || operator.task == st1_bolts_right) && (st1_robot.act == b11 || st1_robot.ref == b11))"
  st1_b12_operator_side: "!((operator.at == st1_right || operator.task == st1_bolts_right) && (st1_robot.act == b12 || st1_robot.ref == b12))"
  st1_b13_operator_side: "!((operator.at == st1_right || operator.task == st1_bolts_right) && (st1_robot.act == b13 || st1_robot.ref == b13))"
  st1_b14_operator_side: "!((operator.at == st1_right || operator.task == st1_bolts_right) && (st1_robot.act == b14 || st1_robot.ref == b14))"
  st1_b15_operator_side: "!((operator.at == st1_right || operator.task == st1_bolts_right) && (st1_robot.act == b15 || st1_robot.ref == b15))"
  st1_b16_operator_side: "!((operator.at == st1_right || operator.task == st1_bolts_right) && (st1_robot.act == b16 || st1_robot.ref == b16))"
  # the camera shows station 1's tool changer where the nutrunner is
  st1_lock_where_seen_a: "!(st1_robot.lock && !st1_robot.locked && st1_robot.act == stand_a && !(st1_camera.trigger && st1_camera.found == stand_a))"
  st1_lock_where_seen_b: "!(st1_robot.lock && !st1_robot.locked && st1_robot.act == stand_b && !(st1_camera.trigger && st1_camera.found == stand_b))"
  # station 2: the oil sump
  st2_sump_over_engine: "!(sump.at == carried && agv.at != st2)"
  st2_sump_released_on_engine: "!(!st2_gripper.close && st2_gripper.holding && sump.at == carried && (st2_robot.act != engine || st2_robot.moving))"
  st2_sump_goes_to_engine: "!(sump.at == carried && st2_robot.ref != engine)"
  st2_sump_lifted_together: "!(st2_robot.moving && st2_gripper.holding && !(operator.guiding && operator.at == st2_left))"
  st2_engine_pose_shared: "!(st2_robot.moving && st2_robot.ref == engine && !(operator.guiding && operator.at == st2_left) && (operator.at == st2_left || operator.at == st2_right || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left || operator.task == st2_bolts_right || operator.task == st2_filters))"
  st2_rack_shared: "!(st2_robot.moving && st2_robot.ref == rack && (operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left))"
  st2_b1_operator_side: "!((operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left) && (st2_robot.act == b1 || st2_robot.ref == b1))"
  st2_b2_operator_side: "!((operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left) && (st2_robot.act == b2 || st2_robot.ref == b2))"
  st2_b3_operator_side: "!((operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left) && (st2_robot.act == b3 || st2_robot.ref == b3))"
  st2_b4_operator_side: "!((operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left) && (st2_robot.act == b4 || st2_robot.ref == b4))"
  st2_b5_operator_side: "!((operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left) && (st2_robot.act == b5 || st2_robot.ref == b5))"
  st2_b6_operator_side: "!((operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left) && (st2_robot.act == b6 || st2_robot.ref == b6))"
  st2_b7_operator_side: "!((operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left) && (st2_robot.act == b7 || st2_robot.ref == b7))"
  st2_b8_operator_side: "!((operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left) && (st2_robot.act == b8 || st2_robot.ref == b8))"
  st2_b9_operator_side: "!((operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left) && (st2_robot.act == b9 || st2_robot.ref == b9))"
  st2_b10_operator_side: "!((operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left) && (st2_robot.act == b10 || st2_robot.ref == b10))"
  st2_b11_operator_side: "!((operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left) && (st2_robot.act == b11 || st2_robot.ref == b11))"
  st2_b12_operator_side: "!((operator.at == st2_left || operator.task == st2_lift || operator.task == st2_place_bolts || operator.task == st2_bolts_left) && (st2_robot.act == b12 || st2_robot.ref == b12))"
  st2_b13_operator_side: "!((operator.at == st2_right || operator.task == st2_bolts_right || operator.task == st2_filters) && (st2_robot.act == b13 || st2_robot.ref == b13))"
  st2_b14_operator_side: "!((operator.at == st2_right || operator.task == st2_bolts_right || operator.task == st2_filters) && (st2_robot.act == b14 || st2_robot.ref == b14))"
  st2_b15_operator_side: "!((operator.at == st2_right || operator.task == st2_bolts_right || operator.task == st2_filters) && (st2_robot.act == b15 || st2_robot.ref == b15))"
  st2_b16_operator_side: "!((operator.at == st2_right || operator.task == st2_bolts_right || operator.task == st2_filters) && (st2_robot.act == b16 || st2_robot.ref == b16))"
  st2_b17_operator_side: "!((operator.at == st2_right || operator.task == st2_bolts_right || operator.task == st2_filters) && (st2_robot.act == b17 || st2_robot.ref == b17))"
  st2_b18_operator_side: "!((operator.at == st2_right || operator.task == st2_bolts_right || operator.task == st2_filters) && (st2_robot.act == b18 || st2_robot.ref == b18))"
  st2_b19_operator_side: "!((operator.at == st2_right || operator.task == st2_bolts_right || operator.task == st2_filters) && (st2_robot.act == b19 || st2_robot.ref == b19))"
  st2_b20_operator_side: "!((operator.at == st2_right || operator.task == st2_bolts_right || operator.task == st2_filters) && (st2_robot.act == b20 || st2_robot.ref == b20))"
  st2_b21_operator_side: "!((operator.at == st2_right || operator.task == st2_bolts_right || operator.task == st2_filters) && (st2_robot.act == b21 || st2_robot.ref == b21))"
  st2_b22_operator_side: "!((operator.at == st2_right || operator.task == st2_bolts_right || operator.task == st2_filters) && (st2_robot.act == b22 || st2_robot.ref == b22))"
  st2_b23_operator_side: "!((operator.at == st2_right || operator.task == st2_bolts_right || operator.task == st2_filters) && (st2_robot.act == b23 || st2_robot.ref == b23))"
  st2_b24_operator_side: "!((operator.at == st2_right || operator.task == st2_bolts_right || operator.task == st2_filters) && (st2_robot.act == b24 || st2_robot.ref == b24))"
  # the camera shows station 2's tool changer where the nutrunner is
  st2_lock_where_seen_a: "!(st2_robot.lock && !st2_robot.locked && st2_robot.act == stand_a && !(st2_camera.trigger && st2_camera.found == stand_a))"
  st2_lock_where_seen_b: "!(st2_robot.lock && !st2_robot.locked && st2_robot.act == stand_b && !(st2_camera.trigger && st2_camera.found == stand_b))"

decisions:
  engine_at: "{coming, st1, st2, gone} = coming"
  st1_clamped: bool = false
  st1_nutrunner_at: "{unknown, stand_a, stand_b} = unknown"
  st1_frame_on: bool = false
  st1_bolts_in: bool = false
  st1_tight_left: bool = false
  st1_tight_right: bool = false
  st1_released: bool = false
  st2_clamped: bool = false
  st2_nutrunner_at: "{unknown, stand_a, stand_b} = unknown"
  st2_sump_on: bool = false
  st2_bolts_in: bool = false
  st2_tight_left: bool = false
  st2_tight_right: bool = false
  filters_on: bool = false
  st2_released: bool = false

operations:
  bring_engine: {pre: "engine_at == coming", goal: "agv.at == st1 && !agv.drive", effects: "engine_at := st1"}
  # station 1
  st1_clamp: {pre: "engine_at == st1 && !st1_clamped", goal: "st1_clamp.closed", effects: "st1_clamped := true"}
  st1_locate_nutrunner:
    pre: "engine_at == st1 && st1_nutrunner_at == unknown"
    variants:
      on_stand_a: {goal: "st1_camera.found == stand_a", effects: "st1_nutrunner_at := stand_a"}
      on_stand_b: {goal: "st1_camera.found == stand_b", effects: "st1_nutrunner_at := stand_b"}
  st1_lift_frame:
    pre: "st1_clamped && !st1_frame_on"
    goal: "frame.at == engine && !st1_gripper.holding && !operator.guiding"
    effects: "st1_frame_on := true"
  st1_place_bolts: {pre: "st1_frame_on && !st1_bolts_in", goal: "frame_bolts.bolts_in", effects: "st1_bolts_in := true"}
  st1_tighten_left:
    pre: "st1_bolts_in && !st1_tight_left"
    goal: "frame_bolts.b1 != loose && frame_bolts.b2 != loose && frame_bolts.b3 != loose && frame_bolts.b4 != loose && frame_bolts.b5 != loose && frame_bolts.b6 != loose && frame_bolts.b7 != loose && frame_bolts.b8 != loose"
    effects: "st1_tight_left := true"
  st1_tighten_right:
    pre: "st1_bolts_in && !st1_tight_right"
    goal: "frame_bolts.b9 != loose && frame_bolts.b10 != loose && frame_bolts.b11 != loose && frame_bolts.b12 != loose && frame_bolts.b13 != loose && frame_bolts.b14 != loose && frame_bolts.b15 != loose && frame_bolts.b16 != loose"
    effects: "st1_tight_right := true"
  st1_release:
    pre: "st1_clamped && !st1_released && st1_tight_left && st1_tight_right"
    goal: "!st1_clamp.close && !st1_clamp.closed"
    effects: "st1_released := true"
  to_st2: {pre: "engine_at == st1 && st1_released", goal: "agv.at == st2 && !agv.drive", effects: "engine_at := st2"}
  # station 2
  st2_clamp: {pre: "engine_at == st2 && !st2_clamped", goal: "st2_clamp.closed", effects: "st2_clamped := true"}
  st2_locate_nutrunner:
    pre: "(engine_at == st1 || engine_at == st2) && st2_nutrunner_at == unknown"
    variants:
      on_stand_a: {goal: "st2_camera.found == stand_a", effects: "st2_nutrunner_at := stand_a"}
      on_stand_b: {goal: "st2_camera.found == stand_b", effects: "st2_nutrunner_at := stand_b"}
  st2_lift_sump:
    pre: "st2_clamped && !st2_sump_on"
    goal: "sump.at == engine && !st2_gripper.holding && !operator.guiding"
    effects: "st2_sump_on := true"
  st2_place_bolts: {pre: "st2_sump_on && !st2_bolts_in", goal: "sump_bolts.bolts_in", effects: "st2_bolts_in := true"}
  st2_tighten_left:
    pre: "st2_bolts_in && !st2_tight_left"
    goal: "sump_bolts.b1 != loose && sump_bolts.b2 != loose && sump_bolts.b3 != loose && sump_bolts.b4 != loose && sump_bolts.b5 != loose && sump_bolts.b6 != loose && sump_bolts.b7 != loose && sump_bolts.b8 != loose && sump_bolts.b9 != loose && sump_bolts.b10 != loose && sump_bolts.b11 != loose && sump_bolts.b12 != loose"
    effects: "st2_tight_left := true"
  st2_tighten_right:
    pre: "st2_bolts_in && !st2_tight_right"
    goal: "sump_bolts.b13 != loose && sump_bolts.b14 != loose && sump_bolts.b15 != loose && sump_bolts.b16 != loose && sump_bolts.b17 != loose && sump_bolts.b18 != loose && sump_bolts.b19 != loose && sump_bolts.b20 != loose && sump_bolts.b21 != loose && sump_bolts.b22 != loose && sump_bolts.b23 != loose && sump_bolts.b24 != loose"
    effects: "st2_tight_right := true"
  st2_mount_filters: {pre: "st2_sump_on && !filters_on", goal: "engine.filters", effects: "filters_on := true"}
  st2_release:
    pre: "st2_clamped && !st2_released && st2_tight_left && st2_tight_right && filters_on"
    goal: "!st2_clamp.close && !st2_clamp.closed"
    effects: "st2_released := true"
  send_away: {pre: "engine_at == st2 && st2_released", goal: "agv.at == outside && !agv.drive", effects: "engine_at := gone"}

intentions:
  assemble:
    goal: "engine_at == gone"
    start: true
    reset: [engine_at, st1_clamped, st1_nutrunner_at, st1_frame_on, st1_bolts_in, st1_tight_left, st1_tight_right, st1_released, st2_clamped, st2_nutrunner_at, st2_sump_on, st2_bolts_in, st2_tight_left, st2_tight_right, filters_on, st2_released]
    doc: "one engine, from docking at station 1 to leaving station 2"

operation_specs:
  st1_look_before_lifting: {before: [st1_locate_nutrunner, st1_lift_frame]}   # the lifted frame hides the stands
  st2_look_before_lifting: {before: [st2_locate_nutrunner, st2_lift_sump]}   # the lifted sump hides the stands
  filters_on_bolted_sump: {before: [st2_place_bolts, st2_mount_filters]}
  one_job_for_the_operator: "!(op.st2_place_bolts == executing && op.st2_mount_filters == executing)"

# Invariants, proven by k-induction (SAT).
verify:
  leaves_assembled:
    invar: "(engine_at == st2 || engine_at == gone -> st1_released) && (engine_at == gone -> st2_released) && (st2_released -> filters_on)"
    doc: "the AGV takes the engine on only when station 1 has released it, and out only when station 2 has"
  st1_bolts_on_the_frame:
    invar: "(frame_bolts.bolts_in || (frame_bolts.b1 == loose && frame_bolts.b2 == loose && frame_bolts.b3 == loose && frame_bolts.b4 == loose && frame_bolts.b5 == loose && frame_bolts.b6 == loose && frame_bolts.b7 == loose && frame_bolts.b8 == loose && frame_bolts.b9 == loose && frame_bolts.b10 == loose && frame_bolts.b11 == loose && frame_bolts.b12 == loose && frame_bolts.b13 == loose && frame_bolts.b14 == loose && frame_bolts.b15 == loose && frame_bolts.b16 == loose)) && (!frame_bolts.bolts_in || frame.at == engine)"
  st1_frame_carried_is_held:
    invar: "frame.at == carried -> st1_gripper.holding"
  st1_tool_changer_locked_on_a_tool:
    invar: "st1_robot.locked <-> st1_robot.tool != none"
  st1_one_nutrunner:
    invar: "(st1_robot.tool == nutrunner <-> st1_nutrunner.at == robot) && (st1_robot.tool == gripper <-> !st1_gripper.docked)"
  st2_bolts_on_the_sump:
    invar: "(sump_bolts.bolts_in || (sump_bolts.b1 == loose && sump_bolts.b2 == loose && sump_bolts.b3 == loose && sump_bolts.b4 == loose && sump_bolts.b5 == loose && sump_bolts.b6 == loose && sump_bolts.b7 == loose && sump_bolts.b8 == loose && sump_bolts.b9 == loose && sump_bolts.b10 == loose && sump_bolts.b11 == loose && sump_bolts.b12 == loose && sump_bolts.b13 == loose && sump_bolts.b14 == loose && sump_bolts.b15 == loose && sump_bolts.b16 == loose && sump_bolts.b17 == loose && sump_bolts.b18 == loose && sump_bolts.b19 == loose && sump_bolts.b20 == loose && sump_bolts.b21 == loose && sump_bolts.b22 == loose && sump_bolts.b23 == loose && sump_bolts.b24 == loose)) && (!sump_bolts.bolts_in || sump.at == engine)"
  st2_sump_carried_is_held:
    invar: "sump.at == carried -> st2_gripper.holding"
  st2_tool_changer_locked_on_a_tool:
    invar: "st2_robot.locked <-> st2_robot.tool != none"
  st2_one_nutrunner:
    invar: "(st2_robot.tool == nutrunner <-> st2_nutrunner.at == robot) && (st2_robot.tool == gripper <-> !st2_gripper.docked)"
  one_robot_at_the_rack: {invar: "!(st1_robot.act == rack && st2_robot.act == rack)"}
