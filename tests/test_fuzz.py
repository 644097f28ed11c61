"""Malformed input to every public entry point.

Every case must either raise the documented exception (a subclass of
:class:`passive_avoid.exceptions.InvalidInputError` whose message names the argument and
what was expected) or return finite values equal to those of the same numbers given as a
contiguous float64 array; never another exception (a ``BufferError`` from the compiled
core, an ``IndexError`` from NumPy, ...), a crash or a NaN.

The policy (see ``passive_avoid._validation``): real dtypes of any kind, byte order and
layout are accepted; complex, **bool**, string, object and ``None`` raise ``DTypeError``;
ragged input, 0-d input, shape ``(0,)`` and a wrong last axis raise ``ShapeError``;
NaN, +-inf and magnitudes above 1e150 raise ``NonFiniteError``; an empty batch ``(0, N)``
returns empty results. Entry points covered (``ENTRIES``, ``MATRIX_ENTRIES``,
``VECTOR_PARAMETERS``, ``SCALAR_PARAMETERS``, ``COUNT_PARAMETERS``, ``FLAGS`` and the
scene tests): ObstacleSet.evaluate / gamma / normal / reference_direction / distance /
min_gamma / min_distance / velocity / step / set_pose / __init__, the shape constructors
(Ellipsoid, Cuboid, StarShape, rotations), ModulationAvoider (__call__ with and without
geometry, evaluate), LinearAttractor / ConstantVelocity / RotatedLinear / CallableField,
both controllers' force / damping / diagnostics and constructors, orthonormal_basis,
PointMass (constructor, step, acceleration), simulate, the analysis functions, and
scene loading (scene_from_toml, scene_from_dict, load_scene).
"""

from __future__ import annotations

import contextlib
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import passive_avoid as pa
from passive_avoid import analysis
from passive_avoid.avoidance import CallableField
from passive_avoid.exceptions import (
    DTypeError,
    InvalidGeometryError,
    InvalidInputError,
    InvalidParameterError,
    NonFiniteError,
    ShapeError,
)
from passive_avoid.experiments.scenes import (
    BUILTIN_SCENES,
    SceneError,
    builtin_scene_path,
    load_scene,
    scene_from_dict,
    scene_from_toml,
)

N = 2
LIMIT = 1e150  # passive_avoid._core.MAX_MAGNITUDE, the documented supported magnitude


def _scene() -> pa.ObstacleSet:
    return pa.ObstacleSet(
        [
            pa.Ellipsoid([0.0, 0.0], [1.0, 0.5], margin=0.1),
            pa.Cuboid([2.5, 1.0], [1.0, 1.0], margin=0.2),
            pa.Cuboid([-2.5, -1.0], [0.8, 1.2], rotation=0.3, distance="ray"),
            pa.StarShape([0.0, 3.0], 0.6, 0.2, 4),
        ]
    )


SCENE = _scene()
MOVING = pa.ObstacleSet(
    [pa.Ellipsoid([0.0, 0.0], [1.0, 0.5], linear_velocity=[0.3, 0.0], angular_velocity=0.5)]
)
DS = pa.ModulationAvoider(pa.LinearAttractor([4.0, 0.0], max_speed=1.0), SCENE)
DS_CALLABLE = pa.ModulationAvoider(lambda x: 0.5 * (np.array([4.0, 0.0]) - x), SCENE)
AWARE = pa.ObstacleAwareController(SCENE, 200.0, 100.0, 20.0)
BASELINE = pa.VelocityPreservingController(100.0, 20.0)
PLANT = pa.PointMass(1.0, 0.01)
PLANT_MATRIX = pa.PointMass(np.array([[2.0, 0.5], [0.5, 1.0]]), 0.01)
D2 = np.array([[3.0, 1.0], [1.0, 2.0]])
REGION = analysis.non_passive_region(D2, [0.5, 1.0])

# a good batch (4, N) of dyadic numbers (exact in float32 and as strings)
GOOD = {
    "x": np.array([[1.5, 1.5], [-2.0, 0.25], [0.25, -1.75], [3.0, 3.0]]),
    "xdot": np.array([[0.5, -0.25], [0.0, 0.0], [-1.0, 2.0], [0.125, 0.5]]),
    "f": np.array([[1.0, 0.0], [0.0, 0.0], [0.5, 0.5], [-0.25, 1.0]]),
}
GOOD["force"] = GOOD["xdot"] * 8.0
GOOD["first"], GOOD["second"] = GOOD["f"] + [0.0, 0.5], GOOD["xdot"]
GOOD["x0"], GOOD["v0"] = GOOD["x"], GOOD["xdot"]
GOOD["velocity"] = GOOD["external_force"] = GOOD["xdot"]


@dataclass(frozen=True)
class Entry:
    """A public function taking ``(..., N)`` batches as the arguments ``vectors``."""

    name: str
    call: Callable[..., Any]
    vectors: tuple[str, ...]
    scans: bool = True  # rejects NaN/inf (False: the documented no-scan path)
    batched: bool = True  # any (..., N) batch (False: (N,) or (B, N) only)
    optional: tuple[str, ...] = ()  # arguments for which None is a valid value
    free: bool = False  # any N >= 1 is accepted (a single argument, no object fixes N)
    broadcasts: bool = False  # batch shapes broadcast like NumPy (the analysis functions)
    defines: str | None = None  # the argument N is read from (None: fixed by an object)

    def __str__(self) -> str:
        return self.name


def _simulate(x0, v0):
    return pa.simulate(AWARE, DS, PLANT, x0, v0, steps=3, seed=0)


ENTRIES = [
    Entry("ObstacleSet.evaluate", lambda x: SCENE.evaluate(x), ("x",)),
    Entry("ObstacleSet.gamma", lambda x: SCENE.gamma(x), ("x",)),
    Entry("ObstacleSet.normal", lambda x: SCENE.normal(x), ("x",)),
    Entry("ObstacleSet.reference_direction", lambda x: SCENE.reference_direction(x), ("x",)),
    Entry("ObstacleSet.distance", lambda x: SCENE.distance(x), ("x",)),
    Entry("ObstacleSet.min_gamma", lambda x: SCENE.min_gamma(x), ("x",)),
    Entry("ObstacleSet.min_distance", lambda x: SCENE.min_distance(x), ("x",)),
    Entry("ObstacleSet.velocity", lambda x: MOVING.velocity(x), ("x",)),
    Entry("empty ObstacleSet.evaluate", lambda x: pa.ObstacleSet(dimension=2).evaluate(x), ("x",)),
    Entry("ModulationAvoider", lambda x: DS(x), ("x",)),
    Entry("ModulationAvoider(callable base)", lambda x: DS_CALLABLE(x), ("x",)),
    Entry("ModulationAvoider.evaluate", lambda x: DS.evaluate(x), ("x",), scans=False),
    Entry("LinearAttractor", lambda x: pa.LinearAttractor([4.0, 0.0], max_speed=1.0)(x), ("x",)),
    Entry("ConstantVelocity", lambda x: pa.ConstantVelocity([1.0, -0.5])(x), ("x",)),
    Entry("RotatedLinear", lambda x: pa.RotatedLinear([3.0, 0.0], -0.5, speed=5.0)(x), ("x",)),
    Entry(
        "CallableField", lambda x: CallableField(lambda p: -p)(x), ("x",), free=True, defines="x"
    ),
    Entry("ObstacleAwareController.force", AWARE.force, ("x", "xdot", "f")),
    Entry("ObstacleAwareController.damping", AWARE.damping, ("x", "xdot", "f")),
    Entry("ObstacleAwareController.diagnostics", AWARE.diagnostics, ("x", "xdot", "f")),
    Entry("VelocityPreservingController.force", BASELINE.force, ("x", "xdot", "f"), defines="f"),
    Entry(
        "VelocityPreservingController.damping", BASELINE.damping, ("x", "xdot", "f"), defines="f"
    ),
    Entry(
        "VelocityPreservingController.diagnostics",
        BASELINE.diagnostics,
        ("x", "xdot", "f"),
        defines="f",
    ),
    Entry(
        "orthonormal_basis",
        pa.orthonormal_basis,
        ("first", "second"),
        optional=("second",),
        defines="first",
    ),
    Entry("PointMass.step", PLANT.step, ("x", "xdot", "force"), defines="x"),
    Entry("PointMass(matrix).step", PLANT_MATRIX.step, ("x", "xdot", "force")),
    Entry("PointMass.acceleration", PLANT_MATRIX.acceleration, ("force",)),
    Entry("simulate", _simulate, ("x0", "v0"), batched=False, optional=("v0",)),
    Entry(
        "kinetic_energy",
        lambda xdot: analysis.kinetic_energy(xdot, 2.0),
        ("xdot",),
        free=True,
        defines="xdot",
    ),
    Entry(
        "passivity_margin",
        lambda xdot, f: analysis.passivity_margin(xdot, D2, f),
        ("xdot", "f"),
        broadcasts=True,
        defines="xdot",
    ),
    Entry(
        "energy_rate",
        lambda xdot, f, external_force: analysis.energy_rate(xdot, D2, f, external_force),
        ("xdot", "f", "external_force"),
        optional=("external_force",),
        broadcasts=True,
        defines="xdot",
    ),
    Entry("non_passive_region", lambda f: analysis.non_passive_region(D2, f), ("f",)),
    Entry("NonPassiveRegion.contains", REGION.contains, ("velocity",)),
]


