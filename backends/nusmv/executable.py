"""A `NuSMV` or `nuXmv` executable as a backend (`--backend nuxmv`), for users who have one.

The same SMV text as the pynusmv backend, run by the executable with a command script, one
process per question (a budget or a cancelled `CancelToken` is a kill). Verdicts are read
from the lines NuSMV prints (`-- specification ... is true`), paths from its XML trace
plugin (`show_traces -p 4`), so nuXmv's engines answer in the same terms as everything else.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

from seqplan import no_plan, scratch
from seqplan.backends.nusmv.messages import explain_error
from seqplan.backends.nusmv.planner import bmc_result, judged_plan
from seqplan.backends.nusmv.process import NusmvUserError
from seqplan.backends.nusmv.traces import RawStep, close_loop, shortest_lasso, to_lasso
from seqplan.backends.smv.generate import SmvModel, check_model, plan_model
from seqplan.model import Model, Property, PropertyKind
from seqplan.planning import (
    PlanningProblem,
    PlanResult,
    PlanStatus,
)
from seqplan.protocols import BackendError, CancelToken, CheckResult, Verdict
from seqplan.system import System

EXECUTABLES = ("nuXmv", "NuSMV")

HOW_TO_GET_ONE = (
    "no nuXmv or NuSMV executable found on PATH. `make setup` builds NuSMV 2.5.4 into"
    " .venv/bin (activate the venv or add it to PATH); nuXmv is free for non-commercial use"
    " from https://nuxmv.fbk.eu (put `nuXmv` on PATH)"
)


def find_executable() -> str | None:
    """nuXmv first (more engines), then NuSMV: on PATH, then beside this Python."""
    for name in EXECUTABLES:
        found = shutil.which(name)
        if found:
            return found
    for name in EXECUTABLES:
        beside = Path(sys.executable).parent / name
        if beside.is_file() and os.access(beside, os.X_OK):
            return str(beside)
    return None


@dataclass(frozen=True)
class Answer:
    holds: bool | None
    """True, False, or None when the output says neither (a bounded search found nothing)."""
    steps: list[RawStep] | None
    loop_start: int | None
    output: str
    bound: int = 0
    """For bounded searches: the largest bound reported free of counterexamples."""


_VERDICT = re.compile(r"^-- (specification|invariant) .* is (true|false)\s*$", re.MULTILINE)
_NO_CEX = re.compile(r"^-- no counterexample found with bound (\d+)", re.MULTILINE)


class NusmvExecutable:
    def __init__(self, path: str | None = None) -> None:
        found = path or find_executable()
        if found is None:
            raise BackendError(HOW_TO_GET_ONE)
        self.path = found
        self.name = Path(found).name
        self.busy = threading.Event()
        """Set while an executable runs (tests wait on it before they cancel)."""

    def ask_about(
        self,
        model: Model,
        smv: SmvModel,
        build: str,
        command: str,
        budget: float,
        cancel: CancelToken | None = None,
    ) -> Answer:
        """`ask`, with NuSMV's complaints told in the model's names."""
        try:
            return self.ask(smv.text, build, command, budget, cancel)
        except NusmvUserError as error:
            raise NusmvUserError(error.kind, explain_error(smv, model, error.message)) from None

    def ask(
        self,
        smv_text: str,
        build: str,
        command: str,
        budget: float,
        cancel: CancelToken | None = None,
    ) -> Answer:
        """Load the model, `build` (`go` or `go_bmc`), run one check command, and read the
        verdict and the trace it left. `TimeoutError` when the budget ran out or `cancel`
        was cancelled."""
        with tempfile.TemporaryDirectory(prefix="smv-", dir=scratch.folder()) as folder:
            model = Path(folder, "model.smv")
            model.write_text(smv_text)
            trace = Path(folder, "trace.xml")
            script = Path(folder, "commands")
            script.write_text(
                "\n".join(
                    [
                        f"read_model -i {model}",
                        build,
                        command,
                        f"show_traces -p 4 -o {trace}",
                        "quit",
                        "",
                    ]
                )
            )
            output = self._run([self.path, "-source", str(script)], folder, budget, cancel)
            _raise_on_error(output, model)
            steps, loop = parse_xml_trace(trace.read_text()) if trace.exists() else (None, None)
        verdicts = _VERDICT.findall(output)
        holds = None if not verdicts else verdicts[-1][1] == "true"
        bounds = [int(b) for b in _NO_CEX.findall(output)]
        return Answer(holds, steps, loop, output, max(bounds, default=0))

    def _run(
        self, command: list[str], folder: str, budget: float, cancel: CancelToken | None
    ) -> str:
        """What the executable printed; `TimeoutError` when it ran out of time or was
        cancelled (it is killed either way)."""
        token = cancel or CancelToken()
        if token.cancelled:
            raise TimeoutError(f"{self.name} was cancelled")
        process = scratch.popen(
            command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=folder
        )
        forget = token.on_cancel(process.kill)  # at once if the token was cancelled meanwhile
        self.busy.set()
        try:
            out, err = process.communicate(timeout=budget)  # apart: NuSMV interleaves them
        except subprocess.TimeoutExpired as error:
            raise TimeoutError(f"{self.name} ran out of time ({budget:.1f} s)") from error
        finally:  # also on a signal (an exception here): the executable never outlives it
            forget()  # a late cancel must not reach the next process
            scratch.release(process)
            self.busy.clear()
        if token.cancelled:
            raise TimeoutError(f"{self.name} was cancelled")
        return str(out) + str(err)


def _raise_on_error(output: str, model: Path) -> None:
    """NuSMV's own complaints about the model (a parse or type error) as a BackendError."""
    lines = [line for line in output.splitlines() if str(model) in line or "rror" in line]
    if any(re.search(r"error|cannot|undefined", line, re.IGNORECASE) for line in lines):
        said = " / ".join(line.strip() for line in lines[:6])
        raise BackendError(
            f"NuSMV rejected the generated model: {said.replace(str(model), 'model.smv')}"
        )


