"""Bad models: every mistake a user makes is reported with its message, document path, line,
column and (inside expressions) the width of the carets — never as a traceback.

Each test writes a small YAML file and loads it; line and column numbers are 1-based and refer
to the text as written in the test (line 1 is the line after the opening quotes).
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from seqplan import ModelError, ModelErrors, load_model, load_model_text
from seqplan.errors import MAX_ERRORS

SEQPLAN = Path(sys.executable).parent / "seqplan"


def write(tmp_path: Path, text: str, name: str = "bad.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def load_errors(tmp_path: Path, text: str, name: str = "bad.yaml") -> list[ModelError]:
    """Write `text` (dedented) to a file, load it and return the errors it raised."""
    return errors_of(write(tmp_path, text, name))


def errors_of(path: Path) -> list[ModelError]:
    with pytest.raises(ModelErrors) as raised:
        load_model(path)
    errors = list(raised.value)
    assert errors, "ModelErrors without any error"
    return errors


def only(errors: list[ModelError]) -> ModelError:
    assert len(errors) == 1, "\n".join(e.render() for e in errors)
    return errors[0]


def check(
    error: ModelError,
    *,
    path: str,
    line: int | None,
    column: int | None,
    message: str | None = None,
    contains: tuple[str, ...] = (),
    width: int | None = None,
) -> None:
    """Assert where an error is and what it says (all of it, or distinctive parts)."""
    loc = error.location
    assert loc is not None, error.render()
    assert error.path == path, error.render()
    assert (loc.line, loc.column) == (line, column), error.render()
    if message is not None:
        assert error.message == message, error.render()
    for part in contains:
        assert part in error.message, error.render()
    if width is not None:
        assert loc.width == width, error.render()
    assert "Traceback" not in error.render()


ROBOT = """\
    model: m
    resources:
      robot:
        goal: {ref: "{home, bin} = home", grip: bool = false}
        measured: {pos: bool = false}
        estimated: {level: "0..10 = 0"}
        controlled:
          go: %s
"""
"""A resource whose one controlled transition is the test's text; it sits on line 8."""


def robot_errors(tmp_path: Path, body: str) -> list[ModelError]:
    return load_errors(tmp_path, ROBOT % body)


OPERATIONS = """\
    model: m
    resources:
      robot:
        goal: {ref: bool = false}
    decisions:
      product: "{a, b, c} = a"
    operations:
      move: {pre: "product == a", goal: "robot.ref", effects: "product := b"}
      place: {pre: "product == b", goal: "!robot.ref", effects: "product := c"}
"""
"""Two operations; tests append sections from line 10 on."""


# unknown names -----------------------------------------------------------------------------


def test_unknown_bare_variable_in_guard(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          conveyor:
            measured: {s1: bool = true, s2: bool = false}
            goal: {motor: bool = false}
            controlled:
              start: "!motor && s3 / motor := true"
        """,
    )
    check(
        only(errors),
        path="resources.conveyor.controlled.start",
        line=7,
        column=25,
        width=2,
        message="unknown variable 's3' (no conveyor.s3 and no decision variable s3) in the guard",
    )


def test_unknown_dotted_variable_in_guard(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          conveyor:
            measured: {s1: bool = true, s2: bool = false}
            goal: {motor: bool = false}
            controlled:
              start: "!motor && conveyor.s3 / motor := true"
        """,
    )
    check(
        only(errors),
        path="resources.conveyor.controlled.start",
        line=7,
        column=25,
        width=11,
        message="unknown variable 'conveyor.s3' in the guard",
    )


def test_unknown_variable_in_unquoted_expression_has_exact_column(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, "grip && s3 / grip := false")
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=19,
        width=2,
        contains=("unknown variable 's3'",),
    )


def test_model_spec_with_bare_resource_variable_hints_full_name(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          conveyor:
            goal: {motor: bool = false}
        specs:
          off: "!motor"
        """,
    )
    check(
        only(errors),
        path="specs.off",
        line=6,
        column=10,
        width=5,
        message="unknown variable 'motor' (outside a resource write the full name:"
        " conveyor.motor) in the specification",
    )


def test_model_transition_with_bare_resource_variable(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            measured: {pos: bool = false}
        decisions:
          done: bool = false
        automatic:
          finish: "pos && !done / done := true"
        """,
    )
    check(
        only(errors),
        path="automatic.finish",
        line=8,
        column=12,
        width=3,
        contains=("unknown variable 'pos'", "write the full name: robot.pos"),
    )


def test_unknown_variable_as_action_target(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"/ foo := true"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=14,
        width=3,
        message="unknown variable 'foo' (no robot.foo and no decision variable foo) in the actions",
    )


# domains and values ------------------------------------------------------------------------


