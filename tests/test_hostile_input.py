"""Hostile-but-fair input (issue 14, classes 1-4): deep nesting, huge numbers, small files that
would make the loader work for minutes, and YAML's odd corners. Each must either work or give
one located error (file:line:column, what is wrong, what would be right) — never a traceback,
a raw warning or a minute of work.
"""

from __future__ import annotations

import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from seqplan import ModelError, ModelErrors, load_model_text
from seqplan.domains import MAX_INTEGER, BoolDomain, EnumDomain, RangeDomain
from seqplan.errors import visible
from seqplan.loader import MAX_ALIAS_VALUES, MAX_YAML_DEPTH
from seqplan.parser import MAX_DEPTH

EXAMPLES = Path(__file__).parent.parent / "examples"
SEQPLAN = Path(sys.executable).parent / "seqplan"
CONVEYOR = (EXAMPLES / "conveyor.yaml").read_text(encoding="utf-8")


def error_of(text: str) -> ModelError:
    """The one error loading `text` gives; fails on anything else (a traceback included)."""
    with pytest.raises(ModelErrors) as raised:
        load_model_text(text, "m.yaml")
    errors = list(raised.value)
    assert len(errors) == 1, raised.value.render()
    assert errors[0].location is not None and errors[0].location.line is not None
    assert errors[0].location.column is not None, errors[0].render()
    return errors[0]


def at(error: ModelError) -> tuple[int | None, int | None]:
    assert error.location is not None
    return error.location.line, error.location.column


# class 1: recursion ------------------------------------------------------------------------


def test_a_recursive_alias_is_a_located_error() -> None:
    error = error_of("model: m\ndoc: &a [*a]\n")
    assert at(error) == (2, 10)
    assert "'*a' stands inside the value it refers to" in error.message


def test_a_recursive_alias_in_a_mapping_is_a_located_error() -> None:
    error = error_of("model: m\nresources: &r\n  x: {measured: *r}\n")
    assert at(error) == (3, 17)


def test_yaml_nested_just_deep_enough_loads_and_one_deeper_is_located() -> None:
    # the document itself is one level, `doc:`'s value the next ones
    fits = MAX_YAML_DEPTH - 1
    text = CONVEYOR + "doc: " + "[" * fits + "]" * fits + "\n"
    assert load_model_text(text, "m.yaml").name == "conveyor"  # `doc` is not kept
    lines = CONVEYOR.count("\n") + 1
    deep = CONVEYOR + "doc: " + "[" * 300 + "]" * 300 + "\n"
    error = error_of(deep)
    assert at(error) == (lines, 5 + MAX_YAML_DEPTH)  # the bracket that opens level 51
    assert "nested too deeply" in error.message


def test_deep_block_mappings_are_located_too() -> None:
    text = "".join("  " * i + f"k{i}:\n" for i in range(200))
    error = error_of(text)
    assert at(error) == (MAX_YAML_DEPTH + 1, 2 * MAX_YAML_DEPTH + 1)


# class 3: runaway work ---------------------------------------------------------------------


def bomb(levels: int) -> str:
    lines = ['l0: &l0 ["x","x","x","x","x","x","x","x","x"]']
    for i in range(1, levels):
        lines.append(f"l{i}: &l{i} [" + ",".join([f"*l{i - 1}"] * 9) + "]")
    return "doc:\n" + "".join(f"  {line}\n" for line in lines)


def test_an_alias_bomb_is_stopped_at_once_where_it_goes_too_far() -> None:
    start = time.monotonic()
    error = error_of(bomb(9))  # 9**9 values, 300 bytes
    assert time.monotonic() - start < 2
    assert "aliases expand this document to more than" in error.message
    # level 5 adds 9 * 9**5 values, which is the first to pass the limit
    assert 9**5 * 9 + 9**4 * 9 > MAX_ALIAS_VALUES > 9**4 * 9
    assert at(error) == (7, 12)


def test_aliases_that_share_parts_within_the_limit_still_load() -> None:
    text = "doc: &t '!motor / motor := true'\n" + CONVEYOR
    text = text.replace('stop:  "motor / motor := false"', "stop: *t")
    model = load_model_text(text, "m.yaml")
    guards = {t.name: t.guard for t in model.all_transitions}
    assert guards["conveyor.stop"] == guards["conveyor.start"]


