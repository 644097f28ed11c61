"""The paper's robot experiment (sec. V-D, tab:evaluation_on_robot_arm) in MuJoCo.

Built on :mod:`passive_avoid.robots.panda`; every parameter comes from a Panda scene file
(the built-in ``panda``, see :mod:`passive_avoid.experiments.scenes.panda`). Modules:
:mod:`.push` (the seeded per-trial draws), :mod:`.trial` (one closed-loop trial),
:mod:`.metrics`, :mod:`.experiment` (:func:`run_experiment`), :mod:`.results`, and the
outputs :mod:`.report`, :mod:`.figures`, :mod:`.video`; :mod:`.cli` is
``passive-avoid panda``. Importing this package does not import MuJoCo.
"""
