"""plant2d layouts (issue 11): read against their model, every mistake located (file, line,
column) — a bad key, a binding to a variable the model lacks, a signal whose kind or domain
does not match its variable, a served resource with variables nobody serves — and never a
traceback, whatever a mutation makes of the file (the scripts' fuzz test, on layouts); the
plant checks the model again when it starts, and so do its fault scripts."""

from __future__ import annotations

import functools
import os
import random
from pathlib import Path

import pytest
from mutator import finding, mutate_text
from plant2d_runs import ASSEMBLY, ROBOT, cell

from seqplan import Model, ModelErrors, load_model
from seqplan.errors import ModelError
from seqplan.plant2d.drivers import Plant2D
from seqplan.plant2d.faults import load_plant_faults_text
from seqplan.plant2d.layout import check_model, default_layout_path, load_layout_text

LAYOUT = ROBOT.with_name("conveyor_robot.plant2d.yaml").read_text(encoding="utf-8")


@functools.cache
def robot_model() -> Model:
    return load_model(ROBOT)


def errors_of(text: str) -> list[ModelError]:
    with pytest.raises(ModelErrors) as caught:
        load_layout_text(text, robot_model(), "cell.plant2d.yaml")
    return list(caught.value)


def line_of(text: str, needle: str) -> int:
    return next(k for k, line in enumerate(text.splitlines(), 1) if needle in line)


def test_the_default_layout_is_the_model_file_with_plant2d_before_yaml() -> None:
    assert default_layout_path("examples/cell.yaml") == Path("examples/cell.plant2d.yaml")


def test_both_example_layouts_serve_every_variable_the_plant_must() -> None:
    for path in (ROBOT, ASSEMBLY):
        model, layout = cell(path)
        served = set(layout.by_variable)
        for resource in model.resources:
            for variable in resource.variables:
                measured_or_goal = variable.kind.value in ("measured", "goal")
                assert (variable.name in served) == measured_or_goal, variable.name


def test_an_unknown_section_and_key_are_located_at_their_keys() -> None:
    text = LAYOUT.replace("belts:", "belt_s:").replace("speed: 0.5,", "sped: 0.5,")
    found = errors_of(text)
    messages = [e.message for e in found]
    assert any(m.startswith("unknown section 'belt_s'") for m in messages), messages
    first = next(e for e in found if "belt_s" in e.message)
    assert first.location is not None and first.location.line == line_of(text, "belt_s:")
    assert first.location.column == 1


def test_a_binding_to_a_variable_the_model_lacks_names_it_where_it_stands() -> None:
    text = LAYOUT.replace("sees: conveyor.s2", "sees: conveyor.s3")
    found = errors_of(text)
    (error,) = [e for e in found if "'conveyor.s3' is not one" in e.message]
    rest = [e for e in found if e is not error]
    assert error.location is not None and error.location.line == line_of(text, "conveyor.s3")
    assert (
        error.location.column == text.splitlines()[error.location.line - 1].index("conveyor.s3") + 1
    )
    assert any("not conveyor.s2" in e.message for e in rest)  # and the eye it no longer serves


def test_a_pose_the_model_lacks_is_a_domain_mismatch_at_the_binding() -> None:
    text = LAYOUT.replace("bin: [2.5, 0.9]}", "tray: [2.5, 0.9]}")
    messages = [e.message for e in errors_of(text)]
    assert (
        "robot.target takes the values {home, conveyor, tray}; robot.ref is {home, conveyor, bin}"
        in messages
    )
    assert any(m.startswith("robot.pose takes the values") for m in messages)


def test_a_measured_variable_bound_to_a_command_is_refused() -> None:
    text = LAYOUT.replace("motor: conveyor.motor", "motor: conveyor.s1").replace(
        "sees: conveyor.s1", "sees: conveyor.motor"
    )
    messages = [e.message for e in errors_of(text)]
    assert (
        "belt.motor commands the world: it serves a goal variable, and conveyor.s1 is measured"
        in messages
    )
    assert (
        "eye_start.sees measures the world: it serves a measured variable, and "
        "conveyor.motor is goal" in messages
    )


def test_what_a_served_resource_lacks_and_an_unserved_resource_are_named() -> None:
    text = LAYOUT.replace("    holding: robot.holding\n", "")
    text = text[: text.index("cameras:")]
    messages = [e.message for e in errors_of(text)]
    assert "the layout serves resource robot but not robot.holding" in messages
    assert (
        "the layout serves no variable of resource camera (it needs camera.color, camera.snap)"
        in messages
    )


def test_the_plant_checks_the_model_it_is_given_against_its_layout() -> None:
    _, layout = cell(ROBOT)
    other = load_model(ROBOT.with_name("conveyor.yaml"))
    with pytest.raises(ModelErrors) as caught:
        Plant2D(other, layout)
    messages = [e.message for e in caught.value]
    assert "the model has no variable robot.ref" in messages
    assert all(e.location is not None and e.location.line for e in caught.value)
    check_model(layout, robot_model())  # the model it was read for passes


