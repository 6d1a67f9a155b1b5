# Faults for examples/assembly_cell.yaml: at 0.5 s someone knocks the gripper off its stand
# (`docked` goes false with the gripper on no robot). lift_frame then has no plan: it goes
# to error, and the engine suggests the maintenance that would bring it back.
faults:
  - {at: 0.5s, set: {gripper.docked: false}}
