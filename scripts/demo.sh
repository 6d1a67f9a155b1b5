#!/usr/bin/env bash
# The tour `make demo` runs: what seqplan can do today, on the shipped examples.
set -euo pipefail
cd "$(dirname "$0")/.."
seqplan=.venv/bin/seqplan

step() { printf '\n\033[1m== %s\033[0m\n$ %s\n' "$1" "${*:2}"; "${@:2}"; }

step "The conveyor of the thesis (SEMANTICS §12)" $seqplan show examples/conveyor.yaml
step "The conveyor with a robot and a camera" $seqplan show examples/conveyor_robot.yaml
step "The same conveyor built in Python equals the YAML one" \
    .venv/bin/python -c 'import runpy; from seqplan import load_model
built = runpy.run_path("examples/conveyor.py")["build"]()
print("equal:", built == load_model("examples/conveyor.yaml"))'
step "Scripts read models as JSON (first lines)" \
    bash -c "$seqplan show --json examples/conveyor.yaml | head -12"
printf '\n\033[1m== Mistakes are reported all at once, located, with exit code 2\033[0m\n'
printf '$ %s show examples/errors/typos.yaml\n' "$seqplan"
status=0
$seqplan show examples/errors/typos.yaml || status=$?
echo "(exit code $status)"
[ "$status" -eq 2 ]