def test_enum_initial_value_outside_domain(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: "{home, conveyor, bin} = halfway"}
        """,
    )
    check(
        only(errors),
        path="resources.robot.goal.ref",
        line=4,
        column=42,
        width=7,
        message="value 'halfway' is not in the domain {home, conveyor, bin}",
    )


def test_enum_value_outside_domain_in_comparison(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"ref == halfway / ref := bin"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=19,
        width=7,
        message="'halfway' is neither a variable nor a value of robot.ref's domain {home, bin}"
        " in the guard",
    )


def test_enum_value_outside_domain_in_assignment(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"/ ref := halfway"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=21,
        width=7,
        contains=("'halfway' is neither a variable nor a value of robot.ref's domain",),
    )


def test_range_initial_outside_range(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          tank:
            estimated: {level: "0..10 = 11"}
        """,
    )
    check(
        only(errors),
        path="resources.tank.estimated.level",
        line=4,
        column=33,
        width=2,
        message="value '11' is not in the domain 0..10",
    )


def test_long_form_initial_outside_domain(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal:
              ref: {domain: [a, b], initial: c}
        """,
    )
    check(
        only(errors),
        path="resources.robot.goal.ref",
        line=5,
        column=38,
        message="value 'c' is not in the domain {a, b}",
    )


def test_assigning_out_of_range_constant(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"level < 10 / level := 12"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=34,
        width=2,
        message="value 12 is not in the domain 0..10 of robot.level in the actions",
    )


def test_comparing_with_out_of_range_constant(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"level == 11 / level := 0"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=21,
        width=2,
        message="value 11 is not in the domain 0..10 of robot.level in the guard",
    )


def test_assigning_negative_constant_is_a_range_error(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"/ level := -1"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=23,
        width=2,
        message="value -1 is not in the domain 0..10 of robot.level in the actions",
    )


def test_repeated_enum_value_and_empty_range(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: "{a, b, a} = a", n: "5..1 = 5"}
        """,
    )
    assert len(errors) == 2
    check(
        errors[0],
        path="resources.robot.goal.ref",
        line=4,
        column=30,
        message="the domain {a, b, a} lists a more than once",
    )
    check(
        errors[1],
        path="resources.robot.goal.n",
        line=4,
        column=45,
        message="the range 5..1 is empty: write LOW..HIGH with LOW <= HIGH",
    )


# types -------------------------------------------------------------------------------------


def test_comparing_bool_with_enum(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"grip == ref / grip := true"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=12,
        width=11,
        message="cannot compare robot.grip (bool) with robot.ref ({home, bin}) in the guard",
    )


def test_comparing_enum_with_another_enum(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: "{home, bin} = home", mode: "{auto, manual} = auto"}
            controlled:
              go: "ref == mode / ref := bin"
        """,
    )
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=6,
        column=12,
        width=11,
        message="cannot compare robot.ref ({home, bin}) with robot.mode ({auto, manual})"
        " in the guard",
    )


def test_comparing_enum_with_integer(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"ref == 3 / ref := bin"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=12,
        width=8,
        message="cannot compare robot.ref ({home, bin}) with 3 (integer) in the guard",
    )


def test_order_comparison_on_enum(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"ref < bin / ref := bin"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=12,
        width=9,
        message="'<' compares integers, but robot.ref is {home, bin} in the guard",
    )


def test_bare_enum_variable_used_as_boolean(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"!ref / ref := bin"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=13,
        width=3,
        message="robot.ref is not a boolean but has the domain {home, bin} in the guard;"
        " compare it, for example robot.ref == home",
    )


def test_enum_specification_used_as_boolean(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: "{home, bin} = home"}
        specs:
          s: "robot.ref"
        """,
    )
    check(
        only(errors),
        path="specs.s",
        line=6,
        column=7,
        width=9,
        contains=("robot.ref is not a boolean", "robot.ref == home"),
    )


def test_integer_expression_used_as_boolean(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"level + 1 / level := 0"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=12,
        width=9,
        contains=("robot.level + 1 is an integer, not a boolean",),
    )


def test_assigning_bool_to_enum(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"/ ref := grip"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=21,
        width=4,
        message="cannot assign robot.grip (bool) to robot.ref ({home, bin}) in the actions",
    )


def test_ambiguous_bare_name(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: "{home, bin} = home", home: bool = false}
            controlled:
              go: "ref == home / ref := bin"
        """,
    )
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=6,
        column=19,
        width=4,
        contains=("'home' is ambiguous: the variable robot.home and a value of {home, bin}",),
    )


# duplicates --------------------------------------------------------------------------------


def test_duplicate_variable_across_sections(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            measured: {pos: bool = false}
            goal: {pos: bool = false}
        """,
    )
    check(
        only(errors),
        path="resources.robot.goal.pos",
        line=5,
        column=12,
        width=3,
        message="duplicate variable 'robot.pos' (first declared at line 4)",
    )


