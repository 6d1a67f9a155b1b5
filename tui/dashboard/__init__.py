"""`seqplan dashboard`: the Textual operator dashboard (docs/dashboard.md).

The engine runs in the same event loop as the app; the app reads the engine's events from a
bounded, coalescing subscription (the engine never waits for it), folds them into a `Digest`,
and redraws the panels from the digest and the engine's state at a steady rate.
"""
