"""Solvers behind one planner/checker protocol.

Owns the SAT backend (python-sat, incremental bounded model checking), the
NuSMV backend (pynusmv in a worker process, or a ``NuSMV``/``nuXmv`` executable
when one is on PATH) and BDD guard extraction; their encoders must agree with
the language's one meaning of "enabled" and "apply".
"""
