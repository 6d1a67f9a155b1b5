"""The dashboard's widgets: tables of rows that keep the operator's place when redrawn, the
plant view, and the planning-times plot."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

from rich.text import Text
from textual.coordinate import Coordinate
from textual.render import measure
from textual.screen import Screen
from textual.widget import Widget
from textual.widgets import DataTable, Footer, Static

from seqplan.plant2d.render_canvas import SceneCanvas
from seqplan.plant2d.scene import Scene
from seqplan.tui.dashboard.rows import Row

SPARK = "▁▂▃▄▅▆▇█"
STALE_UP_TO = 250
"""Lines a growing log keeps above the digest's window before it is built anew: Textual's
`remove_row` renumbers every row and lays the screen out again, so a log that dropped its
oldest lines one by one under a flood of events cost more than all the rest of a redraw."""


class PlantView(Protocol):
    """What the plant panel draws from: a plant that can describe itself as a scene."""

    def scene(self) -> Scene: ...


class RowTable(DataTable[str | Text]):
    """A table redrawn from `Row`s: the cursor stays on the same key, the `/` filter hides
    rows, and nothing is redrawn when the rows have not changed."""

    def __init__(self, columns: Sequence[str], *, id: str, follow: bool = False) -> None:
        super().__init__(id=id, cursor_type="row", zebra_stripes=False)
        self.column_names = tuple(columns)
        self.filter_text = ""
        self.follow = follow
        """Keep the cursor on the last row (the log; `l` switches it)."""
        self.keyed = follow
        """The rows' keys are unique (the log's line numbers): rows go by key, so the log
        grows at its end and loses lines at its start without being rebuilt."""
        self._all: list[Row] = []
        self._shown: list[Row] = []

    def on_mount(self) -> None:
        self.add_columns(*self.column_names)

    @property
    def selected(self) -> str | None:
        """The key of the row under the cursor."""
        if not self._shown or not 0 <= self.cursor_row < len(self._shown):
            return None
        return self._shown[self.cursor_row].key

    @property
    def shown(self) -> list[Row]:
        return list(self._shown)

    def set_filter(self, text: str) -> None:
        self.filter_text = text
        self.set_rows(self._all, force=True)

    def set_rows(self, rows: Sequence[Row], *, force: bool = False) -> None:
        self._all = list(rows)
        shown = [r for r in self._all if not self.filter_text or r.matches(self.filter_text)]
        if not force and shown == self._shown:
            return
        if not force and self.keyed and self._append(shown):
            return
        if not force and self._in_place(shown):
            return
        keep = self.selected
        self._shown = shown
        self.clear()
        for row in shown:
            self.add_row(*row.cells, key=row.key if self.keyed else None)
        if not self.keyed:  # fit these rows, not past ones (a log's lines are much alike)
            for j, column in enumerate(self.columns.values()):
                column.content_width = self._needed(shown, j, column.label)
        if not shown:
            return
        if self.follow:
            self.move_cursor(row=len(shown) - 1)
            return
        current = [i for i, r in enumerate(shown) if r.current]
        if current and not self.has_focus:  # a plan: keep what happens now in view
            self.move_cursor(row=current[0])
            return
        keys = [r.key for r in shown]
        self.move_cursor(row=keys.index(keep) if keep in keys else 0, scroll=False)

    def _in_place(self, shown: list[Row]) -> bool:
        """The same rows in the same order with other values: the changed cells are updated
        where they are, so the operator's scroll position and cursor stay put."""
        old = self._shown
        if [r.key for r in old] != [r.key for r in shown] or self._narrower(shown):
            return False
        for i, (before, after) in enumerate(zip(old, shown, strict=True)):
            for j, (a, b) in enumerate(zip(before.cells, after.cells, strict=True)):
                if a != b:
                    self.update_cell_at(Coordinate(i, j), b, update_width=True)
        self._shown = shown
        current = [i for i, r in enumerate(shown) if r.current]
        if current and not self.has_focus:
            self.move_cursor(row=current[0])
        return True

    def _narrower(self, shown: list[Row]) -> bool:
        """Some column would be narrower for these rows: rebuilt, the table fits what it
        shows now (its look does not depend on what it showed before)."""
        columns = enumerate(self.columns.values())
        return any(self._needed(shown, j, c.label) < c.content_width for j, c in columns)

    def _needed(self, shown: list[Row], j: int, label: Text) -> int:
        """The width column `j` needs for its label and these rows."""
        console = self.app.console
        return max(measure(console, cell, 1) for cell in (label, *(r.cells[j] for r in shown)))

    def _append(self, shown: list[Row]) -> bool:
        """A log that only gained rows at the end (and lost some at the start, which it keeps
        up to `STALE_UP_TO`) grows in place (its rows' keys are unique); False when it
        changed otherwise."""
        old = self._shown
        if not old or not shown:
            return False
        keys = [r.key for r in old]
        if shown[0].key not in keys:
            return False
        start = keys.index(shown[0].key)
        if start > STALE_UP_TO:
            return False
        kept = old[start:]
        if shown[: len(kept)] != kept:
            return False
        for row in shown[len(kept) :]:
            self.add_row(*row.cells, key=row.key)
        self._shown = old[:start] + shown  # the older lines stay until the next rebuild
        if self.follow:
            self.move_cursor(row=len(shown) - 1)
        return True


