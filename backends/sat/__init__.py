"""The SAT backend (python-sat): a planner in fast and optimal mode, and an invariant checker."""

from seqplan.backends.sat.planner import SatPlanner

__all__ = ["SatPlanner"]
