"""The built-in 2D physics cell (pymunk).

Owns the conveyor, products, sensors, robot, tools, bin and operator; the
plant's driver and fault injection; and its rendering for the dashboard and to
PNG.
"""
