# The conveyor of the thesis' chapters 2 and 3 (SEMANTICS §12): a belt with a sensor at each
# end, a motor the controller switches, and the controller's memory of a product between the
# sensors. Try: seqplan show examples/conveyor.yaml
model: conveyor
resources:
  conveyor:
    measured:  {s1: bool = true, s2: bool = false}
    goal:      {motor: bool = false}
    estimated: {between: bool = false}
    controlled:
      start: "!motor / motor := true"
      stop:  "motor / motor := false"
    effects:
      depart: "motor && s1 && !between / s1 := false, between := true"
      arrive: "motor && between / between := false, s2 := true"
decisions:
  product: "{s1, s2, robot} = s1"
operations:
  move: {pre: "product == s1", goal: "conveyor.s2", effects: "product := s2"}
