"""The NuSMV side of the backend: the loop that runs in a worker process of its own.

NuSMV keeps global state, is not thread safe and may call `exit()`: only this process
imports pynusmv. It serves one request at a time from a pipe (`seqplan.backends.nusmv.process`
starts it, kills it on cancel or timeout, and starts a new one on the next call). NuSMV
prints to file descriptors 1 and 2 from C, so both are sent to a file the parent reads back
when NuSMV dies with a message. Answers are plain data (lists, dicts of strings), never
pynusmv objects.
"""

from __future__ import annotations

import os
import sys
import traceback
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any

Step = tuple[dict[str, str], dict[str, str]]
"""(inputs taken, state reached); the first step of a path has no inputs."""


def serve(conn: Connection, log_path: str) -> None:
    """Answer requests until the pipe closes."""
    _die_with_parent()
    log = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    os.dup2(log, 1)
    os.dup2(log, 2)
    from pynusmv.init import init_nusmv

    init_nusmv()
    session = _Session()
    while True:
        try:
            request = conn.recv()
        except EOFError:
            return
        op, *args = request
        offset = os.lseek(log, 0, os.SEEK_END)
        try:
            handler: Callable[..., Any] = getattr(session, op)
            conn.send(("ok", handler(conn, *args)))
        except Exception as error:  # NuSMV's user errors and ours both go back as data
            said = _printed_since(log_path, offset)
            message = "; ".join(part for part in (_message(error), said) if part)
            conn.send(("error", type(error).__name__, message, traceback.format_exc()))