def parse_xml_trace(text: str) -> tuple[list[RawStep], int | None]:
    """NuSMV's XML trace (plugin 4): steps of (inputs, state) and the loop, if any."""
    root = ElementTree.fromstring(text)
    states: list[dict[str, str]] = []
    inputs: list[dict[str, str]] = []
    for node in root.iter("node"):
        for child in node:
            values = {v.get("variable", ""): (v.text or "").strip() for v in child.iter("value")}
            if child.tag == "state":
                states.append(values)
            elif child.tag == "input":
                inputs.append(values)
    steps: list[RawStep] = []
    for index, state in enumerate(states):
        steps.append((inputs[index - 1] if index and index - 1 < len(inputs) else {}, state))
    # NuSMV writes every state the last one may loop back to: "<loops> 2 ,4 </loops>"
    loops = [int(x) for e in root.iter("loops") for x in re.findall(r"\d+", e.text or "")]
    loop_start = loops[0] - 1 if loops else None
    return steps, loop_start


class ExecutableChecker:
    """Checks properties with the executable: BDDs (`go`), or BMC for LTL (`go_bmc`)."""

    def __init__(self, model: Model, executable: NusmvExecutable | None = None) -> None:
        self.model = model
        self.system = System(model, spontaneous=True)
        self.executable = executable or NusmvExecutable()
        self.name = self.executable.name

    def check(
        self, prop: Property, *, engine: str = "bdd", bound: int = 30, budget: float = 10.0
    ) -> CheckResult:
        started = time.monotonic()
        fair = prop.kind is not PropertyKind.INVAR
        smv = check_model(self.model, (prop,), from_any=prop.from_any, fair=fair)
        ident = dict(smv.specs)[prop.name]
        bmc = engine == "bmc" and prop.kind is PropertyKind.LTL
        if bmc:
            build, command = "go_bmc", f"check_ltlspec_bmc -k {bound} -P {ident}"
        else:
            verb = {"ctl": "check_ctlspec", "ltl": "check_ltlspec", "invar": "check_invar"}
            build, command = "go", f"{verb[prop.kind.value]} -P {ident}"
        try:
            answer = self.executable.ask_about(self.model, smv, build, command, budget)
        except TimeoutError:
            return CheckResult(Verdict.UNKNOWN, time.monotonic() - started, 0, method=engine)
        return _verdict(self.system, smv, answer, started, "bmc" if bmc else "bdd", prop)

    def deadlocks(self, *, from_any: bool = False, budget: float = 10.0) -> CheckResult:
        started = time.monotonic()
        smv = check_model(
            self.model, (), from_any=from_any, fair=False, deadlock_spec="_no_deadlock"
        )
        try:
            command = "check_invar -P _no_deadlock"
            answer = self.executable.ask_about(self.model, smv, "go", command, budget)
        except TimeoutError:
            return CheckResult(Verdict.UNKNOWN, time.monotonic() - started, 0, method="bdd")
        return _verdict(self.system, smv, answer, started, "bdd")


