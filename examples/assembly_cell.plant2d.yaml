# plant2d layout of assembly_cell.yaml (metres, side view, y up): the AGV brings the engine
# from the right to the station at x = 3; the kit rack is on the left, the tool stands on
# the right above the AGV's track; the operator stands away (far left), left of the engine
# (by the rack and bolts b1-b3) or right of it (filters, b4-b6). Poses are where the tool
# flange goes: over a tool's top on its stand, over the frame on the rack or the engine, and
# the nutrunner's tip on each bolt. Try:
#   seqplan run examples/assembly_cell.yaml --plant plant2d --virtual
world:
  dt: 0.008333333
  bounds: [-1.5, 0.0, 9.3, 2.7]
  floor: 0.0
agvs:
  agv: {outside: 8.5, station: 3.0, y: 0.15, size: [1.4, 0.3], speed: 1.0,
        drive: agv.drive, dest: agv.dest, at: agv.at}
engines:
  engine:
    agv: agv
    size: [1.0, 0.6]
    tighten: 2.0           # seconds of the nutrunner on a bolt
    bolts: {b1: [-0.45, 0.384], b2: [-0.3, 0.384], b3: [-0.15, 0.384],
            b4: [0.15, 0.384], b5: [0.3, 0.384], b6: [0.45, 0.384]}   # on the frame's top
    bolts_in: engine.bolts_in
    filters: engine.filters
    b1: engine.b1
    b2: engine.b2
    b3: engine.b3
    b4: engine.b4
    b5: engine.b5
    b6: engine.b6
racks:
  rack: {at: [1.0, 0.8], width: 1.2}
frames:
  frame: {rack: rack, size: [1.0, 0.08], at: frame.at}
stands:
  gstand: {at: [5.0, 1.6]}
  stand_a: {at: [5.6, 1.6]}
  stand_b: {at: [6.2, 1.6]}
tools:
  gripper: {kind: gripper, stand: gstand, size: [0.2, 0.15],
            close: gripper.close, holding: gripper.holding, docked: gripper.docked}
  nutrunner: {kind: nutrunner, stand: stand_a, stands: [stand_a, stand_b], size: [0.1, 0.3],
              run: nutrunner.run, running: nutrunner.running, at: nutrunner.at}
robots:
  robot:
    home: home
    speed: 1.5
    travel: 2.3            # every move: up to this height, across, down
    clearance: 0.4         # it stops below travel height while a person is this close
    poses:
      home: [4.0, 2.3]
      gstand: [5.0, 1.765]
      stand_a: [5.6, 1.915]
      stand_b: [6.2, 1.915]
      rack: [1.0, 1.05]
      engine: [3.0, 1.15]
      b1: [2.55, 1.286]
      b2: [2.7, 1.286]
      b3: [2.85, 1.286]
      b4: [3.15, 1.286]
      b5: [3.3, 1.286]
      b6: [3.45, 1.286]
    target: robot.ref
    pose: robot.act
    lock: robot.lock
    locked: robot.locked
    tool: robot.tool
cameras:
  camera: {view: [5.3, 1.5, 6.5, 2.1], stands: [stand_a, stand_b],
           trigger: camera.trigger, found: camera.found}
operators:
  operator:
    start: [-1.0, 0.9]
    places: {away: [-1.0, 0.9], left: [1.9, 0.9], right: [4.2, 0.9]}
    speed: 1.2             # walking, m/s
    work: 2.0              # seconds per bolt by hand (placing bolts, filters: twice that)
    jitter: 0.1            # each piece of work ± up to 10 %, from --seed
    task: operator.task
    at: operator.at
    guiding: operator.guiding
    tasks:
      none: {go: away}
      lift: {go: left, guide: frame}
      place_bolts: {go: left, place_bolts: true}
      bolts_left: {go: left, tighten: [b1, b2, b3]}
      bolts_right: {go: right, tighten: [b4, b5, b6]}
      mount_filters: {go: right, filters: true}
zones:
  station: {rect: [1.5, 0.0, 4.5, 2.6]}   # the safety zone round the engine: the operator works in it
