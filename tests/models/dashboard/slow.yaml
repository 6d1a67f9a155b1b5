# The product waits 40 s to leave the first sensor (depart's timeout is 60 s): the intention
# stays executing for as long as a test needs.
delays: {default: 50ms, effects: {conveyor.depart: 40s}}
