# A person's station, for the dashboard's acknowledge key (`k`): the plan asks the worker to
# put the product on the belt (a work instruction), and the worker's work is an effect that
# the dashboard acknowledges.
model: station
defaults: {effect_timeout: 60s}
resources:
  worker:
    operator: true
    doc: "the person at the station"
    goal: {task: "{none, place} = none"}
    measured: {placed: bool = false}
    controlled:
      ask_place: {do: "task == none && !placed / task := place", doc: "put the product on the belt"}
    effects:
      place: {do: "task == place && !placed / placed := true", doc: "the product is on the belt"}
decisions:
  product: "{waiting, loaded} = waiting"
operations:
  put: {pre: "product == waiting", goal: "worker.placed", effects: "product := loaded"}
intentions:
  load: {goal: "product == loaded", start: true}
