"""Property tests: round trips through YAML, faithful printing, and garbage that never crashes."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from model_strategies import GeneratedModel, Var_, domains_and_initials, models, predicates

from seqplan import Model, ModelBuilder, ModelErrors, dump_model, load_model_text
from seqplan.expr import format_expr
from seqplan.model import VarKind

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(models())
def test_generated_models_survive_a_round_trip(generated: GeneratedModel) -> None:
    text = dump_model(generated.model)
    loaded = load_model_text(text, "roundtrip.yaml")
    assert loaded == generated.model
    # writing the loaded model again gives the same text: the format is canonical
    assert dump_model(loaded) == text


@st.composite
def variables_and_predicate(draw: st.DrawFn) -> tuple[list[Var_], object]:
    names = draw(
        st.lists(st.sampled_from(["a", "b", "c", "d"]), min_size=1, max_size=4, unique=True)
    )
    variables = []
    for name in names:
        domain, initial = draw(domains_and_initials())
        variables.append(Var_(name, domain, VarKind.DECISION, initial))
    return variables, draw(predicates(variables, 4))


@SETTINGS
@given(variables_and_predicate())
def test_printed_predicates_parse_back_to_the_same_tree(case: tuple[list[Var_], object]) -> None:
    variables, predicate = case
    builder = ModelBuilder("m")
    for v in variables:
        builder.decision(v.name, v.domain, v.initial)
    builder.verify("p", invar=format_expr(predicate))  # type: ignore[arg-type]
    model = builder.build()
    assert model.properties[0].predicate == predicate


def _mutations() -> st.SearchStrategy[tuple[int, int, str]]:
    junk = st.text(alphabet="!{}[]:,-?&|=<>\"'#\n\t .abc01", min_size=0, max_size=6)
    return st.tuples(st.integers(0, 10_000), st.integers(0, 8), junk)


def _assert_clean(text: str) -> None:
    """Either a model or located errors, never another exception."""
    try:
        loaded = load_model_text(text, "garbage.yaml")
    except ModelErrors as errors:
        assert len(errors) > 0
        lines = text.count("\n") + 1
        for error in errors:
            assert error.message
            assert error.location is not None and error.location.file == "garbage.yaml"
            if error.location.line is not None:
                assert 1 <= error.location.line <= lines + 1
            assert "Traceback" not in error.render()
    else:
        assert isinstance(loaded, Model)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(models(), st.lists(_mutations(), min_size=1, max_size=4))
def test_mutated_models_never_crash_the_loader(
    generated: GeneratedModel, mutations: list[tuple[int, int, str]]
) -> None:
    text = dump_model(generated.model)
    for position, deleted, inserted in mutations:
        at = position % (len(text) + 1)
        text = text[:at] + inserted + text[at + deleted :]
    _assert_clean(text)


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=200))
def test_arbitrary_text_never_crashes_the_loader(text: str) -> None:
    _assert_clean(text)


YAML_ATOMS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-5, 5),
    st.sampled_from(
        ["bool = true", "{a, b} = a", "0..3 = 1", "x", "2s", "a && b", "/ x := 1", "!x"]
    ),
)
YAML_KEYS = st.sampled_from(
    [
        "model",
        "resources",
        "measured",
        "goal",
        "controlled",
        "effects",
        "specs",
        "decisions",
        "operations",
        "intentions",
        "verify",
        "defaults",
        "pre",
        "goal",
        "do",
        "timeout",
        "a",
        "b",
    ]
)
YAML_VALUES = st.recursive(
    YAML_ATOMS,
    lambda inner: st.one_of(
        st.lists(inner, max_size=3), st.dictionaries(YAML_KEYS, inner, max_size=4)
    ),
    max_leaves=12,
)


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(YAML_KEYS, YAML_VALUES, max_size=5))
def test_wrongly_shaped_documents_never_crash_the_loader(document: dict[str, object]) -> None:
    import io

    from ruamel.yaml import YAML

    stream = io.StringIO()
    YAML(typ="safe", pure=True).dump(document, stream)
    _assert_clean(stream.getvalue())


def test_operator_and_controller_lost_survive_a_round_trip() -> None:
    builder = ModelBuilder("cell")
    worker = builder.resource("worker", operator=True)
    worker.goal("task", ["none", "bolt"], "none")
    worker.measured("done", bool, False)
    agv = builder.resource("agv", controller_lost={"speed": 0, "mode": "off", "drive": False})
    agv.goal("drive", bool, True)
    agv.goal("speed", "0..3", 2)
    agv.goal("mode", ["on", "off"], "on")
    model = builder.build()
    text = dump_model(model)
    assert "operator: true" in text
    assert "controller_lost: {drive: false, speed: 0, mode: off}" in text
    loaded = load_model_text(text, "roundtrip.yaml")
    assert loaded == model
    assert loaded.resources[0].operator and not loaded.resources[1].operator
    assert loaded.resources[1].controller_lost == (
        ("agv.drive", False),
        ("agv.speed", 0),
        ("agv.mode", "off"),
    )
    assert dump_model(loaded) == text
