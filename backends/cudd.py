"""dd's CUDD BDDs, imported without networkx.

`import dd` imports networkx when it is installed (it is, as dd's own dependency), only for
dd's graph export, which seqplan never uses: 100 ms of every command that extracts guards,
more than the extraction itself on a small model. dd imports it optionally, so it is kept
out while dd loads; anything that imports networkx later gets it as usual.
"""

from __future__ import annotations

import sys

if "networkx" in sys.modules:
    from dd import cudd
else:
    sys.modules["networkx"] = None  # type: ignore[assignment]  # an ImportError for dd
    try:
        from dd import cudd
    finally:
        del sys.modules["networkx"]

__all__ = ["cudd"]