class Note(Static):
    """Text that is redrawn only when it changes: an update of an auto-sized widget lays the
    screen out again, which at the redraw rate would cost more than everything else."""

    def __init__(self, *, id: str) -> None:
        super().__init__(id=id)
        self._last: Text | str | None = None

    def show(self, content: Text | str) -> None:
        if content != self._last:
            self._last = content
            self.update(content)


class Line(Widget):
    """One line of text (the header, the planning times) repainted in place: unlike a
    `Static`'s update, it never lays the screen out again."""

    def __init__(self, *, id: str) -> None:
        super().__init__(id=id)
        self._text: Text | str = ""

    def render(self) -> Text | str:
        return self._text

    def show(self, content: Text | str) -> None:
        if content != self._text:
            self._text = content
            self.refresh()


class PlantPanel(Static):
    """The plant drawn as a scene when the plant can draw itself, else a note."""

    def __init__(self, plant: PlantView | None, *, id: str) -> None:
        super().__init__(id=id)
        self.plant = plant

    def redraw(self) -> None:
        if self.plant is not None:
            self.update(SceneCanvas(self.plant.scene()))

    def on_mount(self) -> None:
        if self.plant is None:
            self.update(Text("no plant view (discrete plant)", style="dim italic"))


def sparkline(values: Sequence[float], width: int) -> str:
    """The latest `width` values as bars, scaled to the largest of them."""
    shown = list(values)[-width:]
    if not shown:
        return ""
    top = max(shown) or 1.0
    return "".join(SPARK[min(len(SPARK) - 1, int(v / top * (len(SPARK) - 1)))] for v in shown)


class PlanTimes(Line):
    """Planning times as a sparkline, with the latest and the slowest."""

    def redraw(self, values: Sequence[float]) -> None:
        if not values:
            self.show(Text("planning times: none yet", style="dim"))
            return
        width = max(10, self.size.width - 34)
        self.show(
            f"plans {sparkline(values, width)}  last {values[-1]:.0f} ms, max {max(values):.0f} ms"
        )


class KeysFooter(Footer):
    """Textual's footer, recomposed only when the keys it shows change: Textual's own
    recomposes at every focus move (the focused widget's bindings are part of the screen's),
    which made moving between panels cost several times what the move itself does."""

    def __init__(self) -> None:
        super().__init__(compact=True)
        self._keys: tuple[tuple[str, str, bool], ...] | None = None

    def bindings_changed(self, screen: Screen[Any]) -> None:
        keys = tuple(
            (binding.key, binding.description, enabled)
            for _, binding, enabled, _ in screen.active_bindings.values()
            if binding.show
        )
        if keys != self._keys:
            self._keys = keys
            super().bindings_changed(screen)
