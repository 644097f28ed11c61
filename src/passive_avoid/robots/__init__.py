"""Robots the controllers drive in simulation: :mod:`passive_avoid.robots.panda` (MuJoCo)."""
