resources:
  r:
    measured: {home: bool = false, pos: "{home, away} = home", n: "0..3 = 0", on: bool = false}
    goal: {g: "{home, away} = home", k: "0..3 = 0", b: bool = false}
    controlled:
      a1: "pos == home / g := away"
      a2: "/ k := k + 1"
      a3: "a == b == c / b := true"
      a4: {do: "true / b := true", timeout: 1s}
      a5: "/ k := 7"
      a6: "/ g := ?"
      a7: "b = true / b := false"
      a8: "b and k > 1 / b := false"
    effects:
      e1: {do: "/ n := n + 1", timeout: none}
      e2: {do: "/ n := 0", timeout: 2}
operation_specs:
  one: {before: [x]}
verify:
  p: {ctl: "AG true", ltl: "G true"}
  q: {invar: "r.b", from: everywhere}
