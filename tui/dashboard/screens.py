"""The dashboard's dialogs: confirm, pick one of a list, a why-not answer, enter a value,
and the help screen. Each is a modal screen that returns its answer to a callback, so the
app never blocks waiting for the operator."""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

from rich.text import Text
from textual import events
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Button, Input, OptionList, Static
from textual.widgets.option_list import Option


class ConfirmScreen(ModalScreen[bool]):
    """Yes or no: `y`/enter confirms, `n`/escape does not."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("y", "answer(True)", "yes"),
        Binding("n,escape", "answer(False)", "no"),
    ]

    def __init__(self, question: str, yes: str = "Yes") -> None:
        super().__init__()
        self.question = question
        self.yes = yes

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Static(self.question, id="question", markup=False)
            with Horizontal(classes="buttons"):
                yield Button(Text(f"{self.yes} [y]"), variant="warning", id="yes")
                yield Button(Text("No [n]"), id="no")

    def on_mount(self) -> None:
        self.query_one("#yes", Button).focus()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        self.dismiss(event.button.id == "yes")

    def action_answer(self, value: bool) -> None:
        self.dismiss(value)


class PickerScreen(ModalScreen[str | None]):
    """One of a list (typing filters it); enter picks, escape picks nothing."""

    BINDINGS: ClassVar[list[BindingType]] = [Binding("escape", "pick_nothing", "cancel")]

    def __init__(self, title: str, choices: Sequence[tuple[str, str]]) -> None:
        """`choices`: (value returned, what is shown)."""
        super().__init__()
        self.title_text = title
        self.choices = list(choices)

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog picker"):
            yield Static(self.title_text, markup=False)
            yield Input(placeholder="type to filter", id="picker-filter")
            yield OptionList(*self._options(""), id="picker-list")

    def _options(self, text: str) -> list[Option]:
        needle = text.lower()
        return [Option(shown, id=value) for value, shown in self.choices if needle in shown.lower()]

    def on_input_changed(self, event: Input.Changed) -> None:
        options = self.query_one("#picker-list", OptionList)
        options.clear_options()
        options.add_options(self._options(event.value))
        options.highlighted = 0 if options.option_count else None

    def on_input_submitted(self, _event: Input.Submitted) -> None:
        options = self.query_one("#picker-list", OptionList)
        if options.highlighted is not None:
            self.dismiss(options.get_option_at_index(options.highlighted).id)

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.dismiss(event.option.id)

    def on_key(self, event: events.Key) -> None:
        """Up and down move through the list while the filter has the focus."""
        key = event.key
        if key in ("up", "down") and self.focused is self.query_one("#picker-filter"):
            options = self.query_one("#picker-list", OptionList)
            if key == "up":
                options.action_cursor_up()
            else:
                options.action_cursor_down()

    def action_pick_nothing(self) -> None:
        self.dismiss(None)


class AskScreen(ModalScreen[str | None]):
    """A line of text (a variable's value); enter gives it, escape gives nothing."""

    BINDINGS: ClassVar[list[BindingType]] = [Binding("escape", "give_nothing", "cancel")]

    def __init__(self, question: str, value: str = "") -> None:
        super().__init__()
        self.question = question
        self.value = value

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Static(self.question, markup=False)
            yield Input(value=self.value, id="answer")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        self.dismiss(event.value)

    def action_give_nothing(self) -> None:
        self.dismiss(None)


class TextScreen(ModalScreen[None]):
    """Lines to read (a why-not answer, the help); any of escape, enter, q closes it."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape,enter,q,w,question_mark", "close", "close")
    ]

    def __init__(self, title: str, lines: Sequence[str]) -> None:
        super().__init__()
        self.title_text = title
        self.lines = list(lines)

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog text"):
            yield Static(self.title_text, classes="dialog-title", markup=False)
            with VerticalScroll():
                yield Static("\n".join(self.lines), id="text-body", markup=False)
            yield Static("escape: close", classes="hint", markup=False)

    def action_close(self) -> None:
        self.dismiss(None)
