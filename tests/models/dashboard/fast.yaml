# Effects in 50 ms: the cell is done in well under a second.
delays: {default: 50ms}
