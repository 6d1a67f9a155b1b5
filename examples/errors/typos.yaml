# A model with the mistakes people make most. `seqplan show` reports all of them at once,
# each with its line, column and a caret, and exits with code 2.
model: typos
resources:
  conveyor:
    measured:  {s1: bool = true, s2: bool = false}
    goal:      {motor: bool = false}
    controlled:
      start: "!motor && conveyor.s3 / motor := true"
      stop:  "motor = true / motor := false"
    effects:
      arrive: {do: "motor / s2 := true", timeout: 2 seconds}
  robot:
    goal:     {ref: "{home, conveyor, bin} = halfway"}
    measured: {act: "{home, conveyor, bin} = home"}
    controlled:
      to_bin: "act == ref / act := bin"
specs:
  no_motor_near_robot: "!(motor && robot.act == conveyor)"