def arrays_of(result: Any) -> list[np.ndarray]:
    """Every numeric array in a result (arrays, named tuples, Trajectory)."""
    if isinstance(result, np.ndarray | np.generic):
        return [np.asarray(result)]
    if isinstance(result, tuple):
        return [a for item in result for a in arrays_of(item)]
    return []


def call(entry: Entry, **replace: Any) -> Any:
    return entry.call(**{name: replace.get(name, GOOD[name]) for name in entry.vectors})


def reference(entry: Entry) -> list[np.ndarray]:
    return arrays_of(call(entry))


def with_value(value: float, where=(1, 0)) -> np.ndarray:
    bad = GOOD["x"].copy()
    bad[where] = value
    return bad


@contextlib.contextmanager
def raises_exactly(kind: type, name: str, *fragments: str):
    """The block raises exactly ``kind`` (not a subclass, not a sibling) with a message
    naming ``name`` and containing each of ``fragments``. Anything that is not an
    InvalidInputError propagates and fails the test."""
    with pytest.raises(InvalidInputError) as info:
        yield info
    error = info.value
    assert type(error) is kind, f"expected {kind.__name__}, got {error!r}"
    message = str(error)
    assert re.search(rf"(^|\W){re.escape(name)}(\W|$)", message), (name, message)
    for fragment in fragments:
        assert fragment in message, (fragment, message)


# --------------------------------------------------------------------------------------
# values: NaN, +-inf, beyond the supported magnitude


VALUE_CASES = {
    "nan": np.nan,
    "+inf": np.inf,
    "-inf": -np.inf,
    "1e300": 1e300,
    "-1.01e150": -1.01e150,
}


@pytest.mark.parametrize("case", VALUE_CASES)
@pytest.mark.parametrize("entry", [e for e in ENTRIES if e.scans], ids=str)
def test_non_finite_and_huge_values_are_rejected(entry, case):
    for name in entry.vectors:
        fragment = "NaN or infinite" if case != "1e300" and "e150" not in case else "exceed"
        with raises_exactly(NonFiniteError, name, fragment):
            call(entry, **{name: with_value(VALUE_CASES[case])})


def test_values_at_the_supported_magnitude_are_accepted_and_finite():
    x = np.array([[LIMIT, -LIMIT], [LIMIT, 3.0], [-1e149, 1e149]])
    geometry = SCENE.evaluate(x)
    assert all(np.all(np.isfinite(a)) for a in geometry)
    f = pa.ModulationAvoider(pa.LinearAttractor([4.0, 0.0], max_speed=1.0), SCENE)(x)
    np.testing.assert_allclose(np.linalg.norm(f, axis=-1), 1.0)  # capped base, far away
    xdot = np.array([[-1e149, 1e149]] * 3)
    force = pa.ObstacleAwareController(SCENE, 200.0, 100.0, 20.0, max_force=50.0).force(x, xdot, f)
    np.testing.assert_allclose(np.linalg.norm(force, axis=-1), 50.0)  # capped, no overflow
    state = PLANT.step(x, xdot, force)
    np.testing.assert_allclose(state.position, x + 0.01 * xdot)
    np.testing.assert_allclose(state.velocity, xdot + 0.01 * force)


# --------------------------------------------------------------------------------------
# dtypes


DTYPE_CASES = {
    "complex": lambda good: good.astype(complex),
    "complex, zero imaginary part": lambda good: good + 0j,
    "bool": lambda good: good > 0,
    "bool list": lambda good: (good > 0).tolist(),
    "str": lambda good: good.astype(str),
    "str list": lambda good: good.astype(str).tolist(),
    "bytes": lambda good: good.astype(bytes),
    "object of floats": lambda good: good.astype(object),
    "object with None": lambda good: np.array([[1.0, None]] * len(good), dtype=object),
    "None": lambda good: None,
    "a string": lambda good: "1.5, 2.0",
    "dict": lambda good: {"x": 1.0},
    "datetime": lambda good: good.astype("datetime64[s]"),
    "structured": lambda good: np.zeros(len(good), dtype=[("a", float), ("b", float)]),
}


@pytest.mark.parametrize("case", DTYPE_CASES)
@pytest.mark.parametrize("entry", ENTRIES, ids=str)
def test_wrong_dtypes_are_rejected(entry, case):
    for name in entry.vectors:
        if case == "None" and name in entry.optional:
            continue  # None means "not given" (tested with the defaults elsewhere)
        with raises_exactly(DTypeError, name, "expected real numbers"):
            call(entry, **{name: DTYPE_CASES[case](GOOD[name])})


# --------------------------------------------------------------------------------------
# shapes


SHAPE_CASES = {
    "0-d array": np.float64(1.0),
    "Python float": 1.0,
    "empty vector (0,)": np.zeros(0),
    "empty list": [],
    "wrong last axis (4, 3)": np.zeros((4, 3)),
    "wrong last axis (3,)": np.zeros(3),
    "wrong last axis (4, 1)": np.zeros((4, 1)),
    "transposed (2, 4)": np.zeros((2, 4)),
    "(4, 0)": np.zeros((4, 0)),
    "ragged": [[1.0, 2.0], [3.0]],
}
WRONG_AXIS = ("wrong last axis (4, 3)", "wrong last axis (3,)", "wrong last axis (4, 1)",
              "transposed (2, 4)")  # fmt: skip


@pytest.mark.parametrize("case", SHAPE_CASES)
@pytest.mark.parametrize("entry", ENTRIES, ids=str)
def test_wrong_shapes_are_rejected(entry, case):
    value = SHAPE_CASES[case]
    for name in entry.vectors:
        if entry.free and case in WRONG_AXIS:  # any N >= 1 is fine here: same as floats
            result = arrays_of(entry.call(**{name: value}))
            assert result and all(np.all(np.isfinite(r)) for r in result)
            continue
        if case == "ragged":
            fragment = "regular nested sequence"
        elif name == entry.defines:
            # N is read from this argument: "(..., N) with N >= 1", or a partner's
            # "xdot: expected shape (..., 3) to match x"
            fragment = "expected shape (...,"
        else:
            fragment = "expected shape (..., 2)"
        with raises_exactly(ShapeError, name, fragment):
            call(entry, **{name: value})


