"""The package itself: what ``import passive_avoid`` loads, and its public names."""

import subprocess
import sys

import passive_avoid as pa


def test_importing_the_library_loads_no_experiments_simulator_or_plotting():
    code = (
        "import sys, passive_avoid\n"
        "heavy = ('matplotlib', 'mujoco', 'tqdm', 'numba', 'dask', 'distributed', 'pyarrow')\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in heavy "
        "or m.startswith('passive_avoid.experiments')))\n"
    )
    loaded = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.strip()
    assert loaded == "[]"


def test_the_public_names_resolve():
    for name in pa.__all__:
        assert getattr(pa, name) is not None, name
    assert pa.__version__
