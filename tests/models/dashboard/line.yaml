# The conveyor with intentions and a maintenance step, for the dashboard's tests: `deliver`
# starts by itself, `again` is started by the operator; when `arrive` fails, the recovery
# planner suggests carrying the product by hand (`carry`), which the operator confirms.
model: line
defaults: {effect_timeout: 1s, recheck_period: 500ms}
resources:
  conveyor:
    measured:  {s1: bool = true, s2: bool = false}
    goal:      {motor: bool = false}
    estimated: {between: bool = false}
    controlled:
      start: "!motor / motor := true"
      stop:  "motor / motor := false"
    effects:
      depart: {do: "motor && s1 && !between / s1 := false, between := true", timeout: 60s}
      arrive: "motor && between / between := false, s2 := true"
    maintenance:
      carry: {do: "between / between := false, s2 := true", doc: "carry the product to the end of the belt by hand"}
decisions:
  product: "{s1, s2} = s1"
operations:
  move: {pre: "product == s1", goal: "conveyor.s2", effects: "product := s2"}
intentions:
  deliver: {goal: "product == s2", start: true}
  again: {goal: "product == s2", doc: "deliver once more"}
