"""The conveyor of SEMANTICS §12 built with the Python API: equal to examples/conveyor.yaml.

Run it to print the model: python examples/conveyor.py
"""

from seqplan import Model, ModelBuilder, dump_model


def build() -> Model:
    model = ModelBuilder("conveyor")
    conveyor = model.resource("conveyor")
    conveyor.measured("s1", bool, True)
    conveyor.measured("s2", bool, False)
    conveyor.goal("motor", bool, False)
    conveyor.estimated("between", bool, False)
    conveyor.controlled("start", "!motor / motor := true")
    conveyor.controlled("stop", "motor / motor := false")
    conveyor.effect("depart", "motor && s1 && !between / s1 := false, between := true")
    conveyor.effect("arrive", "motor && between / between := false, s2 := true")
    model.decision("product", ["s1", "s2", "robot"], "s1")
    model.operation("move", pre="product == s1", goal="conveyor.s2", effects="product := s2")
    return model.build()


if __name__ == "__main__":
    print(dump_model(build()), end="")