MISMATCHES = {
    "(N,) with (1, N)": ((2,), (1, 2)),
    "(1, N) with (N,)": ((1, 2), (2,)),
    "(2, 3, N) with (6, N)": ((2, 3, 2), (6, 2)),
    "(4, N) with (5, N)": ((4, 2), (5, 2)),
    "(4, N) with (0, N)": ((4, 2), (0, 2)),
    "(3, 1, N) with (4, N)": ((3, 1, 2), (4, 2)),
}


@pytest.mark.parametrize("case", MISMATCHES)
@pytest.mark.parametrize(
    "entry", [e for e in ENTRIES if len(e.vectors) > 1 and e.batched], ids=str
)
def test_mismatched_batch_shapes_are_rejected(entry, case):
    first, second = MISMATCHES[case]
    for name in entry.vectors[1:]:
        values = {n: np.ones(first) for n in entry.vectors}
        values[name] = np.ones(second)
        if entry.broadcasts:
            try:  # the analysis functions broadcast batch shapes like NumPy
                expected = np.broadcast_shapes(first[:-1], second[:-1])
            except ValueError:
                with raises_exactly(ShapeError, name, "do not broadcast"):
                    entry.call(**values)
            else:
                assert entry.call(**values).shape == expected
            continue
        with raises_exactly(ShapeError, name, "batch shape"):
            entry.call(**values)


def test_analysis_functions_reject_batches_that_do_not_broadcast():
    with raises_exactly(ShapeError, "f", "do not broadcast"):
        analysis.passivity_margin(np.ones((4, 2)), D2, np.ones((5, 2)))
    with raises_exactly(ShapeError, "damping", "do not broadcast"):
        analysis.passivity_margin(np.ones((4, 2)), np.stack([D2] * 3), np.ones((4, 2)))


def test_simulate_rejects_mismatched_starts():
    with raises_exactly(ShapeError, "v0", "(2,) or x0's (4, 2)"):
        _simulate(GOOD["x"], np.zeros((3, 2)))
    with raises_exactly(ShapeError, "x0", "(N,) or (B, N)"):
        _simulate(np.zeros((2, 3, 2)), None)
    with raises_exactly(ShapeError, "impulses[0].force", "(2,) or (4, 2)"):
        pa.simulate(
            AWARE, DS, PLANT, GOOD["x"], steps=3, impulses=[pa.Impulse(1, np.ones((3, 2)))]
        )


@pytest.mark.parametrize("entry", [e for e in ENTRIES if e.batched], ids=str)
@pytest.mark.parametrize("batch", [(0,), (3, 0), (0, 5)])
def test_empty_batches_give_empty_results(entry, batch):
    empty = arrays_of(entry.call(**{name: np.zeros((*batch, N)) for name in entry.vectors}))
    single = arrays_of(entry.call(**{name: np.zeros((1, N)) for name in entry.vectors}))
    assert empty and len(empty) == len(single)
    for out, one in zip(empty, single, strict=True):
        if one.shape[:1] == (1,):  # a per-point output
            assert out.size == 0 and out.shape[: len(batch)] == batch
            assert out.shape[len(batch) :] == one.shape[1:]
        else:  # independent of the batch (e.g. the axes of a region for one D)
            np.testing.assert_array_equal(out, one)


def test_simulate_with_zero_agents():
    run = _simulate(np.zeros((0, N)), None)
    assert run.position.shape == (4, 0, N)
    assert run.force_norm.shape == (3, 0) and run.final_position.shape == (0, N)


@pytest.mark.parametrize("entry", [e for e in ENTRIES if e.batched], ids=str)
def test_batches_with_several_leading_axes(entry):
    rng = np.random.default_rng(7)
    shape = (2, 3, 1, 2)
    values = {name: rng.uniform(-3.0, 3.0, (*shape, N)) for name in entry.vectors}
    result = arrays_of(entry.call(**values))
    flat = arrays_of(entry.call(**{k: v.reshape(-1, N) for k, v in values.items()}))
    for deep, rows in zip(result, flat, strict=True):
        if rows.shape[:1] == (math.prod(shape),):
            assert deep.shape[: len(shape)] == shape
            np.testing.assert_array_equal(deep.reshape(rows.shape), rows)
        else:  # a per-set value (a broadcast parameter of a region): unchanged
            np.testing.assert_array_equal(deep, rows)
        assert not np.any(np.isnan(deep))


PARALLEL = ("ObstacleSet.evaluate", "ObstacleSet.velocity", "ModulationAvoider",
            "ModulationAvoider(callable base)", "LinearAttractor", "ObstacleAwareController.force",
            "ObstacleAwareController.damping", "ObstacleAwareController.diagnostics",
            "VelocityPreservingController.force", "PointMass.step")  # fmt: skip


@pytest.mark.parametrize("entry", [e for e in ENTRIES if e.name in PARALLEL], ids=str)
def test_large_batches_use_the_parallel_kernels_with_the_same_numbers(entry):
    rng = np.random.default_rng(3)
    count = 1300  # above the parallel threshold (512)
    values = {name: rng.uniform(-4.0, 4.0, (count, N)) for name in entry.vectors}
    together = arrays_of(entry.call(**values))
    pieces = [
        arrays_of(entry.call(**{k: v[start : start + 100] for k, v in values.items()}))
        for start in range(0, count, 100)
    ]  # batches of 100 run the serial kernels
    for index, out in enumerate(together):
        if out.shape[:1] != (count,):
            continue
        serial = np.concatenate([piece[index] for piece in pieces])
        np.testing.assert_allclose(out, serial, rtol=1e-13, atol=1e-13)
        assert np.all(np.isfinite(out))


# --------------------------------------------------------------------------------------
# memory layouts and real dtypes: the same numbers


def _fortran(a):
    return np.asfortranarray(a)


def _strided(a):
    wide = np.zeros((a.shape[0], 2 * a.shape[1]))
    wide[:, ::2] = a
    return wide[:, ::2]


def _read_only(a):
    b = a.copy()
    b.flags.writeable = False
    return b


def _byte_swapped(a):
    return a.astype(a.dtype.newbyteorder(">" if np.little_endian else "<"))


def _reversed_rows(a):
    return a[::-1].copy()[::-1]


def _matrix_subclass(a):
    return np.asmatrix(a)


LAYOUTS = {
    "Fortran order": _fortran,
    "strided view": _strided,
    "negative strides": _reversed_rows,
    "read-only": _read_only,
    "byte-swapped": _byte_swapped,
    "float32": lambda a: a.astype(np.float32),
    "float16": lambda a: a.astype(np.float16),
    "longdouble": lambda a: a.astype(np.longdouble),
    "nested list": lambda a: a.tolist(),
    "tuple of tuples": lambda a: tuple(map(tuple, a)),
    "np.matrix": _matrix_subclass,
    "unaligned": lambda a: np.frombuffer(b"\0" + a.tobytes(), dtype=a.dtype, offset=1).reshape(
        a.shape
    ),
}


@pytest.mark.filterwarnings("ignore:the matrix subclass:PendingDeprecationWarning")
@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("entry", ENTRIES, ids=str)
def test_layouts_give_the_same_numbers_as_contiguous_float64(entry, layout):
    expected = reference(entry)
    transform = LAYOUTS[layout]
    for name in (*entry.vectors, None):  # each argument alone, then all at once
        names = entry.vectors if name is None else (name,)
        result = arrays_of(call(entry, **{n: transform(GOOD[n]) for n in names}))
        assert len(result) == len(expected)
        for got, want in zip(result, expected, strict=True):
            np.testing.assert_array_equal(got, want)
            assert got.dtype == want.dtype
    # the inputs were not modified
    np.testing.assert_array_equal(GOOD["x"][0], [1.5, 1.5])