def test_duplicate_transition_across_controlled_and_effects(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            measured: {pos: bool = false}
            goal: {ref: bool = false}
            controlled:
              move: "!ref / ref := true"
            effects:
              move: "ref && !pos / pos := true"
        """,
    )
    check(
        only(errors),
        path="resources.robot.effects.move",
        line=9,
        column=7,
        width=4,
        message="duplicate transition 'robot.move' (first declared at line 7)",
    )


def test_duplicate_yaml_key(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: bool = false}
            controlled:
              move: "!ref / ref := true"
              move: "ref / ref := false"
        """,
    )
    check(
        only(errors),
        path="resources.robot.controlled.move",
        line=7,
        column=7,
        width=4,
        message="duplicate key 'move' (first written at line 6); every name may appear once"
        " in its section",
    )


def test_action_writing_a_variable_twice(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"/ grip := true, grip := false"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=28,
        width=4,
        message="robot.grip is written twice in the actions",
    )


# YAML misreading expressions ---------------------------------------------------------------


def test_unquoted_bang_is_a_yaml_tag(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, "!grip / grip := true")
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=11,
        width=20,
        contains=(
            "quote it: YAML reads an unquoted '!' at the start as a tag, not as negation",
            "write '!grip / grip := true'",
        ),
    )


def test_unquoted_bang_before_and_suggests_the_text_as_written(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, "!grip && ref == home / grip := true")
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=11,
        contains=("write '!grip && ref == home / grip := true'",),
    )


def test_unquoted_brace_declaration_is_a_yaml_error_with_a_hint(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal:
              ref: {home, bin} = home
        """,
    )
    check(
        only(errors),
        path="",
        line=5,
        column=24,
        contains=(
            "not valid YAML",
            'a variable declaration with a domain in braces must be quoted: "{a, b} = a"',
        ),
    )


def test_unquoted_list_as_declaration(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: [a, b]}
        """,
    )
    check(
        only(errors),
        path="resources.robot.goal.ref",
        line=4,
        column=17,
        contains=("found a list; quote it: YAML reads an unquoted '[' at the start as a list",),
    )


def test_tab_indentation(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("model: m\nresources:\n  robot:\n\tgoal: {ref: bool = false}\n")
    check(
        only(errors_of(path)),
        path="",
        line=4,
        column=1,
        contains=("not valid YAML", "YAML does not allow tabs for indentation"),
    )


# syntax mistakes people make ---------------------------------------------------------------


def test_single_equals_instead_of_double(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"grip = false / grip := true"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=17,
        width=1,
        contains=("unexpected '=' (use '==' to compare and ':=' to assign)",),
    )


def test_double_equals_instead_of_assignment(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"grip / ref == bin"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=23,
        width=2,
        message="unexpected '==' (actions assign with ':='); expected ':='",
    )


def test_single_ampersand(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"grip & ref == home / grip := false"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=17,
        width=1,
        message="unexpected character '&' (use '&&' for 'and')",
    )


def test_word_and(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"grip and ref == home / grip := false"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=17,
        width=3,
        contains=("unexpected 'and' (use '&&' for 'and')",),
    )


def test_chained_comparison_is_located(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"grip == grip == grip / grip := true"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=25,
        width=2,
        contains=("unexpected '=='",),
    )


def test_chained_comparison_message_helps(tmp_path: Path) -> None:
    error = only(robot_errors(tmp_path, '"grip == grip == grip / grip := true"'))
    assert "==, ..." not in error.message
    assert "parenthes" in error.message or "chain" in error.message


def test_empty_expression(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: bool = false}
        specs:
          s: ""
        """,
    )
    check(only(errors), path="specs.s", line=6, column=7, width=1, message="empty expression")


def test_transition_without_slash(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"grip"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=16,
        message="the expression ends too early; expected '/'",
    )


def test_actions_without_slash_hint_the_slash(tmp_path: Path) -> None:
    error = only(robot_errors(tmp_path, '"ref := bin"'))
    check(error, path="resources.robot.controlled.go", line=8, column=16, width=2)
    assert "/ ref := bin" in error.message or "GUARD / ACTIONS" in error.message


def test_transition_with_nothing_is_located_at_its_key(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: bool = false}
            controlled:
              go:
        """,
    )
    error = only(errors)
    assert "found nothing" in error.message
    assert error.path == "resources.robot.controlled.go"
    assert error.location is not None and error.location.line == 6


def test_error_in_block_scalar_points_at_its_line(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: bool = false}
        specs:
          s: |
            robot.ref &&
              robot.s3
        """,
    )
    error = only(errors)
    check(error, path="specs.s", line=8, column=7, width=8)
    assert error.location is not None and "\n" not in (error.location.snippet or "")


def test_error_in_two_line_quoted_scalar_points_at_its_line(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"grip &&\n            s3 / grip := false"')
    check(only(errors), path="resources.robot.controlled.go", line=9, column=9, width=2)


# keys and shapes ---------------------------------------------------------------------------


def test_unknown_top_level_key_did_you_mean(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resorces:
          robot:
            goal: {ref: bool = false}
        """,
    )
    check(
        only(errors),
        path="resorces",
        line=2,
        column=1,
        width=8,
        message="unknown key 'resorces'; did you mean 'resources'?",
    )


