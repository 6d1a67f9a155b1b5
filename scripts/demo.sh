#!/usr/bin/env bash
# The tour `make demo` runs: what seqplan can do today, on the shipped examples.
set -euo pipefail
cd "$(dirname "$0")/.."
seqplan=.venv/bin/seqplan

title() { printf '\n\033[1m== %s\033[0m\n' "$1"; }
step() { title "$1"; printf '$ %s\n' "${*:2}"; "${@:2}"; }
# a command whose "no" (exit code 1) or "bad input" (2) is part of the tour
expect() {
    local code=$1
    shift
    title "$1"
    printf '$ %s\n' "${*:2}"
    local status=0
    "${@:2}" || status=$?
    echo "(exit code $status)"
    [ "$status" -eq "$code" ]
}
# the first lines of a command's output (read whole first, so `head` cuts no pipe short)
first() {
    local lines=$1
    shift
    title "$1"
    printf '$ %s | head -n %s\n' "${*:2}" "$lines"
    local text
    text=$("${@:2}")
    head -n "$lines" <<<"$text"
    echo "..."
}

step "The conveyor of the thesis (SEMANTICS §12)" $seqplan show examples/conveyor.yaml
step "Plan it: the product to the second sensor" \
    $seqplan plan examples/conveyor.yaml --goal conveyor.s2
step "Cancel with the product between the sensors: the motor must stop, or it arrives anyway" \
    $seqplan plan examples/conveyor.yaml --goal '!conveyor.s2' \
    --from conveyor.motor=true --from conveyor.s1=false --from conveyor.between=true
step "The conveyor with a robot and a camera" $seqplan show examples/conveyor_robot.yaml
step "Deliver the product to the bin, the shortest way (proven)" \
    $seqplan plan examples/conveyor_robot.yaml --goal 'product == bin' --optimal
step "The guards the specifications give the controlled transitions" \
    $seqplan guards examples/conveyor_robot.yaml
expect 1 "Check the properties: CTL and LTL with NuSMV, invariants with SAT; one is violated" \
    $seqplan check examples/conveyor_robot.yaml
expect 1 "Can every operation still be completed? scan not, if the robot picks first" \
    $seqplan check examples/conveyor_robot.yaml --operations --deadlock
expect 1 "Liveness without fairness: the camera may snap for ever while the product waits" \
    $seqplan check docs/examples/liveness.yaml
step "The same model with a fairness assumption: the product arrives" \
    $seqplan check docs/examples/liveness_fair.yaml
first 31 "The model as NuSMV reads it" $seqplan smv docs/examples/liveness.yaml
step "Run it, in real time: the engine plans, starts the belt and watches the product arrive" \
    $seqplan run examples/conveyor.yaml --goal 'product == s2'
step "Run the robot cell in virtual time: four operations, one plan each" \
    $seqplan run examples/conveyor_robot.yaml --virtual
step "The product lifted off the belt: arrive times out, move goes to error and comes back" \
    $seqplan run examples/conveyor.yaml --goal 'product == s2' \
    --faults docs/examples/lift.yaml --virtual
step "The assembly cell of the thesis (section 5.2): robot, tools, camera, AGV and operator" \
    $seqplan run examples/assembly_cell.yaml --virtual
step "An operator holds the conveyor's operation, then releases it (a command script)" \
    $seqplan run examples/conveyor.yaml --goal 'product == s2' --virtual \
    --commands docs/examples/shift.yaml
step "The gripper knocked off its stand: why not, a maintenance suggestion, confirmed, done" \
    $seqplan run examples/assembly_cell.yaml --virtual \
    --faults docs/examples/gripper_knocked_off.yaml --commands docs/examples/gripper_recovery.yaml
step "The robot cell on plant2d, the pymunk cell: a product on the belt, past the eyes, into the bin (drawn to /tmp/seqplan-demo.gif)" \
    $seqplan run examples/conveyor_robot.yaml --plant plant2d --virtual \
    --record /tmp/seqplan-demo.gif --snapshot /tmp/seqplan-demo.png
step "The same conveyor built in Python equals the YAML one" \
    .venv/bin/python -c 'import runpy; from seqplan import load_model
built = runpy.run_path("examples/conveyor.py")["build"]()
print("equal:", built == load_model("examples/conveyor.yaml"))'
expect 2 "Mistakes are reported all at once, located" $seqplan show examples/errors/typos.yaml
# The tour ends at the operator's station: the dashboard when there is a terminal to show it
# in, else (CI, a pipe) the same cell headless, with its summary.
if [ -t 0 ] && [ -t 1 ]; then
    title "The operator dashboard on the assembly cell (? help, f faults, q quits)"
    printf '$ %s\n' "$seqplan dashboard examples/assembly_cell.yaml --plant plant2d --commissioning"
    $seqplan dashboard examples/assembly_cell.yaml --plant plant2d --commissioning
else
    step "The assembly cell on plant2d, headless (no terminal for the dashboard)" \
        $seqplan run examples/assembly_cell.yaml --plant plant2d --virtual
fi