# class 4: YAML corners ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("tag", "kind"), [("!!omap", "a mapping"), ("!!set", "a mapping"), ("!!binary", "text")]
)
def test_a_tag_outside_the_core_schema_is_a_located_error(tag: str, kind: str) -> None:
    value = "aGk=" if tag == "!!binary" else "\n  conveyor: {}"
    text = f"model: m\nresources: {tag} {value}\n"
    error = error_of(text)
    assert at(error) == (2, 12)
    assert f"the tag '{tag}' has no meaning in a model file; write {kind} without it" in (
        error.message
    )


def test_omap_of_pairs_is_rejected_as_well() -> None:
    error = error_of("model: m\noperations: !!omap [{a: {goal: 'true'}}]\n")
    assert at(error) == (2, 13)
    assert "'!!omap'" in error.message and "a list" in error.message


@pytest.mark.parametrize(
    ("char", "named"),
    [
        ("\x00", "U+0000 (a control character)"),
        ("\x1b", "U+001B (a control character)"),
        ("\x7f", "U+007F (a control character)"),
        ("\u2028", "U+2028 (LINE SEPARATOR)"),
        ("\x85", "U+0085 (a control character)"),
        ("\u202e", "U+202E (RIGHT-TO-LEFT OVERRIDE)"),
    ],
)
def test_characters_a_model_may_not_contain_are_located(char: str, named: str) -> None:
    text = CONVEYOR.replace('"!motor / motor', f'"!mo{char}tor / motor')
    line = CONVEYOR.splitlines().index('      start: "!motor / motor := true"') + 1
    error = error_of(text)
    assert at(error) == (line, 18)
    assert f"the character {named} is not allowed in a model file" in error.message
    rendered = error.render()
    assert char not in rendered and f"<U+{ord(char):04X}>" in rendered
    snippet, carets = rendered.splitlines()[1:]
    assert snippet.index("<U+") == carets.index("^")


def test_line_separators_do_not_shift_later_lines() -> None:
    """Before: ruamel.yaml took U+2028 for a line break, every later line number was one off."""
    text = CONVEYOR.replace("model: conveyor", 'model: "con\u2028veyor"')
    assert at(error_of(text)) == (CONVEYOR.splitlines().index("model: conveyor") + 1, 12)


def test_a_reused_anchor_is_a_located_error_not_a_raw_warning() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning would fail the test
        error = error_of("model: m\ndoc: [&x 1, &x 2]\n")
    assert at(error) == (2, 13)
    assert "'&x' is defined twice (first at line 2, column 7)" in error.message


def test_invisible_characters_are_shown_and_carets_stay_under_them() -> None:
    text = CONVEYOR.replace('stop:  "motor / motor', 'stop:  "motor / mo\u200btor')
    rendered = error_of(text).render()
    head, snippet, carets = rendered.splitlines()
    assert "\u200b" not in rendered
    assert "unexpected character '<U+200B>'" in head
    assert carets.index("^") == snippet.index("<U+200B>")
    assert carets.strip() == "^" * len("<U+200B>")


def test_carets_stay_under_their_text_after_tabs() -> None:
    text = CONVEYOR.replace('stop:  "motor / motor := false"', 'stop:  "motor\t/ motr := false"')
    rendered = error_of(text).render()
    _, snippet, carets = rendered.splitlines()
    assert "\t" not in snippet
    assert snippet[carets.index("^") :].startswith("motr")
    assert carets.strip() == "^^^^"


def test_visible_maps_every_character_to_its_column() -> None:
    shown, starts = visible("a\tb\u200bc")
    assert shown == "a       b<U+200B>c"
    assert starts == [0, 1, 8, 9, 17, 18]


def deepest_model() -> str:
    """Every kind of expression at the deepest nesting the parser takes (MAX_DEPTH levels)."""
    negations = "!" * (MAX_DEPTH - 2) + "flag"  # the transition and its guard are two levels
    implications = " -> ".join(["motor"] * MAX_DEPTH)  # right-nested: true
    equivalences = " <-> ".join(["motor"] * MAX_DEPTH)  # an even number of them: true
    sum_ = " + ".join(["k"] * (MAX_DEPTH - 1)) + " >= 0"
    ctl = "AG (" + " || ".join(["r.s"] * (MAX_DEPTH - 3)) + " || !r.s)"
    return f"""\
model: deep
resources:
  r:
    measured: {{s: bool = false}}
    goal: {{motor: bool = false}}
    estimated: {{flag: bool = true, k: "0..3 = 0"}}
    controlled:
      start: "{negations} / motor := true"
    effects:
      arrive: "motor && !s / s := true"
    specs:
      implications: "{implications}"
      equivalences: "{equivalences}"
      sum: "{sum_}"
verify:
  deep: {{ctl: "{ctl}"}}
"""