def _verdict(
    system: System,
    smv: SmvModel,
    answer: Answer,
    started: float,
    method: str,
    prop: Property | None = None,
) -> CheckResult:
    seconds = time.monotonic() - started
    if answer.holds is None:
        if method == "bmc":
            return CheckResult(Verdict.UNKNOWN, seconds, answer.bound, method=method)
        raise BackendError(f"no verdict in the output of NuSMV: {answer.output[-400:]}")
    if answer.holds or answer.steps is None:
        verdict = Verdict.HOLDS if answer.holds else Verdict.VIOLATED
        return CheckResult(verdict, seconds, 0, method=method)
    lasso = close_loop(system, to_lasso(smv, answer.steps, loops=False), answer.loop_start)
    if prop is not None and prop.kind is PropertyKind.LTL and prop.formula is not None:
        lasso = shortest_lasso(lasso, prop.formula, system.model.fairness)
    return CheckResult(
        Verdict.VIOLATED,
        seconds,
        len(lasso.plan.steps),
        lasso.plan,
        method,
        lasso.loop_start,
    )


class ExecutablePlanner:
    """Plans with the executable's BMC (`check_ltlspec_bmc`, no loops): shortest plans.

    One process per call, so there is nothing to prepare and nothing to close."""

    def __init__(self, model: Model, executable: NusmvExecutable | None = None) -> None:
        self.model = model
        self.system = System(model)
        self.executable = executable or NusmvExecutable()
        self.name = self.executable.name

    def prepare(self) -> None:
        pass

    def close(self) -> None:
        pass

    def plan(self, problem: PlanningProblem, cancel: CancelToken | None = None) -> PlanResult:
        started = time.monotonic()
        if cancel is not None and cancel.cancelled:
            reason = f"{self.name} was cancelled"
            return bmc_result(PlanStatus.UNKNOWN, problem, 0, started, self.name, reason)
        impossible = no_plan.impossible(self.system, problem)  # found without NuSMV
        if impossible:
            return bmc_result(PlanStatus.NO_PLAN, problem, 0, started, self.name, impossible)
        smv = plan_model(self.model, problem)
        command = f"check_ltlspec_bmc -k {problem.max_steps} -l X -P {smv.specs[0][1]}"
        try:
            answer = self.executable.ask_about(
                self.model, smv, "go_bmc", command, problem.budget, cancel
            )
        except TimeoutError as error:
            return bmc_result(PlanStatus.UNKNOWN, problem, 0, started, self.name, str(error))
        if answer.holds is False and answer.steps is not None:
            plan = judged_plan(self.system, problem, smv, answer.steps, self.name)
            return bmc_result(
                PlanStatus.FOUND, problem, len(plan.steps), started, self.name, plan=plan
            )
        refuted = f"no plan of at most {problem.max_steps} steps"
        reason = no_plan.beyond_the_bound(self.system, problem, refuted, started + problem.budget)
        return bmc_result(
            PlanStatus.NO_PLAN, problem, problem.max_steps, started, self.name, reason
        )
