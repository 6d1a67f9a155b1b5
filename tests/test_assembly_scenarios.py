"""The assembly cell (examples/assembly_cell.yaml) run by the engine in virtual time: the
nominal run, and one run with four faults injected at once."""

from __future__ import annotations

from scenarios import model_from, run_scenario

from seqplan.runtime import events as ev

CELL = "examples/assembly_cell.yaml"
BOLTS = [f"engine.b{i}" for i in range(1, 7)]
OPERATIONS = [
    "bring_engine",
    "locate_nutrunner",
    "lift_frame",
    "place_bolts",
    *(f"tighten_b{i}" for i in range(1, 7)),
    "mount_filters",
    "send_away",
]


def test_the_assembly_cell_assembles_the_engine() -> None:
    run = run_scenario(model_from(CELL))
    assert run.summary.ok, run.summary
    assert run.intention_states("assemble") == ["waiting", "executing", "done"]
    assert dict(run.summary.completed_operations) == {op: 1 for op in OPERATIONS}
    assert all(run.final[b] in ("hand", "robot") for b in BOLTS)
    assert run.final["engine.filters"] is True and run.final["frame.at"] == "engine"
    assert not run.of(ev.EffectFailed) and not run.of(ev.EngineError)
    assert not run.violations
    # operations that share nothing ran side by side: some started before others completed
    started = [
        e.at
        for e in run.of(ev.OperationChanged)
        if isinstance(e, ev.OperationChanged) and e.after == "executing"
    ]
    assert len(started) > len(set(started))


def test_the_assembly_cell_recovers_from_four_faults_at_once() -> None:
    """The operator never gets to bolt 2 (its hand effect is dropped: it times out and the
    robot tightens it instead), steps away for 8 s (what needs them is blocked, then goes
    on), the camera loses the tool after it was located (seen as the camera clearing, out of
    the plan's order), and a bolt shows tight before anyone was asked (taken as truth)."""
    faults = """
faults:
  - {at: 0s, drop: operator.hand_b2}
  - {at: 6s, freeze: operator, for: 8s}
  - {at: 1.7s, set: {camera.found: none}}
  - {at: 3s, set: {engine.b5: hand}}
"""
    run = run_scenario(model_from(CELL), faults=faults)
    assert run.summary.ok, run.summary
    assert run.final["engine.b2"] == "robot" and run.final["engine.b5"] == "hand"
    assert all(run.final[b] in ("hand", "robot") for b in BOLTS)
    failed = [e.effect for e in run.of(ev.EffectFailed) if isinstance(e, ev.EffectFailed)]
    assert failed and set(failed) == {"operator.hand_b2"}
    availability = [
        (e.resource, e.available)
        for e in run.of(ev.AvailabilityChanged)
        if isinstance(e, ev.AvailabilityChanged)
    ]
    assert availability == [("operator", False), ("operator", True)]
    blocked = {
        e.operation
        for e in run.of(ev.OperationBlocked)
        if isinstance(e, ev.OperationBlocked) and e.reason
    }
    assert blocked
    surprises = [e for e in run.of(ev.Unexpected) if isinstance(e, ev.Unexpected)]
    assert any(e.variable == "engine.b5" and e.after == "hand" for e in surprises)
    assert any(e.transition == "camera.clear" for e in surprises)
    assert all(s != ("executing", "error") for op in OPERATIONS for s in run.operation_changes(op))
    assert not run.violations
