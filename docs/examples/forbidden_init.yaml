model: m
resources:
  conveyor:
    goal: {motor: bool = true}
  robot:
    goal: {ref: "{home, conveyor} = conveyor"}
    measured: {act: "{home, conveyor} = home"}
    effects:
      reach: "act != ref / act := ref"
specs:
  no_motor_near_robot: "!(conveyor.motor && robot.act == conveyor)"