def test_a_fault_script_names_what_the_layout_has() -> None:
    model, layout = cell(ROBOT)
    text = (
        "faults:\n  - {at: 1s, lift: p9}\n  - {at: 2s, jam: belt, for: 1s, by: 2s}\n"
        "  - {at: 1s, drop: conveyor.arrive}\n"
    )
    with pytest.raises(ModelErrors) as caught:
        load_plant_faults_text(text, model, layout, "f.yaml")
    found = {
        (e.location.line, e.message.split(";")[0])
        for e in caught.value
        if e.location and e.location.line
    }
    assert (2, "`lift:` names one of: p1") in found
    assert any(line == 3 and "unknown key 'by'" in message for line, message in found)
    assert any(line == 4 and "unknown key 'drop'" in message for line, message in found)
    script = load_plant_faults_text(
        "faults:\n  - {when: conveyor.between, stick: {conveyor.s2: true}, for: 2s}\n",
        model,
        layout,
    )
    (fault,) = script.faults
    assert (
        fault.action == "stick" and fault.values == {"conveyor.s2": True} and fault.seconds == 2.0
    )


FUZZ_CASES = int(os.environ.get("SEQPLAN_FUZZ_CASES", "150"))
FUZZ_SEED = int(os.environ.get("SEQPLAN_FUZZ_SEED", "11"))
CORPUS = [
    (ROBOT, ROBOT.with_name("conveyor_robot.plant2d.yaml")),
    (ASSEMBLY, ASSEMBLY.with_name("assembly_cell.plant2d.yaml")),
]


def test_mutated_layouts_never_crash_and_every_error_is_located(tmp_path: Path) -> None:
    models = {path: cell(path)[0] for path, _ in CORPUS}
    texts = {path: layout.read_text(encoding="utf-8") for path, layout in CORPUS}
    failures: list[str] = []
    for seed in range(FUZZ_SEED * 1_000_000, FUZZ_SEED * 1_000_000 + FUZZ_CASES):
        rng = random.Random(seed)
        model_path, _ = rng.choice(CORPUS)
        text = mutate_text(rng, texts[model_path])
        read = functools.partial(load_layout_text, text, models[model_path], "fuzz.yaml")
        found = finding(read, 5.0)
        if found is None:
            try:  # a layout that reads must also build its world
                Plant2D(models[model_path], read())
            except ModelErrors:
                pass
            except Exception as error:
                found = f"the world crashed: {error!r}"
        if found is not None:
            case = tmp_path / f"case-{seed}.yaml"
            case.write_text(text, encoding="utf-8", errors="surrogatepass")
            failures.append(f"seed {seed} ({model_path.name}, saved as {case}):\n{found}")
    assert not failures, f"{len(failures)} of {FUZZ_CASES} cases failed\n" + "\n".join(failures[:5])


def test_names_one_component_gives_of_another_must_exist() -> None:
    model, _ = cell(ASSEMBLY)
    text = ASSEMBLY.with_name("assembly_cell.plant2d.yaml").read_text(encoding="utf-8")
    text = text.replace("stand: stand_a,", "stand: stand_c,").replace(
        "tighten: [b4, b5, b6]", "tighten: [b4, b5, b7]"
    )
    with pytest.raises(ModelErrors) as caught:
        load_layout_text(text, model, "cell.plant2d.yaml")
    messages = {e.path: e.message for e in caught.value}
    assert messages["tools.nutrunner.stand"] == (
        "no stand 'stand_c' (the layout's: gstand, stand_a, stand_b)"
    )
    assert messages["operator.bolts_right"] == "no bolt 'b7' on an engine"


def test_a_key_that_is_not_a_name_is_located_at_its_mapping() -> None:
    text = LAYOUT.replace("    poses: {home:", "    poses: {null: [1, 1], home:")
    (error,) = errors_of(text)
    assert error.message == "a key is a name, not None"
    assert error.location is not None and error.location.line == line_of(text, "poses: {null")


PLANT_FAULTS = {
    ROBOT: (
        "faults:\n"
        '  - {when: "conveyor.between", lift: p1}\n'
        "  - {at: 2s, jam: belt, for: 3s}\n"
        "  - {at: 1s, stick: {conveyor.s2: false}, for: 10s}\n"
        "  - {at: 3s, disconnect: camera, for: 6s}\n"
        "  - {at: 5s, freeze: robot}\n"
        "  - {at: 0s, drop_tool: robot}\n"
    ),
    ASSEMBLY: (
        "faults:\n"
        '  - {when: "frame.at == carried", drop_tool: robot}\n'
        "  - {at: 1s, drop_tool: gripper}\n"
        '  - {when: "robot.moving", block: robot, for: 8s}\n'
        '  - {when: "engine.bolts_in", work: bolts_right}\n'
    ),
}
"""Every action of a plant2d fault script, on the two example cells."""


def test_mutated_plant_fault_scripts_never_crash_and_every_error_is_located(
    tmp_path: Path,
) -> None:
    for path, text in PLANT_FAULTS.items():  # the corpus reads cleanly
        load_plant_faults_text(text, *cell(path), "f.yaml")
    failures: list[str] = []
    for seed in range(FUZZ_SEED * 1_000_000, FUZZ_SEED * 1_000_000 + FUZZ_CASES):
        rng = random.Random(seed)
        path = rng.choice(sorted(PLANT_FAULTS))
        text = mutate_text(rng, PLANT_FAULTS[path])
        model, layout = cell(path)
        found = finding(
            functools.partial(load_plant_faults_text, text, model, layout, "fuzz.yaml"), 5.0
        )
        if found is not None:
            case = tmp_path / f"faults-{seed}.yaml"
            case.write_text(text, encoding="utf-8", errors="surrogatepass")
            failures.append(f"seed {seed} ({path.name}, saved as {case}):\n{found}")
    assert not failures, f"{len(failures)} of {FUZZ_CASES} cases failed\n" + "\n".join(failures[:5])
