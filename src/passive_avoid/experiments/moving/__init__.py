"""Beyond the paper: obstacles that move (``docs/moving_obstacles.md``).

:func:`run_moving_study` runs the point-mass study on ``scenes/moving_obstacles.toml``;
:func:`moving_claims` decides its claims; :mod:`.report` and :mod:`.figures` turn it into
its own report section (``passive-avoid reproduce --only moving_obstacles``).
"""

from .study import MOVING_SCENE, MovingResult, StudySpec, run_moving_study, total_steps

__all__ = ["MOVING_SCENE", "MovingResult", "StudySpec", "run_moving_study", "total_steps"]