@pytest.mark.parametrize(
    "command",
    [
        ["plan", "--goal", "r.s"],
        ["plan", "--goal", "r.s", "--optimal"],
        ["plan", "--goal", "r.s", "--backend", "nuxmv"],
        ["check"],
        ["guards"],
        ["show"],
    ],
    ids=lambda c: " ".join(c[:1] + c[3:]),
)
def test_expressions_at_the_depth_limit_work_in_every_command(
    tmp_path: Path, command: list[str]
) -> None:
    """Before: 200 nested '!' loaded, then broke the guards compiled to Python when planning."""
    path = tmp_path / "deep.yaml"
    path.write_text(deepest_model(), encoding="utf-8")
    result = subprocess.run(
        [str(SEQPLAN), command[0], str(path), *command[1:]],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize(
    ("written", "offset"),
    [
        ("!" * MAX_DEPTH + "motor", MAX_DEPTH - 1),  # the 100th '!' opens level 101
        (" && ".join(["motor"] * (MAX_DEPTH + 2)), 0),  # a chain nests to the left
        ("(" * 300 + "!" * 300 + "motor" + ")" * 300, 300 + MAX_DEPTH - 1),
    ],
    ids=["negations", "chain", "parenthesized"],
)
def test_one_level_too_deep_is_a_located_error(written: str, offset: int) -> None:
    text = CONVEYOR.replace('"!motor / motor := true"', f'"{written} / motor := true"')
    error = error_of(text)
    line = next(i for i, t in enumerate(CONVEYOR.splitlines()) if "start:" in t)
    start = CONVEYOR.splitlines()[line].index('"') + 2  # 1-based: just inside the quote
    assert at(error) == (line + 1, start + offset)
    assert f"nested too deeply: more than {MAX_DEPTH} levels of operators" in error.message


# class 2: numbers --------------------------------------------------------------------------

HUGE = "7" * 4400  # past Python's 4,300-digit limit for int()


@pytest.mark.parametrize(
    ("declaration", "offset", "message"),
    [
        (f"0..{HUGE} = 0", 3, "the integer 777777777777...(4400 digits) is too large"),
        ("0..9223372036854775807 = 0", 3, "the integer 9223372036854775807 is too large"),
        ("-2147483648..2147483647 = 0", 1, "the integer 2147483648 is too large"),
        ("2147483648..2147483649 = 0", 0, "the integer 2147483648 is too large"),
        ("-2147483647..2147483647 = 0", 0, "holds 4294967295 values, more than the 65536"),
        ("0..65536 = 0", 0, "the range 0..65536 holds 65537 values"),
    ],
)
def test_integers_and_ranges_out_of_bounds_are_located(
    declaration: str, offset: int, message: str
) -> None:
    text = f'model: m\ndecisions:\n  k: "{declaration}"\n'
    error = error_of(text)
    assert at(error) == (3, 7 + offset)
    assert message in error.message
    if "too large" in message:
        assert f"integers are between {-MAX_INTEGER} and {MAX_INTEGER}" in error.message


def test_the_widest_range_and_the_largest_integers_load() -> None:
    model = load_model_text(
        f'model: m\ndecisions:\n  k: "{MAX_INTEGER - 65535}..{MAX_INTEGER} = {MAX_INTEGER}"\n'
        f'  n: "{-MAX_INTEGER}..{-MAX_INTEGER + 3} = {-MAX_INTEGER}"\n'
    )
    assert model.variables["k"].domain.size() == 65536
    assert model.variables["n"].initial == -MAX_INTEGER


def test_a_huge_yaml_number_is_located() -> None:
    error = error_of(f"model: m\ndecisions:\n  k: {{domain: 0..3, initial: {HUGE}}}\n")
    assert at(error) == (3, 30)
    assert "the number 777777777777...(4400 characters) is too large" in error.message


def test_a_huge_integer_in_an_expression_is_located() -> None:
    text = CONVEYOR.replace('"motor && s1 && !between', f'"motor && {HUGE} > 0 && s1 && !between')
    error = error_of(text)
    assert error.location is not None and error.location.width == 4400
    assert "(4400 digits) is too large" in error.message


def test_arithmetic_that_can_leave_the_integers_is_located() -> None:
    text = (
        f'model: m\ndecisions:\n  k: "{MAX_INTEGER - 3}..{MAX_INTEGER} = {MAX_INTEGER - 3}"\n'
        f'controlled:\n  inc: "k < {MAX_INTEGER} / k := k + 1"\n'
        f'  dec: "k > 0 / k := 1 - k - {MAX_INTEGER}"\n'
    )
    with pytest.raises(ModelErrors) as raised:
        load_model_text(text, "m.yaml")
    first, second = raised.value
    assert at(first) == (5, 31)
    assert first.message.startswith(f"k + 1 can reach {MAX_INTEGER + 1}, beyond the integers")
    assert at(second) == (6, 22)
    assert f"can reach {1 - MAX_INTEGER - MAX_INTEGER}" in second.message


@pytest.mark.parametrize(
    "option", [["--goal", f"r.k == {HUGE}"], ["--goal", "r.k == 1", "--from", f"r.k={HUGE}"]]
)
def test_huge_integers_on_the_command_line_are_bad_input(tmp_path: Path, option: list[str]) -> None:
    path = tmp_path / "m.yaml"
    path.write_text('resources:\n  r:\n    goal: {k: "0..3 = 0"}\n', encoding="utf-8")
    result = subprocess.run(
        [str(SEQPLAN), "plan", str(path), *option],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert result.stderr.startswith(option[-2] + ": ")


def test_nusmv_gets_the_largest_integers_a_model_may_write(tmp_path: Path) -> None:
    """Before: an integer of 2**31 or more passed the SAT backend, and NuSMV answered
    'illegal integer' about a line of a temporary file."""
    path = tmp_path / "m.yaml"
    low = MAX_INTEGER - 2
    path.write_text(
        f'resources:\n  r:\n    goal: {{k: "{low}..{MAX_INTEGER} = {MAX_INTEGER}"}}\n'
        f'    controlled: {{dec: "k > {low} / k := k - 1"}}\n',
        encoding="utf-8",
    )
    result = subprocess.run(
        [str(SEQPLAN), "plan", str(path), "--goal", f"r.k == {low}", "--backend", "nuxmv"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("r.dec") == 2, result.stdout


# class 3: runaway work (domains) -----------------------------------------------------------


def test_domain_positions_take_constant_time_and_values_are_built_once() -> None:
    wide = RangeDomain(-5, 60_000)
    assert wide.values() is wide.values()
    for domain in (wide, EnumDomain(("a", "b", "c")), BoolDomain()):
        assert [domain.index(v) for v in domain.values()] == list(range(domain.size()))


def test_a_wide_range_with_an_increment_is_shown_quickly(tmp_path: Path) -> None:
    """Before: 0..10000 with one `k := k + 1` took 28 s in `show` (the domain's values were
    rebuilt for each value the BDD encoding looked up: quadratic)."""
    path = tmp_path / "wide.yaml"
    path.write_text(
        'decisions: {k: "0..20000 = 0"}\ncontrolled: {inc: "k < 20000 / k := k + 1"}\n',
        encoding="utf-8",
    )
    start = time.monotonic()
    result = subprocess.run(
        [str(SEQPLAN), "show", str(path)], capture_output=True, text=True, timeout=120, check=False
    )
    assert result.returncode == 0, result.stderr
    assert time.monotonic() - start < 30  # linear: about 3 s; quadratic: over 100 s


def test_a_bad_key_merged_in_with_a_merge_key_is_located_at_its_mapping() -> None:
    """Found by the scripts' fuzz test: ruamel.yaml records no position (None) for a key
    merged in with `<<:`, and the loader unpacked it (a TypeError, a traceback)."""
    text = "model: m\nresources:\n  r:\n    <<: {measured: {a: bool}, bogus: 1}\n"
    with pytest.raises(ModelErrors) as raised:
        load_model_text(text, "merge.yaml")
    found = {(e.location.line, e.location.column) for e in raised.value if e.location}
    messages = [e.message for e in raised.value]
    assert any(m.startswith("unknown key 'bogus'") for m in messages)
    assert (4, 5) in found  # the mapping the key was merged into
