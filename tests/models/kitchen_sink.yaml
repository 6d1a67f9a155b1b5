# Every construct of the model format once; tests/test_language.py builds the same in Python.
model: kitchen_sink
doc: "not part of the model's meaning"
defaults:
  effect_timeout: 1.5min
  max_steps: 12
  tick_period: 50ms
  recheck_period: 1s
  availability_timeout: 3s
  livelock_bound: 20
  plan_budget: 500ms
resources:
  press:
    doc: "a hydraulic press"
    measured:
      down: bool = false
      pressure: "0..5 = 0"
      mode: {domain: [on, off], initial: off, doc: "YAML 1.2: on/off are names"}
    goal:
      cmd: "{idle, press, lift} = idle"
    estimated:
      count: {domain: "0..3", initial: 0}
    controlled:
      go: {do: "cmd == idle && !down / cmd := press", doc: "start a stroke"}
      back: "cmd == press && down / cmd := lift"
      pick_any: "/ cmd := ?"
    automatic:
      tally: "cmd == lift && !down && count < 3 / count := count + 1, cmd := idle"
    effects:
      descend: {do: "cmd == press && !down / down := true, pressure := 5", timeout: 250ms}
      ascend: {do: "cmd == lift && down / down := false, pressure := 0", timeout: none}
      drift: "pressure > 0 && !down / pressure := pressure - 1"
    maintenance:
      clear: "true / down := false, cmd := idle, mode := off"
    specs:
      no_lift_pressed: "!(cmd == lift && pressure == 5 && !down)"
      documented: {invariant: "count <= 3", doc: "at most three strokes"}
automatic:
  reset_count: "press.count == 3 && done / press.count := 0"
controlled:
  mark: "!done / done := true"
specs:
  mode_known: "press.mode == on || press.mode == off"
decisions:
  part: "{raw, pressed, out} = raw"
  done: bool = false
  batch: "-2..2 = -1"
operations:
  stamp:
    pre: "part == raw"
    goal: "press.down && press.pressure == 5"
    actions: "press.cmd := lift"
    effects: "part := pressed"
  unload:
    pre: "part == pressed"
    variants:
      left: {goal: "press.mode == on", effects: "part := out, done := true"}
      right: {goal: "press.mode == off", actions: "press.cmd := idle", effects: "part := out"}
intentions:
  produce: {goal: "part == out", pre: "batch >= -1", start: true, reset: [part, done]}
  idle_cell: {goal: "!done"}
operation_specs:
  order: {before: [stamp, unload]}
  one: "!(op.stamp == executing && op.unload == executing)"
  quiet: "intention.idle_cell == executing -> op.stamp != executing"
verify:
  safe: {ctl: "AG !(press.cmd == lift && press.pressure == 5)", doc: "never lift under pressure"}
  eventually: {ltl: "G F !press.down", from: any}
  bounded: {invar: "press.count <= 3", from: initial}
fairness:
  - "!press.down"
  - "press.cmd == idle"
