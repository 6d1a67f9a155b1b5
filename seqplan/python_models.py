"""Models written in Python: a file that defines `build()` returning a `Model`.

Every command takes such a file where it takes a YAML model (`examples/conveyor.py`). The
file is the user's code, so what goes wrong in it is bad input, told with the file and the
line where it happened, not a traceback of seqplan's.
"""

from __future__ import annotations

import runpy
import traceback
from dataclasses import replace
from pathlib import Path

from seqplan.errors import Location, ModelErrors
from seqplan.loader import load_model
from seqplan.model import Model


def load_any_model(path: str | Path) -> Model:
    """A YAML model file, or a Python file with `build()`; raises `ModelErrors`."""
    path = Path(path)
    if path.suffix != ".py":
        return load_model(path)
    if not path.is_file():
        raise ModelErrors.single("no such file", Location(str(path)))
    try:
        namespace = runpy.run_path(str(path), run_name="seqplan_model")
        build = namespace.get("build")
        if not callable(build):
            raise ModelErrors.single(
                "a Python model file must define build(), returning the Model "
                "(see examples/conveyor.py)",
                Location(str(path), 1, 1),
            )
        model = build()
    except ModelErrors:
        raise
    except Exception as error:  # the user's code failed: tell where, in their file
        raise ModelErrors.single(
            f"build() failed: {type(error).__name__}: {error}", _user_frame(error, path)
        ) from None
    if not isinstance(model, Model):
        raise ModelErrors.single(
            f"build() returned {type(model).__name__}, not a Model", Location(str(path))
        )
    return model if model.source is not None else replace(model, source=str(path))


def _user_frame(error: BaseException, path: Path) -> Location:
    """The deepest line of the user's file in the error's traceback."""
    found = Location(str(path))
    resolved = str(path.resolve())
    for frame in traceback.extract_tb(error.__traceback__):
        if str(Path(frame.filename).resolve()) == resolved and frame.lineno is not None:
            line = (frame.line or "").rstrip()
            found = Location(str(path), frame.lineno, None, line or None, 1 if line else None)
    return found