def test_integer_input_equals_float_input():
    x = np.array([[1, 2], [-3, 0]])
    np.testing.assert_array_equal(DS(x), DS(x.astype(float)))
    np.testing.assert_array_equal(DS(x.astype(np.uint8) * 0 + 2), DS(np.full((2, 2), 2.0)))
    np.testing.assert_array_equal(AWARE.force(x, x, x), AWARE.force(*(x.astype(float),) * 3))


def test_results_do_not_alias_the_inputs():
    x = GOOD["x"].copy()
    state = PLANT.step(x, GOOD["xdot"], GOOD["force"])
    state.position[:] = 0.0
    np.testing.assert_array_equal(x, GOOD["x"])


# --------------------------------------------------------------------------------------
# hypothesis: arbitrary arrays into the main entry points


ANY_DTYPE = st.one_of(
    hnp.scalar_dtypes(),
    hnp.byte_string_dtypes(max_len=3),
    hnp.unicode_string_dtypes(max_len=3),
    hnp.scalar_dtypes().map(lambda d: d.newbyteorder(">") if d.kind in "fiuc" else d),
)
ANY_ARRAY = hnp.arrays(
    ANY_DTYPE, hnp.array_shapes(min_dims=0, max_dims=4, min_side=0, max_side=3)
) | hnp.arrays(
    st.sampled_from([np.float64, np.float32, np.int64]),
    hnp.array_shapes(min_dims=1, max_dims=3, min_side=0, max_side=4).map(lambda s: (*s, N)),
    elements={"allow_nan": True, "allow_infinity": True},
)

FUZZED = [
    e
    for e in ENTRIES
    if e.name
    in (
        "ObstacleSet.evaluate",
        "ModulationAvoider",
        "ModulationAvoider(callable base)",
        "RotatedLinear",
        "ObstacleAwareController.force",
        "ObstacleAwareController.diagnostics",
        "VelocityPreservingController.force",
        "PointMass.step",
        "orthonormal_basis",
        "kinetic_energy",
    )
]


def expected_error(array: np.ndarray, free: bool = False) -> type | None:
    """The documented error for ``array`` as an ``(..., N)`` argument, or None (``free``:
    any N >= 1 is valid)."""
    if array.dtype.kind not in "fiu":
        return DTypeError
    if array.ndim == 0 or (array.shape[-1] != N and not (free and array.shape[-1] >= 1)):
        return ShapeError
    values = array.astype(np.float64)
    if not np.all(np.abs(values) <= LIMIT):
        return NonFiniteError
    return None


@pytest.mark.parametrize("entry", FUZZED, ids=str)
@given(value=ANY_ARRAY, position=st.integers(0, 2))
def test_arbitrary_arrays(entry, value, position):
    name = entry.vectors[position % len(entry.vectors)]
    valid_shape = value.ndim >= 1 and value.shape[-1] == N
    others = {
        n: np.zeros(value.shape) if valid_shape else GOOD[n] for n in entry.vectors if n != name
    }
    defining = name == entry.defines
    error = expected_error(value, entry.free or defining)
    if error in (None, NonFiniteError) and defining and not entry.free and value.shape[-1] != N:
        # N is read from this argument: its partners keep N = 2, and the shapes are checked
        # before the values
        error = ShapeError
    if error is not None:
        with raises_exactly(error, name):
            entry.call(**others, **{name: value})
        return
    result = arrays_of(entry.call(**others, **{name: value}))
    contiguous = np.ascontiguousarray(value, dtype=np.float64)
    expected = arrays_of(entry.call(**others, **{name: contiguous}))
    for got, want in zip(result, expected, strict=True):
        np.testing.assert_array_equal(got, want)
        assert not np.any(np.isnan(got))


# --------------------------------------------------------------------------------------
# (..., N, N) matrix arguments


MATRIX_ENTRIES = {
    "passivity_margin(damping)": lambda d: analysis.passivity_margin(GOOD["xdot"], d, GOOD["f"]),
    "non_passive_region(damping)": lambda d: analysis.non_passive_region(d, GOOD["f"][0]),
    "velocity_error_eigenvalues(damping)": lambda d: analysis.velocity_error_eigenvalues(
        d, 1.0, 0.01
    ),
    "kinetic_energy(mass)": lambda d: analysis.kinetic_energy(GOOD["xdot"], d),
}
MATRIX_NAME = {key: key.split("(")[1].rstrip(")") for key in MATRIX_ENTRIES}


@pytest.mark.parametrize("entry", MATRIX_ENTRIES)
def test_matrix_arguments(entry):
    call_it, name = MATRIX_ENTRIES[entry], MATRIX_NAME[entry]
    expected = arrays_of(call_it(D2))
    for bad, kind in [
        (np.full((2, 2), np.nan), NonFiniteError),
        (np.zeros((4, 2, 2)) + np.inf, NonFiniteError),
        (D2 * 1e300, NonFiniteError),
        (D2 > 0, DTypeError),
        (D2.astype(complex), DTypeError),
        (None, DTypeError),
        (np.zeros(2), ShapeError),
        (np.zeros((3, 3)), ShapeError),  # N = 2 is fixed by the other arguments
        (np.zeros((2, 3)), ShapeError),
        (np.zeros((0, 0)), ShapeError),
    ]:
        if entry.startswith("velocity_error") and np.shape(bad) == (3, 3):
            continue  # here D alone fixes N
        with raises_exactly(kind, name):
            call_it(bad)
    for layout in ("Fortran order", "read-only", "byte-swapped", "float32", "nested list"):
        for got, want in zip(arrays_of(call_it(LAYOUTS[layout](D2))), expected, strict=True):
            np.testing.assert_array_equal(got, want)


def test_non_passive_region_needs_a_symmetric_positive_definite_damping():
    with raises_exactly(InvalidParameterError, "damping", "symmetric"):
        analysis.non_passive_region([[1.0, 2.0], [0.0, 1.0]], [1.0, 0.0])
    with raises_exactly(InvalidParameterError, "damping", "positive definite"):
        analysis.non_passive_region([[1.0, 0.0], [0.0, -1.0]], [1.0, 0.0])
    with raises_exactly(InvalidParameterError, "samples"):
        REGION.boundary(1)


# --------------------------------------------------------------------------------------
# single-vector parameters of constructors


def _probe(obstacle: pa.Obstacle) -> np.ndarray:
    geometry = pa.ObstacleSet([obstacle]).evaluate(GOOD["x"])
    return np.concatenate([geometry.gamma.ravel(), geometry.normal.ravel()])


def _set_pose(center) -> np.ndarray:
    obstacles = _scene()
    obstacles.set_pose(1, center=center)
    return obstacles.gamma(GOOD["x"])


GOOD_VECTOR = np.array([0.25, 0.5])
VECTOR_PARAMETERS = {
    "center": lambda v: _probe(pa.Ellipsoid(v, [1.0, 1.0])),
    "semi_axes": lambda v: _probe(pa.Ellipsoid([0.0, 0.0], v)),
    "reference_point": lambda v: _probe(pa.Ellipsoid([0.0, 0.0], [1.0, 1.0], reference_point=v)),
    "linear_velocity": lambda v: pa.ObstacleSet(
        [pa.Ellipsoid([0.0, 0.0], [1.0, 1.0], linear_velocity=v)]
    ).velocity(GOOD["x"]),
    "axes_lengths": lambda v: _probe(pa.Cuboid([0.0, 0.0], v, margin=0.1)),
    "attractor": lambda v: pa.LinearAttractor(v)(GOOD["x"]),
    "velocity": lambda v: pa.ConstantVelocity(v)(GOOD["x"]),
    "RotatedLinear attractor": lambda v: pa.RotatedLinear(v, 0.3)(GOOD["x"]),
    "set_pose center": _set_pose,
    "star center": lambda v: _probe(pa.StarShape(v, 1.0, 0.3, 3)),
}


