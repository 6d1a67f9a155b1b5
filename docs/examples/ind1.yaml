resources:
  r:
    goal: {b: bool = false}
    controlled:
      c1: *b / b := true
