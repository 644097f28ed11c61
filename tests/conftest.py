import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "default",
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile("thorough", max_examples=1000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def pytest_addoption(parser):
    parser.addoption(
        "--run-slow",
        action="store_true",
        default=False,
        help="also run the tests marked slow (the soak test, tests/test_soak.py)",
    )


def pytest_collection_modifyitems(config, items):
    """Skip ``@pytest.mark.slow`` tests unless asked for: ``--run-slow`` or a ``-m``
    expression that names the marker (``-m slow``)."""
    if config.getoption("--run-slow") or "slow" in (config.getoption("markexpr") or ""):
        return
    skip = pytest.mark.skip(reason="slow soak test: run with `pytest -m slow` or --run-slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
