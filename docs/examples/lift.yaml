# The product is lifted off the belt on its way (SEMANTICS §12): `arrive` never happens, so
# it times out after 10 s, `move` goes to error, and the intention with it. At 14 s a product
# reaches the end of the belt after all: `arrive` is seen, `move` completes and leaves error
# by itself. Try: seqplan run examples/conveyor.yaml --goal 'product == s2' --faults docs/examples/lift.yaml --virtual
faults:
  - {when: "conveyor.between", drop: conveyor.arrive}
  - {at: 14s, set: {conveyor.s2: true}}