def _vector_name(key: str) -> str:
    return {"RotatedLinear attractor": "attractor"}.get(key, key.split()[-1])


@pytest.mark.parametrize("parameter", VECTOR_PARAMETERS)
def test_vector_parameters(parameter):
    build, name = VECTOR_PARAMETERS[parameter], _vector_name(parameter)
    expected = build(GOOD_VECTOR)
    assert np.all(np.isfinite(expected))
    for value in (np.nan, np.inf, -np.inf, 1e300):
        with raises_exactly(NonFiniteError, name):
            build(np.array([0.25, value]))
    for bad in (np.zeros(0), [], np.float64(0.5), np.zeros((2, 2)), [[0.25, 0.5]]):
        with raises_exactly(ShapeError, name):
            build(bad)
    optional = parameter in ("reference_point", "linear_velocity", "set_pose center")
    for case in ("complex", "bool", "str", "object with None", "None"):
        if case == "None" and optional:
            continue  # None: the default (center / at rest / keep the pose)
        with raises_exactly(DTypeError, name):
            build(DTYPE_CASES[case](GOOD_VECTOR[None])[0] if case != "None" else None)
    for layout in ("strided view", "read-only", "byte-swapped", "float32", "nested list"):
        got = build(LAYOUTS[layout](GOOD_VECTOR[None])[0])
        np.testing.assert_array_equal(got, expected)
    with pytest.raises(ShapeError):  # wrong length (a 3-D center names its partner)
        build(np.array([0.25, 0.5, 0.75]))


# --------------------------------------------------------------------------------------
# scalar parameters


BAD_SCALARS = {
    "nan": np.nan,
    "inf": np.inf,
    "-inf": -np.inf,
    "1e300": 1e300,
    "huge int": 10**400,
    "string": "1.0",
    "bool": True,
    "numpy bool": np.True_,
    "None": None,
    "complex": 1.0 + 1.0j,
    "list": [1.0],
    "1-element array": np.array([1.0]),
    "object": object(),
}

SCALAR_PARAMETERS = {
    "s_obstacle": lambda s: pa.ObstacleAwareController(SCENE, s, 100.0, 20.0),
    "s_follow": lambda s: pa.VelocityPreservingController(s, 20.0),
    "s_compliant": lambda s: pa.ObstacleAwareController(SCENE, 200.0, 100.0, s),
    "gamma_critical": lambda s: pa.ObstacleAwareController(SCENE, 200.0, 100.0, 20.0, s),
    "speed_critical": lambda s: pa.VelocityPreservingController(1.0, 1.0, speed_critical=s),
    "max_force": lambda s: pa.VelocityPreservingController(1.0, 1.0, max_force=s),
    "dt": lambda s: pa.PointMass(1.0, s),
    "margin": lambda s: pa.Ellipsoid([0.0, 0.0], [1.0, 1.0], margin=s),
    "distance_scaling": lambda s: pa.Cuboid([0.0, 0.0], [1.0, 1.0], distance_scaling=s),
    "radius": lambda s: pa.StarShape([0.0, 0.0], s, 0.1, 3),
    "amplitude": lambda s: pa.StarShape([0.0, 0.0], 1.0, s, 3),
    "gain": lambda s: pa.LinearAttractor([0.0, 0.0], gain=s),
    "max_speed": lambda s: pa.LinearAttractor([0.0, 0.0], max_speed=s),
    "angle": lambda s: pa.RotatedLinear([0.0, 0.0], s),
    "speed": lambda s: pa.RotatedLinear([0.0, 0.0], 0.1, speed=s),
    "ObstacleSet.step dt": lambda s: MOVING_COPY().step(s),
    "rotation": lambda s: pa.Cuboid([0.0, 0.0], [1.0, 1.0], rotation=s),
    "normal_damping": lambda s: analysis.collision_free_impact_speed(s, 0.1, 1.0),
    "impact_speed": lambda s: analysis.stopping_distance(s, 10.0, 1.0),
    "discrete_stability_bound dt": lambda s: analysis.discrete_stability_bound(1.0, s),
    "gains": lambda s: analysis.discrete_stability([s, 1.0], 1.0, 0.01),
}


def MOVING_COPY() -> pa.ObstacleSet:
    return pa.ObstacleSet([pa.Ellipsoid([0.0, 0.0], [1.0, 1.0], linear_velocity=[1e149, 0.0])])


@pytest.mark.parametrize("case", BAD_SCALARS)
@pytest.mark.parametrize("parameter", SCALAR_PARAMETERS)
def test_bad_scalar_parameters_are_rejected(parameter, case):
    name = parameter.split()[-1]
    value = BAD_SCALARS[case]
    if parameter == "rotation":  # an angle, or an array form: its own errors
        if case in ("list", "1-element array", "None"):
            return  # None is the identity; [1.0] is a (1,) "matrix": tested below
        kind = (
            DTypeError if case in ("string", "bool", "numpy bool", "complex", "object") else None
        )
        kind = kind or NonFiniteError
        with raises_exactly(kind, name):
            SCALAR_PARAMETERS[parameter](value)
        return
    if case == "None" and parameter in ("max_force", "max_speed", "speed"):
        assert SCALAR_PARAMETERS[parameter](value) is not None  # None: no cap
        return
    with pytest.raises(InvalidParameterError) as info:
        SCALAR_PARAMETERS[parameter](value)
    assert re.search(rf"(^|\W){re.escape(name)}\W", str(info.value)), str(info.value)


def test_scalar_parameters_accept_any_real_number_type():
    for value in (2, 2.0, np.float32(2.0), np.int8(2), np.uint64(2), np.array(2.0), 2.0**0):
        controller = pa.VelocityPreservingController(value, 1.0)
        assert type(controller.s_follow) is float
        assert controller.s_follow == float(value)


@given(
    st.one_of(
        st.none(),
        st.booleans(),
        st.text(max_size=3),
        st.complex_numbers(),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(min_value=-(10**400), max_value=10**400),
        st.lists(st.floats(), max_size=2),
        hnp.arrays(hnp.scalar_dtypes(), hnp.array_shapes(min_dims=0, max_dims=1, max_side=2)),
    ),
    st.sampled_from(["s_follow", "margin", "gamma_critical", "angle", "amplitude"]),
)
def test_arbitrary_scalar_parameters(value, parameter):
    """Valid iff a real number (not bool), finite, |v| <= 1e150 and in range."""
    build = SCALAR_PARAMETERS[parameter]
    try:
        built = build(value)
    except InvalidParameterError as error:
        assert parameter in str(error)
        return
    real = value.item() if isinstance(value, np.ndarray) else value
    assert not isinstance(real, bool | np.bool_)
    number = float(real)
    assert math.isfinite(number) and abs(number) <= LIMIT
    stored = {
        "s_follow": lambda: built.s_follow,
        "margin": lambda: built.margin,
        "gamma_critical": lambda: built.gamma_critical,
        "angle": lambda: built.angle,
        "amplitude": lambda: built.amplitude,
    }[parameter]()
    assert stored == number


COUNT_PARAMETERS = {
    "n_lobes": lambda c: pa.StarShape([0.0, 0.0], 1.0, 0.3, c),
    "steps": lambda c: pa.simulate(
        BASELINE, pa.ConstantVelocity([1.0, 0.0]), PLANT, [0, 0], steps=c
    ),
    "dimension": lambda c: pa.ObstacleSet([], dimension=c),
    "index": lambda c: _scene().set_pose(c, center=[0.0, 0.0]),
    "samples": lambda c: REGION.boundary(c),
    "seed": lambda c: pa.simulate(
        BASELINE,
        pa.ConstantVelocity([1.0, 0.0]),
        PLANT,
        [0, 0],
        steps=2,
        velocity_noise=0.1,
        seed=c,
    ),
}


