"""`python -m seqplan`: the same as the `seqplan` command."""

from seqplan.tui.cli import main

main()
