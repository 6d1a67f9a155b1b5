# The product takes three seconds to leave the first sensor, then 50 ms to arrive: time enough to
# inject a fault into its way (the fault menu's `drop conveyor.arrive`).
delays: {default: 50ms, effects: {conveyor.depart: 3s}}