OUT_OF_RANGE = {
    "n_lobes": [0, -1, 10_001],
    "steps": [-1, 10**30],  # 10**30 steps: their records cannot be allocated
    "dimension": [],
    "index": [4, -5, 10**30],
    "samples": [1, 10**30],
    "seed": [-1],
}


@pytest.mark.parametrize("value", [2.5, "3", True, np.True_, None, np.nan, np.inf, [3], 1j])
@pytest.mark.parametrize("parameter", COUNT_PARAMETERS)
def test_bad_counts_are_rejected(parameter, value):
    if parameter == "seed" and value is None:
        return  # None: fresh entropy
    if parameter == "dimension" and value is None:  # None: read it from the obstacles
        with raises_exactly(ShapeError, "dimension", "needs dimension=N"):
            COUNT_PARAMETERS[parameter](value)
        return
    with raises_exactly(InvalidParameterError, parameter, "integer"):
        COUNT_PARAMETERS[parameter](value)


@pytest.mark.parametrize("parameter", COUNT_PARAMETERS)
def test_counts_out_of_range_are_rejected(parameter):
    for value in OUT_OF_RANGE[parameter]:
        with raises_exactly(InvalidParameterError, parameter):
            COUNT_PARAMETERS[parameter](value)
    if parameter == "dimension":
        for value in (1, 0, -1, 1001, 10**30):  # the dimension of a space: a shape
            with raises_exactly(ShapeError, "dimension", "must be >= 2 and <= 1000"):
                COUNT_PARAMETERS["dimension"](value)


def test_counts_accept_integral_numbers():
    assert pa.StarShape([0.0, 0.0], 1.0, 0.3, 3.0).n_lobes == 3
    assert pa.StarShape([0.0, 0.0], 1.0, 0.3, np.int64(4)).n_lobes == 4
    assert pa.ObstacleSet([], dimension=np.int32(3)).dimension == 3
    with raises_exactly(InvalidParameterError, "n_lobes", "<= 10000"):
        pa.StarShape([0.0, 0.0], 1.0, 0.3, 10_001)


FLAGS = {
    "strict": lambda b: pa.ModulationAvoider(pa.ConstantVelocity([1.0, 0.0]), SCENE, strict=b),
    "tail_effect": lambda b: pa.ModulationAvoider(
        pa.ConstantVelocity([1.0, 0.0]), SCENE, tail_effect=b
    ),
    "controller strict": lambda b: pa.VelocityPreservingController(1.0, 1.0, strict=b),
    "allow_unstable": lambda b: pa.simulate(
        BASELINE, pa.ConstantVelocity([1.0, 0.0]), PLANT, [0, 0], steps=1, allow_unstable=b
    ),
}


@pytest.mark.parametrize("value", ["yes", "False", 1, 0.0, None, [True]])
@pytest.mark.parametrize("flag", FLAGS)
def test_flags_must_be_booleans(flag, value):
    with raises_exactly(InvalidParameterError, flag.split()[-1], "True or False"):
        FLAGS[flag](value)
    FLAGS[flag](np.True_)  # NumPy booleans are fine


# --------------------------------------------------------------------------------------
# objects, geometry, obstacles


def test_object_arguments_are_type_checked():
    cases = [
        (lambda: pa.ObstacleSet(pa.Ellipsoid([0, 0], [1, 1])), InvalidParameterError, "obstacles"),
        (lambda: pa.ObstacleSet(5), InvalidParameterError, "obstacles"),
        (lambda: pa.ObstacleSet([1, 2]), InvalidParameterError, "obstacles[0]"),
        (lambda: pa.ObstacleSet([]), ShapeError, "dimension"),
        (lambda: pa.ModulationAvoider(5, SCENE), ShapeError, "base"),
        (
            lambda: pa.ModulationAvoider(pa.ConstantVelocity([1, 0]), [SCENE]),
            ShapeError,
            "obstacles",
        ),
        (lambda: pa.ModulationAvoider(pa.ConstantVelocity([1, 0, 0]), SCENE), ShapeError, "base"),
        (lambda: pa.ObstacleAwareController([SCENE], 1, 1, 1), ShapeError, "obstacles"),
        (
            lambda: pa.VelocityPreservingController(1, 1, gravity_compensation=3.0),
            InvalidParameterError,
            "gravity_compensation",
        ),
        (lambda: CallableField(5), InvalidParameterError, "function"),
        (lambda: CallableField(abs, dimension=0), InvalidParameterError, "dimension"),
        (
            lambda: pa.PointMass(1.0, 0.01, integrator=["euler"]),
            InvalidParameterError,
            "integrator",
        ),
        (lambda: pa.PointMass(np.zeros((0, 0)), 0.01), InvalidParameterError, "mass"),
        (lambda: pa.PointMass([1.0, 2.0], 0.01), InvalidParameterError, "mass"),
        (lambda: pa.PointMass(True, 0.01), DTypeError, "mass"),
        (lambda: pa.PointMass(np.nan, 0.01), NonFiniteError, "mass"),
        (lambda: pa.simulate(AWARE, DS, "plant", [0, 0], steps=1), InvalidParameterError, "plant"),
        (
            lambda: pa.simulate("c", DS, PLANT, [0, 0], steps=1),
            InvalidParameterError,
            "controller",
        ),
        (lambda: pa.simulate(AWARE, 3, PLANT, [0, 0], steps=1), ShapeError, "dynamics"),
        (
            lambda: pa.simulate(AWARE, DS, PLANT, [0, 0], steps=1, obstacles=[]),
            InvalidParameterError,
            "obstacles",
        ),
        (
            lambda: pa.simulate(AWARE, DS, PLANT, [0, 0], steps=1, progress=5),
            InvalidParameterError,
            "progress",
        ),
        (
            lambda: pa.simulate(AWARE, DS, PLANT, [0, 0], steps=1, store_states=["a"]),
            InvalidParameterError,
            "store_states",
        ),
        (
            lambda: pa.simulate(AWARE, DS, PLANT, [0, 0], steps=2, impulses=[(1,)]),
            InvalidParameterError,
            "impulses[0]",
        ),
        (
            lambda: pa.simulate(AWARE, DS, PLANT, [0, 0], steps=2, impulses=pa.Impulse(1, [1, 0])),
            InvalidParameterError,
            "impulses",
        ),
        (
            lambda: pa.simulate(
                AWARE, DS, PLANT, [0, 0], steps=2, impulses=[pa.Impulse(2, [1, 0])]
            ),
            InvalidParameterError,
            "impulses[0].step",
        ),
        (
            lambda: pa.simulate(AWARE, DS, PLANT, [0, 0], steps=2, velocity_noise=-0.1),
            InvalidParameterError,
            "velocity_noise",
        ),
        (
            lambda: pa.simulate(AWARE, DS, PLANT, [0, 0], steps=2, position_noise=[0.1, 0.2]),
            ShapeError,
            "position_noise",
        ),
        (
            lambda: pa.simulate(AWARE, DS, PLANT, [0, 0], steps=2, measurement_noise=np.nan),
            NonFiniteError,
            "measurement_noise",
        ),
        (
            lambda: pa.simulate(AWARE, DS, PLANT_3D, [0, 0], steps=2),
            ShapeError,
            "plant",
        ),
        (
            lambda: pa.simulate(AWARE, pa.ConstantVelocity([1, 0, 0]), PLANT, [0, 0, 0], steps=2),
            ShapeError,
            "controller.obstacles",
        ),
        (lambda: _scene().set_pose(4, center=[0, 0]), InvalidParameterError, "index"),
        (lambda: _scene().set_pose(0, rotation=np.eye(3)), ShapeError, "rotation"),
        (
            lambda: _scene().set_pose(0, rotation=[[1, 1], [0, 1]]),
            InvalidGeometryError,
            "rotation",
        ),
        (lambda: MOVING_COPY().step(1e10), NonFiniteError, "dt"),
        (
            lambda: pa.Ellipsoid([0, 0], [1, 1], angular_velocity=[0.1, 0.2]),
            ShapeError,
            "angular_velocity",
        ),
        (
            lambda: pa.Ellipsoid(np.zeros(4), np.ones(4), angular_velocity="fast"),
            DTypeError,
            "angular_velocity",
        ),
        (lambda: pa.Ellipsoid([0, 0], [1, 1], foo=1), TypeError, "foo"),
    ]
    for build, kind, name in cases:
        if kind is TypeError:  # an unknown keyword is a programming error: Python's own
            with pytest.raises(TypeError, match=name):
                build()
            continue
        with raises_exactly(kind, name):
            build()


