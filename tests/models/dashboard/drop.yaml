# The product is lifted off the belt: arrive never happens, times out after 1 s, move goes to
# error and the recovery planner suggests carrying it by hand.
delays: {default: 50ms}
faults:
  - {when: "conveyor.between", drop: conveyor.arrive}
