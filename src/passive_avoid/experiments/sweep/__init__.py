"""Parameter sweeps over scene keys, run on Dask (``passive-avoid sweep``).

A sweep file (:mod:`.spec`) names a base scene (point-mass noise sweep or Panda), axes of
values at dotted scene paths, epochs per point and the controllers to compare. Each task
(:mod:`.tasks`) is one block of epochs of one point, with a seed derived from (base seed,
point, block), so the results depend neither on the scheduling nor on the number of
workers. :func:`run_sweep` (:mod:`.engine`) runs the tasks on a ``dask.distributed``
cluster and writes each as it finishes (:mod:`.store`); a re-run computes only the
missing ones. :mod:`.report` writes the heatmaps, difference maps and line plots.

Needs the ``[sweep]`` extra (``dask[distributed]``, ``pyarrow``) to run tasks; reading
sweep files needs neither. ``docs/tuning.md`` uses the shipped sweeps to choose gains.
"""

from .spec import (
    BUILTIN_SWEEPS,
    Axis,
    Block,
    ReportSpec,
    Sweep,
    SweepError,
    builtin_sweep_path,
    load_sweep,
    sweep_from_dict,
)
from .tasks import Task, TaskResult, run_task, sweep_tasks, task_seed

INSTALL_HINT = 'install the sweep extra: pip install "passive-avoid[sweep]"'


def require_dask() -> None:
    """Raise :class:`~passive_avoid.exceptions.InvalidParameterError` unless
    ``dask.distributed`` and ``pyarrow`` import."""
    from ...exceptions import InvalidParameterError

    try:
        import distributed  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError as error:
        raise InvalidParameterError(f"sweep: {error.name} is missing; {INSTALL_HINT}") from error


def run_sweep(*args, **kwargs):
    """:func:`.engine.run_sweep` (imported on first use: it needs ``[sweep]``)."""
    require_dask()
    from .engine import run_sweep as run

    return run(*args, **kwargs)


__all__ = [
    "BUILTIN_SWEEPS",
    "Axis",
    "Block",
    "ReportSpec",
    "Sweep",
    "SweepError",
    "Task",
    "TaskResult",
    "builtin_sweep_path",
    "load_sweep",
    "require_dask",
    "run_sweep",
    "run_task",
    "sweep_from_dict",
    "sweep_tasks",
    "task_seed",
]
