"""The `seqplan` command line: one click group, one subcommand per job.

Exit codes are the same for every subcommand: 0 ok (a plan found, a property holds), 1 a
negative answer (no plan, a property violated), 2 bad input. Mistakes in a model are printed
as located messages on standard error, never as a traceback.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from functools import wraps
from pathlib import Path
from typing import Any, TypeVar

import click

from seqplan import __name__ as _package
from seqplan.describe import describe_model
from seqplan.errors import ModelErrors
from seqplan.loader import load_model
from seqplan.model import Model
from seqplan.tui.show import render_model

EXIT_OK = 0
EXIT_NEGATIVE = 1
EXIT_BAD_INPUT = 2

F = TypeVar("F", bound=Callable[..., Any])


def reports_bad_input(command: F) -> F:
    """Turn the errors a user can cause into messages and exit code 2."""

    @wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return command(*args, **kwargs)
        except ModelErrors as errors:
            click.echo(errors.render(), err=True)
            count = len(errors)
            click.echo(f"{count} error{'s' if count != 1 else ''}", err=True)
            sys.exit(EXIT_BAD_INPUT)

    return wrapper  # type: ignore[return-value]


def _load(path: str) -> Model:
    return load_model(Path(path))


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name=_package, prog_name="seqplan")
def cli() -> None:
    """seqplan: model an automation cell, then plan, check and run it."""


@cli.command()
@click.argument("model", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the model as JSON.")
@reports_bad_input
def show(model: str, as_json: bool) -> None:
    """Show a model: resources, variables, transitions, specifications, operations."""
    loaded = _load(model)
    if as_json:
        click.echo(json.dumps(describe_model(loaded), indent=2))
    else:
        render_model(loaded)


def main() -> None:
    cli(prog_name="seqplan")
