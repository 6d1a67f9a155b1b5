# Commands for the same run: the operator asks why lift_frame does not go on, then does and
# confirms the suggested maintenance steps one by one; the engine finishes the assembly.
#   seqplan run examples/assembly_cell.yaml --virtual \
#     --faults docs/examples/gripper_knocked_off.yaml --commands docs/examples/gripper_recovery.yaml
commands:
  - {at: 2.5s, explain: lift_frame}
  - {at: 3s, confirm: camera.recalibrate, by: anna}
  - {at: 4s, confirm: robot.hang_up_gripper, by: anna, why: "it lay on the floor"}
  - {at: 5s, confirm: operator.step_back, by: anna}
