"""Everything a person sees in a terminal.

Owns the ``seqplan`` commands (click, Rich tables) and the Textual dashboard,
with its ``.tcss`` stylesheets beside the code; the only place that wires the
language, backends, runtime and plant together.
"""