PLANT_3D = pa.PointMass(np.eye(3), 0.01)


def test_step_is_all_or_nothing():
    obstacles = pa.ObstacleSet(
        [
            pa.Ellipsoid([0.0, 0.0], [1.0, 1.0], linear_velocity=[1.0, 0.0]),
            pa.Ellipsoid([5.0, 0.0], [1.0, 1.0], linear_velocity=[2e149, 0.0]),
        ]
    )
    with raises_exactly(NonFiniteError, "dt", "obstacle 1"):
        obstacles.step(10.0)
    np.testing.assert_array_equal(obstacles[0].center, [0.0, 0.0])  # nothing moved
    obstacles.step(0.5)
    np.testing.assert_array_equal(obstacles[0].center, [0.5, 0.0])


@pytest.mark.parametrize(
    "build, name, kind",
    [
        (lambda: pa.Ellipsoid([0, 0], [1e-60, 1.0]), "semi_axes", InvalidGeometryError),
        (lambda: pa.Ellipsoid([0, 0], [1e60, 1.0]), "semi_axes", InvalidGeometryError),
        (lambda: pa.Ellipsoid([0, 0], [1.0, 1.0], margin=1e60), "margin", InvalidGeometryError),
        (
            lambda: pa.Ellipsoid([0, 0], [1.0, 1.0], margin=-(1.0 - 1e-55)),
            "margin",
            InvalidGeometryError,
        ),
        (lambda: pa.Cuboid([0, 0], [1.0, 1e-51]), "axes_lengths", InvalidGeometryError),
        (
            lambda: pa.Cuboid([0, 0], [1.0, 1.0], margin=-(0.5 - 1e-55)),
            "margin",
            InvalidGeometryError,
        ),
        (
            lambda: pa.Cuboid([0, 0], [1.0, 1.0], distance_scaling=1e-300),
            "distance_scaling",
            InvalidGeometryError,
        ),
        (lambda: pa.StarShape([0, 0], 1e-60, 0.0, 3), "radius", InvalidGeometryError),
        (
            lambda: pa.StarShape([0, 0], 1.0, 0.5, 3, margin=-(0.5 - 1e-55)),
            "margin",
            InvalidGeometryError,
        ),
        (
            lambda: pa.StarShape([0, 0], 1.0, 0.5, 3, reference_point=[0, 0.1]),
            "reference_point",
            InvalidGeometryError,
        ),
        (lambda: pa.Ellipsoid([0, 0], [1.0, 1.0], rotation=np.nan), "rotation", NonFiniteError),
        (
            lambda: pa.Ellipsoid([0, 0, 0], [1, 1, 1], rotation=[0.0, 0, 0, 0]),
            "rotation",
            InvalidGeometryError,
        ),
        (lambda: pa.Ellipsoid([0, 0, 0], [1, 1, 1], rotation=np.eye(2)), "rotation", ShapeError),
        (lambda: pa.Ellipsoid([0], [1]), "center", ShapeError),
    ],
)
def test_geometry_outside_the_supported_range_is_rejected(build, name, kind):
    fragments = ("[1e-50, 1e+50]",) if name in ("semi_axes", "axes_lengths", "radius") else ()
    with raises_exactly(kind, name, *fragments):
        build()


@given(
    st.lists(st.floats(2e-50, 1e50) | st.sampled_from([2e-50, 1e50]), min_size=2, max_size=2),
    st.floats(1e-50, 1e50) | st.sampled_from([1e-50, 1e50]),
    st.sampled_from(["ellipsoid", "cuboid", "ray"]),
    st.floats(-LIMIT, LIMIT) | st.sampled_from([0.0, LIMIT, -LIMIT, 1e-300]),
)
def test_geometry_is_finite_over_the_whole_supported_range(sizes, r0, kind, coordinate):
    if kind == "ellipsoid":
        obstacle = pa.Ellipsoid([0.0, 1.0], sizes, distance_scaling=r0)
    else:
        distance = "ray" if kind == "ray" else "euclidean"
        obstacle = pa.Cuboid([0.0, 1.0], sizes, distance_scaling=r0, distance=distance)
    obstacles = pa.ObstacleSet([obstacle])
    x = np.array([[coordinate, coordinate], [coordinate, -1.0], [0.0, 1.0], [1e-300, 1.0]])
    geometry = obstacles.evaluate(x)
    for values in geometry:
        assert np.all(np.isfinite(values))
    np.testing.assert_allclose(np.linalg.norm(geometry.normal, axis=-1), 1.0, rtol=1e-9)
    np.testing.assert_allclose(
        np.linalg.norm(geometry.reference_direction, axis=-1), 1.0, rtol=1e-9
    )


def test_geometry_argument_is_validated():
    x = GOOD["x"]
    geometry = SCENE.evaluate(x)
    np.testing.assert_array_equal(DS(x, geometry), DS(x))
    np.testing.assert_array_equal(
        AWARE.force(x, GOOD["xdot"], GOOD["f"], geometry), call(ENTRIES[16])
    )
    other = SCENE.evaluate(x[:3])
    for bad, kind, name in [
        (other, ShapeError, "geometry.gamma"),
        (geometry._replace(normal=geometry.normal[..., :1]), ShapeError, "geometry.normal"),
        (
            geometry._replace(reference_direction=geometry.normal[:, :2]),
            ShapeError,
            "geometry.reference_direction",
        ),
        (geometry._replace(gamma=geometry.gamma * np.nan), NonFiniteError, "geometry.gamma"),
        (geometry._replace(gamma=geometry.gamma > 1), DTypeError, "geometry.gamma"),
        ("geometry", ShapeError, "geometry"),
        (pa.ObstacleSet(dimension=2).evaluate(x), ShapeError, "geometry.gamma"),
    ]:
        with raises_exactly(kind, name):
            DS(x, bad)
        with raises_exactly(kind, name):
            AWARE.force(x, GOOD["xdot"], GOOD["f"], bad)
        with raises_exactly(kind, name):
            AWARE.damping(x, GOOD["xdot"], GOOD["f"], bad)
    # with a geometry the inputs are still scanned
    for name in ("x", "xdot", "f"):
        values = {"x": x, "xdot": GOOD["xdot"], "f": GOOD["f"], name: with_value(np.nan)}
        with raises_exactly(NonFiniteError, name):
            AWARE.force(values["x"], values["xdot"], values["f"], geometry)
    with raises_exactly(NonFiniteError, "x"):
        DS(with_value(np.inf), geometry)
    # the same numbers from a geometry of another layout
    flipped = type(geometry)(*(np.asfortranarray(a) for a in geometry))
    np.testing.assert_array_equal(DS(x, flipped), DS(x))


def test_callable_results_are_validated():
    for result, kind in [
        (lambda x: np.full(x.shape, np.nan), NonFiniteError),
        (lambda x: np.zeros(x.shape, dtype=complex), DTypeError),
        (lambda x: None, DTypeError),
        (lambda x: np.zeros((1, 3)), ShapeError),
    ]:
        with raises_exactly(kind, "base velocity (returned by the callable)"):
            pa.ModulationAvoider(result, SCENE)(GOOD["x"])
        with pytest.raises(kind):
            pa.VelocityPreservingController(1.0, 1.0, gravity_compensation=result).force(
                GOOD["x"], GOOD["xdot"], GOOD["f"]
            )


