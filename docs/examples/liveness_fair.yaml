# docs/examples/liveness.yaml with one assumption: the motor does not run for ever while
# the product has not arrived (NuSMV's JUSTICE: true infinitely often on every path considered).
model: liveness_fair
resources:
  conveyor:
    goal:     {motor: bool = false}
    measured: {s2: bool = false}
    controlled:
      start: "!motor / motor := true"
    effects:
      arrive: {do: "motor && !s2 / s2 := true", timeout: 2s}
  camera:
    goal: {snap: bool = false}
    controlled:
      trigger: "!snap / snap := true"
      release: "snap / snap := false"
verify:
  arrives:    {ltl: "G (conveyor.motor -> F conveyor.s2)"}
  can_arrive: {ctl: "EF conveyor.s2"}
fairness:
  - "!conveyor.motor || conveyor.s2"