def _die_with_parent() -> None:
    """On Linux, the kernel kills this process when its parent dies (PR_SET_PDEATHSIG), so a
    long BMC run does not outlive a caller that was killed."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes
    import signal

    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return


def _printed_since(path: str, offset: int) -> str:
    """What NuSMV printed (to the log) while handling the request that failed."""
    with open(path, errors="replace") as file:
        file.seek(offset)
        lines = [line.strip() for line in file.read().splitlines()]
    return " / ".join(line for line in lines if line and not line.startswith("***"))[:2000]


def _message(error: Exception) -> str:
    parts = [str(error)]
    for attr in ("line", "token", "message"):
        value = getattr(error, attr, None)
        if value and str(value) not in parts[0]:
            parts.append(f"{attr}: {value}")
    errors = getattr(error, "errors", None)
    if errors:
        parts += [str(e) for e in errors]
    return "; ".join(p for p in parts if p)


class _Session:
    """The model loaded in this process and what was built for it."""

    def __init__(self) -> None:
        self.text: str | None = None
        self.bdd = False
        self.bmc = False

    def load(self, conn: Connection, text: str) -> int:
        """Read a model (kept if it is the one already loaded); the number of properties."""
        from pynusmv import glob
        from pynusmv.init import reset_nusmv

        if text != self.text:
            if self.text is not None:
                reset_nusmv()
            self.text, self.bdd, self.bmc = None, False, False
            glob.load_from_string(text)
            glob.flatten_hierarchy()
            glob.encode_variables()
            glob.build_flat_model()
            self.text = text
        return len(glob.prop_database())

    def _prop(self, name: str) -> Any:
        from pynusmv import glob

        for prop in glob.prop_database():
            if prop.name == name:
                return prop
        raise KeyError(f"no property named {name}")

    def _bdd_fsm(self) -> Any:
        from pynusmv import glob

        if not self.bdd:
            glob.build_model()
            self.bdd = True
        return glob.prop_database().master.bddFsm

    def _be_fsm(self) -> Any:
        from pynusmv import glob
        from pynusmv.bmc import glob as bmc_glob

        if not self.bmc:
            glob.build_boolean_model()
            bmc_glob.bmc_setup()
            self.bmc = True
        return bmc_glob.master_be_fsm()

    # BDD engines -------------------------------------------------------------------------

    def ctl(self, conn: Connection, name: str, witness: bool) -> tuple[bool, list[Step] | None]:
        """A CTL (or invariant, as AG) property by BDDs: a counterexample if it fails, with
        `witness` an example path from a start state if it holds."""
        from pynusmv import mc, prop

        fsm = self._bdd_fsm()
        found = self._prop(name)
        spec = found.expr
        if found.type == prop.propTypes["Invariant"]:
            spec = prop.ag(spec)
        starts = fsm.init
        if found.type != prop.propTypes["Invariant"]:
            starts = starts & fsm.fair_states  # fair CTL: unfair starts satisfy anything
        satisfying = mc.eval_ctl_spec(fsm, spec)
        bad = starts & ~satisfying
        if bad.is_false():
            if not witness or starts.is_false():
                return True, None
            path = mc.explain(fsm, fsm.pick_one_state(starts), spec)
            return True, _bdd_path(path)
        path = mc.explain(fsm, fsm.pick_one_state(bad), prop.not_(spec))
        return False, _bdd_path(path)

    def ltl(self, conn: Connection, name: str) -> tuple[bool, list[Step] | None]:
        """An LTL property by BDDs (NuSMV's tableau); a lasso if it fails."""
        from pynusmv import mc

        self._bdd_fsm()
        holds, explanation = mc.check_explain_ltl_spec(self._prop(name).expr)
        if holds:
            return True, None
        states, inputs = explanation[0::2], explanation[1::2]
        path: list[Step] = [({}, dict(states[0]))]
        path += [(dict(i), dict(s)) for i, s in zip(inputs, states[1:], strict=True)]
        return False, path

    # SAT engine (bounded) ------------------------------------------------------------------

    def ltl_bmc(
        self, conn: Connection, name: str, bound: int, loops: bool, formula: str = ""
    ) -> tuple[int, list[Step] | None, int | None]:
        """The shortest counterexample up to `bound` (with `loops`: lassos too) to the
        property `name`, or to `formula` (LTL text over the loaded module), reporting each
        length proven free of one: (length, path, loop start) or (bound, None, None)."""
        from pynusmv.bmc import utils as bmc_utils
        from pynusmv.bmc.ltlspec import generate_ltl_problem
        from pynusmv.sat import Polarity, SatSolverFactory, SatSolverResult

        fsm = self._be_fsm()
        if formula:
            from pynusmv.node import Node
            from pynusmv.parser import parse_ltl_spec

            expr = Node.from_ptr(parse_ltl_spec(formula))
        else:
            expr = self._prop(name).expr
        loop = bmc_utils.all_loopbacks() if loops else bmc_utils.no_loopback()
        for k in range(bound + 1):
            problem = generate_ltl_problem(fsm, expr, bound=k, loop=loop)
            cnf = problem.inline(True).to_cnf()
            solver = SatSolverFactory.create()
            solver += cnf
            solver.polarity(cnf, Polarity.POSITIVE)
            if solver.solve() == SatSolverResult.SATISFIABLE:
                trace = bmc_utils.generate_counter_example(fsm, problem, solver, k, name)
                return k, *_bmc_path(trace)
            conn.send(("progress", k))
        return bound, None, None


def _bdd_path(path: tuple[Any, ...]) -> list[Step]:
    steps: list[Step] = [({}, path[0].get_str_values())]
    for index in range(1, len(path), 2):
        steps.append((path[index].get_str_values(), path[index + 1].get_str_values()))
    return steps


def _bmc_path(trace: Any) -> tuple[list[Step], int | None]:
    steps: list[Step] = []
    loop = None
    inputs = {str(s) for s in trace.input_vars}
    for index, step in enumerate(trace):
        values = {str(symbol): str(value) for symbol, value in step}
        taken = {k: v for k, v in values.items() if k in inputs}
        state = {k: v for k, v in values.items() if k not in inputs}
        if step.is_loopback and loop is None:
            loop = index
        steps.append((taken, state))
    return steps, loop


if __name__ == "__main__":
    serve(Connection(int(sys.argv[1])), sys.argv[2])
