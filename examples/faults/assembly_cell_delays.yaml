# How long the assembly cell's effects take in a simulated plant (`--faults`; no faults, only
# delays). A plant that runs alone, served over a network (`seqplan serve-plant --opcua`),
# cannot read the controller's memory: it infers it from the commands it receives. There the
# frame must leave the rack (`frame.lift_off`, while `robot.moving`) before the robot
# arrives, as in the real cell, where the robot's motion takes longer than the lift-off;
# with every effect at the default delay the two would race.
delays:
  default: 0.5s
  effects: {robot.arrive: 1s}
