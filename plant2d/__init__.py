"""The built-in 2D physics cell (pymunk): `seqplan run MODEL --plant plant2d`.

`layout` reads a cell's layout (where things stand, which body serves which model
variable); `world` is the physics (belt, products, sensors, bin, robot, tools, camera, AGV,
engine, frame, operator) and its faults; `drivers` puts one driver per resource on it;
`faults` reads its fault scripts; `scene` is what the renderers draw. See docs/plant2d.md.
"""
