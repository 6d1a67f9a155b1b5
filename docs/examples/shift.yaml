# Operator commands for `seqplan run examples/conveyor.yaml --goal 'product == s2' --virtual
# --commands docs/examples/shift.yaml`: Anna holds `move` while the belt runs (it stops, so
# the product stays at s1), releases it, and a late second release is refused.
commands:
  - {at: 200ms, hold: move, by: anna, why: misplaced}
  - {at: 2s, release: move, by: anna}
  - {at: 3s, release: move}