def test_unknown_resource_key_did_you_mean(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goals: {ref: bool = false}
        """,
    )
    check(
        only(errors),
        path="resources.robot.goals",
        line=4,
        column=5,
        width=5,
        message="unknown key 'goals'; did you mean 'goal'?",
    )


def test_unknown_key_in_transition_mapping(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            measured: {pos: bool = false}
            goal: {ref: bool = false}
            effects:
              arrive: {do: "ref && !pos / pos := true", timout: 2s}
        """,
    )
    check(
        only(errors),
        path="resources.robot.effects.arrive.timout",
        line=7,
        column=49,
        width=6,
        message="unknown key 'timout'; did you mean 'timeout'?",
    )


def test_invalid_and_reserved_variable_names(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {1x: bool = false, op: bool = false}
        """,
    )
    assert len(errors) == 2
    check(
        errors[0],
        path="resources.robot.goal.1x",
        line=4,
        column=12,
        width=2,
        contains=("'1x' is not a valid variable name",),
    )
    check(
        errors[1],
        path="resources.robot.goal.op",
        line=4,
        column=30,
        width=2,
        message="'op' is reserved and cannot name a variable",
    )


def test_null_as_variable_name(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {null: bool = false}
        """,
    )
    check(only(errors), path="resources.robot.goal.null", line=4, column=12)


def test_reserved_and_dotted_resource_names(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          op:
            goal: {move: bool = false}
          robot.arm:
            goal: {ref: bool = false}
        """,
    )
    assert len(errors) == 2
    check(
        errors[0],
        path="resources.op",
        line=3,
        column=3,
        message="'op' is reserved and cannot name a resource",
    )
    check(
        errors[1],
        path="resources.robot.arm",
        line=5,
        column=3,
        contains=("'robot.arm' is not a valid resource name",),
    )


def test_missing_initial_value_short_form(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: "{home, bin}", grip: bool}
        """,
    )
    assert len(errors) == 2
    check(
        errors[0],
        path="resources.robot.goal.ref",
        line=4,
        column=29,
        message="missing initial value: write 'ref: {home, bin} = home'",
    )
    check(
        errors[1],
        path="resources.robot.goal.grip",
        line=4,
        column=42,
        message="missing initial value: write 'grip: bool = false'",
    )


def test_missing_initial_value_long_form(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal:
              ref: {domain: [home, bin]}
        """,
    )
    check(
        only(errors),
        path="resources.robot.goal.ref",
        line=5,
        column=7,
        width=3,
        message="missing initial value: add 'initial: home'",
    )


def test_yaml_1_2_yes_is_not_a_boolean(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        OPERATIONS
        + """\
    intentions:
      deliver: {goal: "product == c", start: yes}
    """,
    )
    check(
        only(errors),
        path="intentions.deliver.start",
        line=11,
        column=42,
        message="expected true or false, found 'yes'",
    )


def test_count_defaults_must_be_positive_whole_numbers(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        defaults:
          max_steps: 0
          livelock_bound: ten
        resources:
          robot:
            goal: {ref: bool = false}
        """,
    )
    assert len(errors) == 2
    check(
        errors[0],
        path="defaults.max_steps",
        line=3,
        column=14,
        message="expected a positive whole number, found the number 0",
    )
    check(
        errors[1],
        path="defaults.livelock_bound",
        line=4,
        column=19,
        message="expected a positive whole number, found 'ten'",
    )


def test_a_mapping_as_a_key_is_located_not_a_crash(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          arm:
            ? {a: 1}
            : b
        """,
    )
    check(
        only(errors),
        path="resources.arm",
        line=4,
        column=7,
        contains=("a key must be a name, not a mapping or a list",),
    )


def test_yaml_merge_key_does_not_crash(tmp_path: Path) -> None:
    # Decided by the loader: either merge keys work or they are reported; never a KeyError.
    path = write(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: &g {ref: bool = false}
          robot2:
            goal:
              <<: *g
              x: bool = true
        """,
    )
    try:
        load_model(path)
    except ModelErrors as errors:
        assert all(e.location is not None and e.location.line for e in errors)


# durations and timeouts --------------------------------------------------------------------

_WRITE_A_UNIT = "write a number and a unit, like 250ms, 2s, 1.5min or none"


@pytest.mark.parametrize(
    ("written", "message"),
    [
        ("10", f"bad duration '10': {_WRITE_A_UNIT}"),
        ("2 hours", f"bad duration '2 hours': {_WRITE_A_UNIT}"),
        ("0s", "bad duration '0s': it must be longer than zero"),
        ("-1s", "bad duration '-1s': it must be longer than zero"),
    ],
    ids=["10", "2 hours", "0s", "-1s"],
)
def test_bad_default_duration(tmp_path: Path, written: str, message: str) -> None:
    errors = load_errors(
        tmp_path,
        f"""\
        model: m
        defaults:
          effect_timeout: {written}
        resources:
          robot:
            goal: {{ref: bool = false}}
        """,
    )
    check(only(errors), path="defaults.effect_timeout", line=3, column=19, message=message)


