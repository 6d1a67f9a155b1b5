model: drift
resources:
  r:
    measured: {m: "0..2 = 0"}
    effects:
      drift: "m < 2 / m := m + 1"
    specs:
      low: "m < 2"
