"""A planning problem that is hard on purpose: n + 1 pigeons, n holes, one pigeon a hole.

No plan exists, and proving it is the pigeonhole principle, which resolution cannot do
quickly: the budget and cancellation tests need a search that does not end by itself.
"""

from __future__ import annotations

from seqplan import Model, ModelBuilder


def pigeon_model(holes: int) -> Model:
    b = ModelBuilder("pigeons")
    cell = b.resource("cell")
    places = "{" + ", ".join(["none", *(f"h{j}" for j in range(holes))]) + "}"
    for i in range(holes + 1):
        cell.goal(f"p{i}", places, "none")
        for j in range(holes):
            cell.controlled(f"put{i}_{j}", f"p{i} == none / p{i} := h{j}")
    for j in range(holes):
        for i in range(holes + 1):
            for k in range(i + 1, holes + 1):
                cell.spec(f"one{i}_{k}_{j}", f"!(p{i} == h{j} && p{k} == h{j})")
    return b.build()


def pigeon_goal(holes: int) -> str:
    return " && ".join(f"cell.p{i} != none" for i in range(holes + 1))
