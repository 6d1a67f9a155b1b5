model: bad
resources:
  conveyor:
    measured:  {s1: bool = true, s2: bool = false}
    goal:      {motor: bool = false}
    estimated: {between: bool = false}
    controlled:
      start: "!motor && s3 / motor := true"
      stop:  motor / s1 := false
    effects:
      depart: {do: "motor && s1 / between := true", timeout: 2s}
      arrive: !motor / s2 := true
  robot:
    goal:     {ref: "{home, conveyor, bin} = halfway"}
    measured: {act: "{home, conveyor, bin} = home"}
    controled:
      to_bin: "act == ref / ref := bin"
decisions:
  product: "{s1, s2, robot} = s1"
operations:
  move: {pre: "conveyor.s1", goal: "s2", effects: "product := s2"}
