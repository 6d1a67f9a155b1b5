"""Models written in Python: a file that defines `build()` returning a `Model`.

Every command takes such a file where it takes a YAML model (`examples/conveyor.py`). The
file is the user's code, so what goes wrong in it is bad input, told with the file and the
line where it happened (and the lines of the file that called it), never a traceback of
seqplan's: seqplan's frames say nothing the user can act on.
"""

from __future__ import annotations

import runpy
import traceback
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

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
    namespace = _run(lambda: runpy.run_path(str(path), run_name="seqplan_model"), path, "")
    build = namespace.get("build")
    if not callable(build):
        raise ModelErrors.single(
            "a Python model file must define build(), returning the Model "
            "(see examples/conveyor.py)",
            Location(str(path), 1, 1),
        )
    model = _run(build, path, "build() failed: ")
    if not isinstance(model, Model):
        code = getattr(build, "__code__", None)
        line = code.co_firstlineno if code is not None else None  # at `def build`
        raise ModelErrors.single(
            f"build() returned {type(model).__name__}, not a Model",
            Location(str(path), line, 1 if line else None),
        )
    return model if model.source is not None else replace(model, source=str(path))


def _run(code: Callable[[], Any], path: Path, what: str) -> Any:
    """What `code` (the user's) returns; what it raises as `ModelErrors`, located in the file
    (`what` begins the message). Ctrl-C and the signals seqplan catches pass through."""
    try:
        return code()
    except ModelErrors:  # the model API's own errors, already located in the user's file
        raise
    except SyntaxError as error:  # the file (or a file it imports) is not valid Python
        raise ModelErrors.single(
            f"{what}{type(error).__name__}: {error.msg}", _syntax_location(error, path)
        ) from None
    except SystemExit as error:  # sys.exit() in the file would end seqplan with its code
        raise ModelErrors.single(
            f"{what}the file called sys.exit({error.code!r}); a model file must not exit",
            _user_frame(error, path)[0],
        ) from None
    except Exception as error:  # the user's code failed: tell where, in their file
        where, callers = _user_frame(error, path)
        raise ModelErrors.single(f"{what}{type(error).__name__}: {error}{callers}", where) from None


def _syntax_location(error: SyntaxError, path: Path) -> Location:
    file = error.filename if error.filename and Path(error.filename).is_file() else str(path)
    if error.lineno is None:
        return Location(file)
    line = (error.text or "").rstrip("\n") or None
    column = max(1, error.offset or 1)
    end = error.end_offset if error.end_lineno == error.lineno and error.end_offset else 0
    width = max(1, end - column)
    return Location(file, error.lineno, column, line, column if line else None, width)


def _user_frame(error: BaseException, path: Path) -> tuple[Location, str]:
    """The deepest line of the user's file in the error's traceback, and the lines of the
    file that led there (" (in helper(), called from build() at line 5)")."""
    found = Location(str(path))
    resolved = str(path.resolve())
    frames = [
        frame
        for frame in traceback.extract_tb(error.__traceback__)
        if frame.lineno is not None and str(Path(frame.filename).resolve()) == resolved
    ]
    if not frames:
        return found, ""
    deepest = frames[-1]
    line = (deepest.line or "").rstrip()
    found = Location(str(path), deepest.lineno, None, line or None, 1 if line else None)
    callers = [f"{f.name}() at line {f.lineno}" for f in reversed(frames[:-1]) if _named(f.name)]
    if not _named(deepest.name) or not callers:
        return found, ""
    return found, f" (in {deepest.name}(), called from {', from '.join(callers)})"


def _named(function: str) -> bool:
    return not function.startswith("<")  # not `<module>`, `<lambda>`, `<listcomp>`