# --------------------------------------------------------------------------------------
# strict=False (hot loops): documented behaviour


@pytest.mark.parametrize(
    "make, run",
    [
        (
            lambda strict: pa.ModulationAvoider(
                pa.LinearAttractor([4.0, 0.0]), SCENE, strict=strict
            ),
            lambda obj, x: obj(x),
        ),
        (
            lambda strict: pa.ObstacleAwareController(SCENE, 200, 100, 20, strict=strict),
            lambda obj, x: obj.force(x, GOOD["xdot"][0], GOOD["f"][0]),
        ),
        (
            lambda strict: pa.VelocityPreservingController(100, 20, strict=strict),
            lambda obj, x: obj.force(GOOD["x"][0], x, GOOD["f"][0]),
        ),
    ],
    ids=["ModulationAvoider", "ObstacleAwareController", "VelocityPreservingController"],
)
def test_strict_false_scans_until_a_call_passed(make, run):
    good, bad = GOOD["x"][0], np.array([np.nan, 0.0])
    strict, loose = make(True), make(False)
    np.testing.assert_array_equal(run(loose, good), run(strict, good))  # the same numbers
    # strict: every call is scanned
    for _ in range(3):
        with pytest.raises(NonFiniteError):
            run(strict, bad)
    # loose: rejected calls do not switch the scan off ...
    fresh = make(False)
    for _ in range(2):
        with pytest.raises(NonFiniteError):
            run(fresh, bad)
    run(fresh, good)
    # ... after a passed call NaN is no longer scanned (the documented trade-off) ...
    assert np.all(np.isnan(run(fresh, bad)))
    # ... but shapes and dtypes still are
    with pytest.raises(ShapeError):
        run(fresh, np.zeros(3))
    with pytest.raises(DTypeError):
        run(fresh, np.array([True, False]))


def test_strict_false_controllers_still_scan_damping_and_diagnostics():
    loose = pa.ObstacleAwareController(SCENE, 200, 100, 20, strict=False)
    loose.force(GOOD["x"], GOOD["xdot"], GOOD["f"])
    for method in (loose.damping, loose.diagnostics):
        with raises_exactly(NonFiniteError, "xdot"):
            method(GOOD["x"], with_value(np.inf), GOOD["f"])


def test_point_mass_check_flag():
    bad = with_value(np.nan)
    with raises_exactly(NonFiniteError, "force"):
        PLANT.step(GOOD["x"], GOOD["xdot"], bad)
    state = PLANT.step(GOOD["x"], GOOD["xdot"], bad, check=False)  # documented: no scan
    assert np.isnan(state.velocity[1, 0]) and np.isfinite(state.position).all()
    with pytest.raises(ShapeError):
        PLANT.step(GOOD["x"], GOOD["xdot"], np.zeros((4, 3)), check=False)


# --------------------------------------------------------------------------------------
# scene loading


def _scene_text(name: str = "qualitative") -> str:
    return builtin_scene_path(name).read_text(encoding="utf-8")


SCENE_CHANGES = [
    ("dt = 0.01", "dt = nan", "plant.dt"),
    ("dt = 0.01", "dt = inf", "plant.dt"),
    ("dt = 0.01", "dt = 1e300", "plant.dt"),
    ("mass = 1.0", "mass = " + "9" * 400, "plant.mass"),
    ("mass = 1.0", 'mass = "heavy"', "plant.mass"),
    ("mass = 1.0", "mass = true", "plant.mass"),
    ("steps = 400", "steps = 400.5", "plant.steps"),
    ("attractor = [2.5, 0.5]", "attractor = [2.5, nan]", "dynamics.attractor"),
    ("attractor = [2.5, 0.5]", "attractor = [2.5, " + "1" * 400 + "]", "dynamics.attractor"),
    ("attractor = [2.5, 0.5]", "attractor = [2.5]", "dynamics.attractor"),
    ("attractor = [2.5, 0.5]", 'attractor = "here"', "dynamics.attractor"),
    ("margin = 0.15", "margin = 1e60", "obstacles[0]"),
    ("s_obstacle = 200.0", "s_obstacle = -1.0", "controllers.obstacle_aware.s_obstacle"),
    ("s_obstacle = 200.0", "s_obstacle = 1e200", "controllers.obstacle_aware.s_obstacle"),
    ("gamma_critical = 3.0", "gamma_critical = 1.0", "controllers.obstacle_aware.gamma_critical"),
    ("[start]", "[start]\nfoo = 1", "start.foo"),
    ('name = "qualitative"', "name = 5", "name"),
    ("dimension = 2", "dimension = 1", "dimension"),
    ("dimension = 2", "dimension = 2.5", "dimension"),
    ("dimension = 2", "dimension = [2]", "dimension"),
    ("[plant]", "plant = 3\n[other]", "plant"),
    ("max_speed = 2.0", "max_speed = 1e151", "dynamics.max_speed"),
]


@pytest.mark.parametrize("old, new, key", SCENE_CHANGES)
def test_malformed_scene_values_raise_scene_errors(old, new, key):
    text = _scene_text()
    assert old in text
    with pytest.raises(SceneError) as info:
        scene_from_toml(text.replace(old, new, 1), "scene.toml")
    assert "scene.toml" in str(info.value)
    assert key in str(info.value), str(info.value)


def test_scene_loading_rejects_bad_sources(tmp_path):
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    for source in (123, None, ["qualitative"], b"qualitative"):
        with raises_exactly(SceneError, "scene", "expected a built-in scene name or a file path"):
            load_scene(source)
    for path, fragment in [
        (binary, "not a UTF-8 text file"),
        (tmp_path, "cannot read"),
        (tmp_path / "missing.toml", "cannot read"),
    ]:
        with pytest.raises(SceneError, match=fragment):
            load_scene(path)
    with raises_exactly(SceneError, "scene", "expected a built-in scene name or a file path"):
        load_scene(3.5)
    with pytest.raises(SceneError, match="as a str"):
        scene_from_toml(_scene_text().encode())
    with pytest.raises(SceneError, match="not valid TOML"):
        scene_from_toml("name = [", "broken.toml")


JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**400), max_value=10**400),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=4),
    st.lists(st.floats(allow_nan=True) | st.integers(), max_size=3),
    st.lists(st.lists(st.floats(-10, 10), max_size=3), max_size=2),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


def _leaves(data: Any, path: tuple = ()) -> list[tuple]:
    if isinstance(data, dict):
        return [leaf for key, value in data.items() for leaf in _leaves(value, (*path, key))] + [
            path
        ]
    if isinstance(data, list) and data and all(isinstance(v, dict) for v in data):
        return [leaf for i, value in enumerate(data) for leaf in _leaves(value, (*path, i))]
    return [path]


def _replaced(data: Any, path: tuple, value: Any) -> Any:
    if not path:
        return value
    copy = dict(data) if isinstance(data, dict) else list(data)
    copy[path[0]] = _replaced(data[path[0]], path[1:], value)
    return copy


@given(st.sampled_from(BUILTIN_SCENES), st.data(), JUNK)
def test_scenes_with_random_junk_load_or_raise_scene_errors(name, data, junk):
    document = load_scene(name).to_dict()
    path = data.draw(st.sampled_from(_leaves(document)))
    mutated = _replaced(document, path, junk)
    try:
        scene = scene_from_dict(mutated, "fuzz.toml")
    except SceneError as error:
        assert "fuzz.toml" in str(error)
        return
    # accepted: it builds, and round-trips
    scene.build_obstacles()
    assert scene_from_toml(scene.to_toml(), "again.toml").to_dict() == scene.to_dict()