def test_bad_duration_on_a_transition(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            measured: {pos: bool = false}
            goal: {ref: bool = false}
            effects:
              arrive: {do: "ref && !pos / pos := true", timeout: 2 hours}
        """,
    )
    check(
        only(errors),
        path="resources.robot.effects.arrive.timeout",
        line=7,
        column=58,
        message=f"bad duration '2 hours': {_WRITE_A_UNIT}",
    )


def test_timeout_on_a_controlled_transition(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: bool = false}
            controlled:
              move: {do: "!ref / ref := true", timeout: 2s}
        """,
    )
    check(
        only(errors),
        path="resources.robot.controlled.move",
        line=6,
        column=49,
        message="only effects have a timeout, robot.move is a controlled transition",
    )


# who may write and read what ---------------------------------------------------------------


def test_effect_writing_no_measured_variable(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            measured: {pos: bool = false}
            estimated: {busy: bool = false}
            effects:
              think: "!busy / busy := true"
        """,
    )
    check(
        only(errors),
        path="resources.robot.effects.think",
        line=7,
        column=7,
        width=5,
        contains=("an effect must write at least one measured variable",),
    )


def test_controlled_transition_writing_measured_variable(tmp_path: Path) -> None:
    errors = robot_errors(tmp_path, '"!pos / grip := true, pos := true"')
    check(
        only(errors),
        path="resources.robot.controlled.go",
        line=8,
        column=33,
        width=3,
        message="a controlled transition may not write the measured variable robot.pos"
        " (only the world changes measurements: model that as an effect)",
    )


def test_automatic_transition_writing_measured_variable(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            measured: {pos: bool = false}
        decisions:
          done: bool = false
        automatic:
          finish: "robot.pos && !done / done := true, robot.pos := false"
        """,
    )
    check(
        only(errors),
        path="automatic.finish",
        line=8,
        column=47,
        width=9,
        contains=("an automatic transition may not write the measured variable robot.pos",),
    )


def test_operation_effect_writing_resource_variable(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: bool = false}
        decisions:
          product: "{a, b} = a"
        operations:
          move: {pre: "product == a", goal: "robot.ref", effects: "robot.ref := false"}
        """,
    )
    check(
        only(errors),
        path="operations.move.effects",
        line=8,
        column=60,
        width=9,
        message="an operation's effects may not write the goal variable robot.ref",
    )


def test_operation_actions_writing_decision_variable(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: bool = false}
        decisions:
          product: "{a, b} = a"
        operations:
          move: {pre: "product == a", goal: "robot.ref", actions: "product := b"}
        """,
    )
    check(
        only(errors),
        path="operations.move.actions",
        line=8,
        column=60,
        width=7,
        contains=("an operation's actions may not write the decision variable product",),
    )


def test_operation_precondition_reading_resource_variable(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: bool = false}
        decisions:
          product: "{a, b} = a"
        operations:
          move: {pre: "robot.ref", goal: "robot.ref", effects: "product := b"}
        """,
    )
    check(
        only(errors),
        path="operations.move.pre",
        line=8,
        column=16,
        width=9,
        message="robot.ref is a goal variable in the precondition; an operation's precondition"
        " reads decision variables only",
    )


def test_operation_goal_reading_decision_variable(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: bool = false}
        decisions:
          product: "{a, b} = a"
        operations:
          move: {pre: "product == a", goal: "product == b", effects: "product := b"}
        """,
    )
    check(
        only(errors),
        path="operations.move.goal",
        line=8,
        column=38,
        width=7,
        message="product is a decision variable in the goal; an operation's goal reads resource"
        " variables only",
    )


def test_operation_without_goal(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: bool = false}
        decisions:
          product: "{a, b} = a"
        operations:
          move: {pre: "product == a", effects: "product := b"}
        """,
    )
    check(only(errors), path="operations.move", line=8, column=3, message="missing 'goal'")


def test_intention_goal_over_resource_variable(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        OPERATIONS
        + """\
    intentions:
      deliver: {goal: "robot.ref"}
    """,
    )
    check(
        only(errors),
        path="intentions.deliver.goal",
        line=11,
        column=20,
        width=9,
        message="robot.ref is a goal variable in the goal; intentions read decision variables only",
    )


def test_reset_naming_a_non_decision(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        OPERATIONS
        + """\
    intentions:
      deliver: {goal: "product == c", reset: [product, robot.ref]}
    """,
    )
    check(
        only(errors),
        path="intentions.deliver.reset",
        line=11,
        column=52,
        width=9,
        message="'robot.ref' is not a decision variable: reset lists decision variables",
    )


# operator resources and controller_lost -----------------------------------------------------

AGV = """\
    model: m
    resources:
      agv:
        goal: {drive: bool = false, speed: "0..3 = 0", dir: "{fwd, back} = fwd"}
        measured: {moving: bool = false}
        estimated: {seen: bool = false}
      robot:
        goal: {ref: bool = false}
"""
"""Two resources; tests append `agv`'s `controller_lost:` or `operator:` on line 7."""


