# The conveyor of SEMANTICS §12 with a robot that picks the product off the belt and drops it
# in a bin, and a camera that tells its colour: MODEL-FORMAT.md's example, made complete.
# Try: seqplan show examples/conveyor_robot.yaml
model: conveyor_robot
defaults:
  effect_timeout: 10s          # durations: 250ms, 2s, 1.5min; or none
  max_steps: 30                # planning bound: transitions (optimal) or rounds (fast)
  tick_period: 100ms
  recheck_period: 2s
  availability_timeout: 5s
  livelock_bound: 100
  plan_budget: 2s              # time budget of one planning call
resources:
  conveyor:
    measured:  {s1: bool = true, s2: bool = false}
    goal:      {motor: bool = false}
    estimated: {between: bool = false}
    controlled:
      start: "!motor / motor := true"
      stop:  "motor / motor := false"
    effects:
      depart: {do: "motor && s1 && !between / s1 := false, between := true", timeout: 2s}
      arrive: "motor && between / between := false, s2 := true"
  robot:
    goal:     {ref: "{home, conveyor, bin} = home", grip: bool = false}
    measured: {act: "{home, conveyor, bin} = home", holding: bool = false}
    controlled:
      to_conveyor: "act == ref / ref := conveyor"
      to_bin:      "act == ref / ref := bin"
      to_home:     "act == ref / ref := home"
      close:       "!grip / grip := true"
      open:        "grip / grip := false"
    effects:
      reach: "act != ref / act := ref"
      pick:  "grip && !holding && act == conveyor && conveyor.s2 / holding := true, conveyor.s2 := false"
      drop:  "!grip && holding / holding := false, bin.full := true"
    maintenance:
      reset: "true / ref := home, act := home, grip := false"
    specs:
      hold_until_bin: "!(!grip && holding && act != bin)"    # only let go over the bin
  bin:
    measured: {full: bool = false}
  camera:
    goal:     {snap: bool = false}
    measured: {color: "{none, red, green} = none"}
    controlled:
      trigger: "!snap && conveyor.s2 / snap := true"
      release: "snap / snap := false"
    effects:
      see_red:   {do: "snap && color == none / color := red", timeout: 1s}
      see_green: {do: "snap && color == none / color := green", timeout: 1s}
      forget:    {do: "!snap && color != none / color := none", timeout: 1s}
specs:
  no_motor_near_robot: "!(conveyor.motor && (robot.act == conveyor || robot.ref == conveyor))"
decisions:
  product: "{s1, s2, robot, bin} = s1"
  color: "{unknown, red, green} = unknown"
operations:
  move:   {pre: "product == s1", goal: "conveyor.s2", effects: "product := s2"}
  pick:   {pre: "product == s2", goal: "robot.holding && robot.act == conveyor", effects: "product := robot"}
  place:  {pre: "product == robot", goal: "bin.full", effects: "product := bin"}
  scan:
    pre: "product == s2 && color == unknown"
    variants:
      red:   {goal: "camera.color == red",   effects: "color := red"}
      green: {goal: "camera.color == green", effects: "color := green"}
intentions:
  deliver: {goal: "product == bin", start: true, reset: [product, color]}
operation_specs:
  pick_after_move: {before: [move, pick]}          # precedence
  scan_before_pick: {before: [scan, pick]}
  one_at_a_time:   "!(op.pick == executing && op.place == executing)"
verify:
  motor_safe: {ctl: "AG !(conveyor.motor && robot.act == conveyor)"}
  delivers:   {ctl: "AG (product == s1 -> EF product == bin)"}   # always still possible
  settles:    {ltl: "G (conveyor.s2 -> !conveyor.between)"}
  never_both: {invar: "!(robot.holding && conveyor.s2)"}
  not_home_loaded:                                    # false: nothing forbids it, check shows how
    invar: "!(robot.holding && robot.act == home)"
    doc: "the robot never carries a product to its home position"
fairness:                      # optional: assumptions for liveness (NuSMV JUSTICE)
  - "!conveyor.motor || conveyor.s2"
