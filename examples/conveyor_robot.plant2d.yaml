# plant2d layout of conveyor_robot.yaml: where things stand (metres, side view, y up) and
# which body or sensor serves which model variable. Try:
#   seqplan run examples/conveyor_robot.yaml --plant plant2d --virtual
world:
  dt: 0.008333333          # 1/120 s, fixed
  gravity: 9.81
  bounds: [-0.1, 0.0, 3.0, 1.7]
  floor: 0.0
belts:
  belt: {from: [0.0, 0.8], to: [2.0, 0.8], speed: 0.5, motor: conveyor.motor}
walls:
  end_stop: {from: [1.92, 0.82], to: [1.92, 0.95]}     # keeps the product under the end eye
products:
  p1: {at: [0.2, 0.872], size: [0.12, 0.1], color: random}   # red or green, from --seed
eyes:
  eye_start: {at: [0.2, 0.85], size: [0.02, 0.04], sees: conveyor.s1}
  eye_end: {at: [1.84, 0.85], size: [0.02, 0.04], sees: conveyor.s2}
bins:
  bin: {at: [2.5, 0.3], size: [0.5, 0.4], full: bin.full}
robots:
  robot:
    home: home
    poses: {home: [2.2, 1.5], conveyor: [1.85, 0.99], bin: [2.5, 0.9]}
    speed: 1.0             # m/s along each leg of a move
    travel: 1.3            # up to this height, across, down
    reach: 0.1             # the jaws take a product whose top is this close
    target: robot.ref
    pose: robot.act        # reported only once the arm is there
    grip: robot.grip
    holding: robot.holding
cameras:
  camera:
    view: [1.75, 0.8, 1.95, 1.0]
    colors: [red, green]
    trigger: camera.snap
    color: camera.color