def agv_errors(tmp_path: Path, line: str) -> list[ModelError]:
    text = AGV.replace("      robot:", "        " + line + "\n      robot:")
    return load_errors(tmp_path, text)


def test_operator_that_is_not_a_boolean(tmp_path: Path) -> None:
    check(
        only(agv_errors(tmp_path, "operator: yes")),
        path="resources.agv.operator",
        line=7,
        column=15,
        width=3,
        message="expected true or false, found 'yes'",
    )


def test_controller_lost_naming_an_unknown_variable(tmp_path: Path) -> None:
    check(
        only(agv_errors(tmp_path, "controller_lost: {drve: false}")),
        path="resources.agv.controller_lost.drve",
        line=7,
        column=23,
        width=4,
        message="unknown variable 'drve': controller_lost lists goal variables of agv"
        " (drive, speed, dir); did you mean 'drive'?",
    )


def test_controller_lost_naming_a_measured_or_estimated_variable(tmp_path: Path) -> None:
    errors = agv_errors(tmp_path, "controller_lost: {moving: false, seen: false}")
    assert len(errors) == 2
    check(
        errors[0],
        path="resources.agv.controller_lost.moving",
        line=7,
        column=23,
        width=6,
        message="agv.moving is a measured variable: controller_lost lists goal variables of agv"
        " (drive, speed, dir), the commands the device falls back to",
    )
    check(
        errors[1],
        path="resources.agv.controller_lost.seen",
        line=7,
        column=38,
        contains=("agv.seen is an estimated variable",),
    )


def test_controller_lost_naming_another_resources_variable(tmp_path: Path) -> None:
    check(
        only(agv_errors(tmp_path, "controller_lost: {robot.ref: false}")),
        path="resources.agv.controller_lost.robot.ref",
        line=7,
        column=23,
        width=9,
        contains=("robot.ref belongs to the resource robot", "write robot's under robot"),
    )


def test_controller_lost_values_outside_the_domain(tmp_path: Path) -> None:
    errors = agv_errors(tmp_path, "controller_lost: {drive: 1, speed: 4, dir: left}")
    assert len(errors) == 3
    check(
        errors[0],
        path="resources.agv.controller_lost.drive",
        line=7,
        column=30,
        width=1,
        message="value '1' is not in the domain bool of agv.drive",
    )
    check(
        errors[1],
        path="resources.agv.controller_lost.speed",
        line=7,
        column=40,
        message="value '4' is not in the domain 0..3 of agv.speed",
    )
    check(
        errors[2],
        path="resources.agv.controller_lost.dir",
        line=7,
        column=48,
        width=4,
        message="value 'left' is not in the domain {fwd, back} of agv.dir",
    )


def test_controller_lost_value_that_is_not_a_scalar(tmp_path: Path) -> None:
    check(
        only(agv_errors(tmp_path, "controller_lost: {drive: [false]}")),
        path="resources.agv.controller_lost.drive",
        line=7,
        column=30,
        contains=("expected a value of the variable's domain", "found a list"),
    )


def test_controller_lost_that_is_not_a_mapping(tmp_path: Path) -> None:
    check(
        only(agv_errors(tmp_path, "controller_lost: [drive]")),
        path="resources.agv.controller_lost",
        line=7,
        column=22,
        contains=("expected goal variables and values (a mapping",),
    )


def test_controller_lost_written_twice_by_short_and_full_name(tmp_path: Path) -> None:
    check(
        only(agv_errors(tmp_path, "controller_lost: {drive: false, agv.drive: false}")),
        path="resources.agv.controller_lost.agv.drive",
        line=7,
        column=37,
        message="agv.drive is written twice in controller_lost",
    )


def test_before_naming_an_unknown_operation(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        OPERATIONS
        + """\
    operation_specs:
      order: {before: [move, plce]}
    """,
    )
    check(
        only(errors),
        path="operation_specs.order",
        line=11,
        column=26,
        width=4,
        message="unknown operation 'plce'",
    )


def test_before_naming_only_one_operation(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        OPERATIONS
        + """\
    operation_specs:
      order: {before: [move]}
    """,
    )
    check(
        only(errors),
        path="operation_specs.order",
        line=11,
        column=19,
        message="'before' needs at least two operations: before: [first, second]",
    )


def test_operation_state_outside_operation_specs(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        OPERATIONS
        + """\
    specs:
      s: "op.move == executing -> robot.ref"
    """,
    )
    check(
        only(errors),
        path="specs.s",
        line=11,
        column=7,
        width=7,
        message="operation state op.move read in the specification; operation states may only"
        " be read in operation_specs",
    )


def test_unknown_operation_state_in_operation_specs(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        OPERATIONS
        + """\
    operation_specs:
      s: "!(op.mvoe == executing)"
    """,
    )
    check(
        only(errors),
        path="operation_specs.s",
        line=11,
        column=9,
        width=7,
        contains=("unknown operation 'mvoe' in op.mvoe",),
    )


