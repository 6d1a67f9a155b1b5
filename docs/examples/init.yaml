resources:
  r:
    goal: {g: bool = true}
    specs:
      off: "!g"
