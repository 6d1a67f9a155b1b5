"""Errors users can cause, and how they are located and shown.

Every mistake in a model is a `ModelError` pointing at a file, a line and a column, with the
path inside the document (`resources.conveyor.controlled.start`) and, where the mistake sits
inside an expression, the source line with carets under it. A loader collects all of them and
raises one `ModelErrors`, so a user fixes a file in one pass instead of one error at a time.
"""

from __future__ import annotations

import unicodedata
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace

MAX_ERRORS = 50
"""How many errors of one file are reported before the rest are summarised."""


@dataclass(frozen=True)
class Location:
    """Where something was written: a file (or a Python call site), 1-based line and column.

    `snippet` is the text shown under the message (the source line, or the expression when
    its columns are not those of a file line), `caret` the 1-based column in it where the
    carets start and `width` how many there are.
    """

    file: str
    line: int | None = None
    column: int | None = None
    snippet: str | None = None
    caret: int | None = None
    width: int = 1

    def shifted(self, offset: int, width: int, *, columns: bool = True) -> Location:
        """The location `offset` characters further into the snippet, `width` wide.

        With `columns` the snippet is the file's line, so the column moves along too.
        """
        column = self.column + offset if columns and self.column is not None else self.column
        caret = None if self.caret is None else self.caret + offset
        return replace(self, column=column, caret=caret, width=max(1, width))

    def prefix(self) -> str:
        parts = [self.file]
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        return ":".join(parts)


class SeqplanError(Exception):
    """Base of every error a user can cause (bad input, no plan, a backend failing)."""


class ModelError(SeqplanError):
    """One mistake in a model, with its location and the document path it belongs to."""

    def __init__(self, message: str, location: Location | None = None, path: str = "") -> None:
        super().__init__(message)
        self.message = message
        self.location = location
        self.path = path

    def render(self) -> str:
        """The message as a user sees it: `file:line:col: path: message`, then the caret."""
        head = []
        if self.location is not None:
            head.append(self.location.prefix())
        if self.path:
            head.append(self.path)
        head.append(self.message)
        lines = [visible(": ".join(head))[0]]
        loc = self.location
        if loc is not None and loc.snippet is not None and loc.caret is not None:
            shown, starts = visible(loc.snippet)
            first = starts[min(loc.caret - 1, len(starts) - 1)]
            last = starts[min(loc.caret - 1 + loc.width, len(starts) - 1)]
            lines.append(f"    {shown}")
            lines.append("    " + " " * first + "^" * max(1, last - first))
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.render()


class ModelErrors(SeqplanError):
    """All the mistakes found in one model, in the order of the file."""

    def __init__(self, errors: Iterable[ModelError]) -> None:
        self.errors = sorted(errors, key=_reading_order)
        super().__init__(self.render())

    @classmethod
    def single(cls, message: str, location: Location | None = None, path: str = "") -> ModelErrors:
        return cls([ModelError(message, location, path)])

    def __iter__(self) -> Iterator[ModelError]:
        return iter(self.errors)

    def __len__(self) -> int:
        return len(self.errors)

    def render(self) -> str:
        shown = [error.render() for error in self.errors[:MAX_ERRORS]]
        hidden = len(self.errors) - MAX_ERRORS
        if hidden > 0:
            shown.append(f"... and {hidden} more error{'s' if hidden > 1 else ''}")
        return "\n".join(shown)


TAB_WIDTH = 8


def visible(text: str) -> tuple[str, list[int]]:
    """`text` as a terminal shows it faithfully, and where each character starts in it.

    Tabs become spaces (so carets stay under what they point at), and characters a terminal
    shows as nothing or as something else (control and format characters: U+0000, U+200B,
    U+202E, ...) become `<U+XXXX>`, so that a message never hides what is wrong. The list has
    one more entry than `text`: where a caret after its end goes.
    """
    shown: list[str] = []
    starts: list[int] = []
    column = 0
    for char in text:
        starts.append(column)
        if char == "\t":
            piece = " " * (TAB_WIDTH - column % TAB_WIDTH)
        elif unicodedata.category(char) in ("Cc", "Cf", "Cs", "Co", "Cn", "Zl", "Zp"):
            piece = f"<U+{ord(char):04X}>"
        else:
            piece = char
        shown.append(piece)
        column += len(piece)
    starts.append(column)
    return "".join(shown), starts


def _reading_order(error: ModelError) -> tuple[str, int, int]:
    loc = error.location
    if loc is None:
        return ("", 0, 0)
    return (loc.file, loc.line or 0, loc.column or 0)


class ErrorSink:
    """Collects errors while a model is read, so that all of them are reported at once."""

    def __init__(self) -> None:
        self.errors: list[ModelError] = []

    def add(self, message: str, location: Location | None, path: str = "") -> None:
        self.errors.append(ModelError(message, location, path))

    def extend(self, errors: Iterable[ModelError]) -> None:
        self.errors.extend(errors)

    def raise_if_any(self) -> None:
        if self.errors:
            raise ModelErrors(self.errors)
