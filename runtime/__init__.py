"""The runtime of seqplan: what runs a model against a cell.

Today this is the runner core: the pure, synchronous tick of SEMANTICS §8 (`tick`), the plan
progress it keeps, the effect watchdog, and `plan_still_reaches`. The asyncio engine that
wraps it (state store, replanning, error handling and recovery, drivers, the event bus and
journal) comes next; planners reach it through a protocol, so this package never imports a
solver directly.
"""