def test_verify_property_with_two_kinds(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: bool = false}
        verify:
          p: {ctl: "AG robot.ref", ltl: "G robot.ref"}
        """,
    )
    check(
        only(errors),
        path="verify.p",
        line=6,
        column=3,
        message="a property has exactly one of ctl, ltl, invar (found ctl, ltl)",
    )


# the initial state -------------------------------------------------------------------------


def test_initial_state_violating_a_resource_specification(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          conveyor:
            goal: {motor: bool = true}
            measured: {s1: bool = true}
            specs:
              safe: "!(motor && s1)"
        """,
    )
    error = only(errors)
    check(
        error,
        path="resources.conveyor.specs.safe",
        line=7,
        column=7,
        width=4,
        message="the initial state violates the specification conveyor.safe"
        " (conveyor.motor = true, conveyor.s1 = true)",
    )
    assert error.path.startswith("resources.conveyor.specs")


def test_initial_state_violation_path_names_the_specification(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          conveyor:
            goal: {motor: bool = true}
          robot:
            measured: {act: "{home, conveyor} = conveyor"}
        specs:
          no_motor_near_robot: "!(conveyor.motor && robot.act == conveyor)"
        """,
    )
    check(
        only(errors),
        path="specs.no_motor_near_robot",
        line=8,
        column=3,
        width=19,
        message="the initial state violates the specification no_motor_near_robot"
        " (conveyor.motor = true, robot.act = conveyor)",
    )


def test_initial_state_forbidden_after_guard_extraction(tmp_path: Path) -> None:
    """SEMANTICS §5: reported when the model is loaded for use (every command extracts the
    guards; `seqplan.load_model` alone only reads the language, which has no BDDs)."""
    path = tmp_path / "late.yaml"
    path.write_text(
        textwrap.dedent(
            """\
            model: m
            resources:
              conveyor:
                goal: {motor: bool = true}
              robot:
                goal: {ref: "{home, conveyor} = conveyor"}
                measured: {act: "{home, conveyor} = home"}
                effects:
                  reach: "act != ref / act := ref"
            specs:
              no_motor_near_robot: "!(conveyor.motor && robot.act == conveyor)"
            """
        )
    )
    for command in ("show", "plan", "check"):
        args = [str(SEQPLAN), command, str(path)] + (
            ["--goal", "true"] if command == "plan" else []
        )
        result = subprocess.run(args, capture_output=True, text=True, check=False)
        assert result.returncode == 2, (command, result.stdout)
        assert result.stderr.splitlines()[0] == (
            f"{path}:11:3: specs.no_motor_near_robot: no controlled transition can protect the"
            " specification no_motor_near_robot: from the initial state the world alone can take"
            " robot.reach into a state that violates it (conveyor.motor = true,"
            " robot.act = conveyor)"
        )


# files that are not models -----------------------------------------------------------------


def test_empty_file(tmp_path: Path) -> None:
    check(
        only(load_errors(tmp_path, "")),
        path="",
        line=1,
        column=1,
        message="the file is empty: a model needs at least 'resources:' and usually 'model: NAME'",
    )


def test_file_that_is_not_yaml(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
          resources: x
        """,
    )
    check(
        only(errors),
        path="",
        line=2,
        column=12,
        message="not valid YAML: mapping values are not allowed here",
    )


def test_top_level_list(tmp_path: Path) -> None:
    errors = load_errors(tmp_path, "- model\n- resources\n")
    check(
        only(errors),
        path="",
        line=1,
        column=1,
        message="a model file is a mapping with keys like 'model:' and 'resources:', found a list",
    )


def test_non_utf8_file(tmp_path: Path) -> None:
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b'model: m\ndoc: "caf\xe9"\n')
    error = only(errors_of(path))
    assert error.location is not None and error.location.file == str(path)
    assert error.path == ""
    assert error.message == "not a text file: the byte 0xe9 is not UTF-8"
    assert error.render() == f"{path}:2:10: not a text file: the byte 0xe9 is not UTF-8"


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nowhere.yaml"
    error = only(errors_of(path))
    assert error.location is not None
    assert (error.location.file, error.location.line, error.location.column) == (
        str(path),
        None,
        None,
    )
    assert error.path == ""
    assert error.render() == f"{path}: no such file"


# several errors ----------------------------------------------------------------------------


