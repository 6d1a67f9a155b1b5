"""The dashboard's main screen in two states, against SVG snapshots (pytest-textual-snapshot).

The snapshots are in `__snapshots__/test_dashboard_snapshots/`; after a deliberate change of
the screen, look at the new pictures and accept them with `pytest --snapshot-update`.

The engine runs in real time beside the app (tests/test_dashboard.py says why), so what
depends on the wall clock is frozen: the clock the panels measure ages and the uptime
against stands at 0 s, every event reaches the panels stamped 0 s, and every planning call
took 12 ms. What the numbers are is tested elsewhere; these tests catch changes in what
the screen shows and where.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import pytest
from test_dashboard import MODELS, SMALL, WIDE, until
from textual.pilot import Pilot

from seqplan.python_models import load_any_model
from seqplan.runtime import events as ev
from seqplan.runtime.engine import Summary
from seqplan.tui.dashboard import rows
from seqplan.tui.dashboard.app import Dashboard
from seqplan.tui.dashboard.digest import Digest
from seqplan.tui.dashboard.launch import DashboardOptions, build_cell

Compare = Callable[..., bool]
PLAN_SECONDS = 0.012


def cell_app(faults: str) -> Dashboard:
    model = load_any_model(MODELS / "line.yaml")
    cell = build_cell(model, DashboardOptions(faults=str(MODELS / faults), no_journal=True))
    return Dashboard(cell.engine, faults=cell.faults(), redraw_hz=50)


def reach(condition: Callable[[Dashboard], bool]) -> Callable[[Pilot[Any]], Any]:
    """Run until `condition` holds, then let the panels redraw once more."""

    async def run_before(pilot: Pilot[Summary | None]) -> None:
        app = pilot.app
        assert isinstance(app, Dashboard)
        await until(pilot, lambda: condition(app), seconds=15)
        app.redraw()
        await pilot.pause(0.1)

    return run_before


@pytest.fixture(autouse=True)
def frozen_clock(monkeypatch: pytest.MonkeyPatch) -> None:
    """The panels' clock stands at 0 s; every event is stamped 0 s, every planning call
    took `PLAN_SECONDS`."""
    fold = Digest.fold

    def frozen(digest: Digest, event: ev.Event) -> None:
        if isinstance(event, ev.PlanFound | ev.PlanFailed):
            event = replace(event, seconds=PLAN_SECONDS)
        fold(digest, replace(event, at=0.0))

    monkeypatch.setattr(rows, "_now", lambda engine: 0.0)
    monkeypatch.setattr(Digest, "fold", frozen)


def state_of(app: Dashboard, label: str) -> str:
    return next(run.state for run in app.engine.intentions if run.label == label)


def test_a_delivered_product(snap_compare: Compare) -> None:
    """160×50: every panel side by side, `deliver#1` done, the log and its planning times."""
    app = cell_app("fast.yaml")
    done = reach(lambda app: state_of(app, "deliver#1") == "done")
    assert snap_compare(app, terminal_size=WIDE, run_before=done)


def test_an_error_with_a_suggestion_in_a_small_terminal(snap_compare: Compare) -> None:
    """80×24: tabs, the intentions page, the banner with the suggested maintenance step."""
    app = cell_app("drop.yaml")
    suggested = reach(lambda app: bool(app.engine.suggestions))
    assert snap_compare(app, terminal_size=SMALL, run_before=suggested)
