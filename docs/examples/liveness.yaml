# Liveness needs fairness (docs/semantics.md): the product arrives once the motor runs,
# unless something else can happen for ever instead. Here the camera can keep snapping.
#   seqplan check docs/examples/liveness.yaml        # `arrives` fails: a lasso
#   seqplan check docs/examples/liveness_fair.yaml   # the same model with fairness: holds
model: liveness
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
