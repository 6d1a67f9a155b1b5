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
verify:
  memory_agrees: {invar: "conveyor.between -> !conveyor.s1"}
  stays_home: {invar: "product != s2"}
