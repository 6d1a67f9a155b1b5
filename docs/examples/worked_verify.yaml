model: worked
resources:
  conveyor:
    goal:
      motor: "bool = false"
    controlled:
      start: "!conveyor.motor / conveyor.motor := true"
      stop: "conveyor.motor / conveyor.motor := false"
  robot:
    measured:
      act: "{home, conveyor, bin} = home"
    goal:
      ref: "{home, conveyor, bin} = home"
      grip: "bool = false"
    controlled:
      to_conveyor: "robot.act == robot.ref / robot.ref := conveyor"
      to_home: "robot.act == robot.ref / robot.ref := home"
      to_bin: "robot.act == robot.ref / robot.ref := bin"
      close: "!robot.grip / robot.grip := true"
      open: "robot.grip / robot.grip := false"
    effects:
      reach:
        do: "robot.act != robot.ref / robot.act := robot.ref"
        timeout: 10s
specs:
  no_motor_near_robot: "!(conveyor.motor && robot.act == conveyor)"
verify:
  belt_waits_for_robot: {invar: "!(conveyor.motor && robot.ref == conveyor)"}