def test_multiple_errors_reported_at_once_in_file_order(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: "{home, bin} = away", grip: bool = false}
            measrued: {pos: bool = false}
            controlled:
              close: "!grip && s9 / grip := true"
              open: "grip = true / grip := false"
        specs:
          s: "grip"
        unknown: 1
        """,
    )
    where = [(e.path, e.location.line if e.location else None) for e in errors]
    assert where == [
        ("resources.robot.goal.ref", 4),
        ("resources.robot.measrued", 5),
        ("resources.robot.controlled.close", 7),
        ("resources.robot.controlled.open", 8),
        ("specs.s", 10),
        ("unknown", 11),
    ]
    assert "value 'away' is not in the domain {home, bin}" in errors[0].message
    assert "did you mean 'measured'?" in errors[1].message
    assert "unknown variable 's9'" in errors[2].message
    assert "use '==' to compare" in errors[3].message
    assert "write the full name: robot.grip" in errors[4].message
    assert errors[5].message.startswith("unknown key 'unknown'")


def test_a_broken_declaration_is_reported_once(tmp_path: Path) -> None:
    errors = load_errors(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: "{home, bin} = away"}
            controlled:
              go: "ref == home / ref := bin"
        specs:
          s: "robot.ref != bin"
        """,
    )
    check(
        only(errors),
        path="resources.robot.goal.ref",
        line=4,
        column=32,
        message="value 'away' is not in the domain {home, bin}",
    )


def test_error_limit_summarises_the_rest(tmp_path: Path) -> None:
    count = MAX_ERRORS + 10
    specs = "".join(f'  s{i}: "robot.x{i}"\n' for i in range(count))
    path = tmp_path / "many.yaml"
    head = "model: m\nresources:\n  robot:\n    goal: {ref: bool = false}\nspecs:\n"
    path.write_text(head + specs)
    with pytest.raises(ModelErrors) as raised:
        load_model(path)
    assert len(raised.value) == count
    assert [e.path for e in raised.value] == [f"specs.s{i}" for i in range(count)]
    rendered = raised.value.render()
    assert rendered.endswith("\n... and 10 more errors")
    assert f"specs.s{MAX_ERRORS - 1}:" in rendered
    assert f"specs.s{MAX_ERRORS}:" not in rendered


# how an error is shown ---------------------------------------------------------------------


def test_render_file_line_column_path_message_and_carets(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        """\
        model: m
        resources:
          conveyor:
            measured: {s1: bool = true}
            goal: {motor: bool = false}
            controlled:
              start: "!motor && conveyor.s3 / motor := true"
        """,
    )
    error = only(errors_of(path))
    assert error.render() == (
        f"{path}:7:25: resources.conveyor.controlled.start:"
        " unknown variable 'conveyor.s3' in the guard\n"
        + " " * 10
        + 'start: "!motor && conveyor.s3 / motor := true"\n'
        + " " * 28
        + "^" * 11
    )
    source = path.read_text().splitlines()[6]
    assert source[24 : 24 + 11] == "conveyor.s3"


# the command line --------------------------------------------------------------------------


def run_show(path: Path) -> subprocess.CompletedProcess[str]:
    assert SEQPLAN.exists(), SEQPLAN
    return subprocess.run(
        [str(SEQPLAN), "show", str(path)],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )


def assert_bad_input(result: subprocess.CompletedProcess[str], *messages: str) -> None:
    assert result.returncode == 2, result.stderr
    assert result.stdout == ""
    for message in messages:
        assert message in result.stderr, result.stderr
    assert "Traceback" not in result.stderr + result.stdout


def test_cli_show_reports_a_located_error(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        """\
        model: m
        resources:
          conveyor:
            goal: {motor: bool = false}
            controlled:
              start: "!motor && s3 / motor := true"
        """,
    )
    result = run_show(path)
    assert_bad_input(
        result,
        f"{path}:6:25: resources.conveyor.controlled.start: unknown variable 's3'",
        "\n" + " " * 28 + "^^\n",
        "1 error",
    )


def test_cli_show_reports_every_error_and_the_count(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        """\
        model: m
        resources:
          robot:
            goal: {ref: "{home, bin} = away", grip: bool = false}
            controlled:
              close: "grip & ref == home / grip := true"
        verfy: {}
        """,
    )
    result = run_show(path)
    assert_bad_input(
        result,
        f"{path}:4:32: resources.robot.goal.ref: value 'away' is not in the domain",
        f"{path}:6:20: resources.robot.controlled.close: unexpected character '&'",
        f"{path}:7:1: verfy: unknown key 'verfy'; did you mean 'verify'?",
        "3 errors",
    )
    lines = result.stderr.splitlines()
    heads = [i for i, line in enumerate(lines) if line.startswith(str(path))]
    assert len(heads) == 3 and heads == sorted(heads)


def test_cli_show_reports_a_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nowhere.yaml"
    result = run_show(path)
    assert_bad_input(result, f"{path}: no such file", "1 error")


def test_scalars_yaml_reads_as_numbers_but_are_none_are_located_errors() -> None:
    """Found by the loader's fuzz test: ruamel.yaml resolves `-_` and `._` as numbers, then
    fails converting them (IndexError, ValueError)."""
    for text, column in (
        ("-_", 1),
        ("._", 1),
        ("model: x\nresources:\n  a:\n    measured: {s: -_}\n", 19),
    ):
        with pytest.raises(ModelErrors) as caught:
            load_model_text(text, "g.yaml")
        message = caught.value.errors[0].render()
        assert "reads as a number in YAML but is not one" in message
        assert caught.value.errors[0].location is not None
        assert caught.value.errors[0].location.column == column
