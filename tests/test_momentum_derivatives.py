"""∂h/∂q of the centroidal momentum (the manoeuvre's variational equation): the compiled loop against Pinocchio's
Python bindings, bit for bit, on every shipped robot; against central differences of A_g(q) v; and the fallbacks
(an extension without the function, one whose first state differs, FFSR_PIN_COMPILED=0).

.ci/run builds the extension and sets FFSR_REQUIRE_COMPILED=1: there the comparison must run, not skip."""

from __future__ import annotations

import os
import warnings
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from ffsr_pin.config import load_config
from ffsr_pin.model import momentum_derivatives as md
from ffsr_pin.model import pinocchio_pass as pp
from ffsr_pin.problem import Problem
from tests.conftest import ROOT
from tests.conftest import needs_compiled as compiled_mark

CONFIGS = sorted(p.name for p in (ROOT / "configs").glob("*.yaml") if not p.name.startswith("campaign"))
COMPILED = pp.compiled_function("momentum_derivatives")
needs_compiled = compiled_mark(COMPILED, pp.pass_path().describe())


@pytest.fixture(autouse=True)
def _require_compiled():
    if os.environ.get("FFSR_REQUIRE_COMPILED") == "1":
        assert COMPILED is not None, f"FFSR_REQUIRE_COMPILED=1 but {pp.pass_path().describe()}"


def _states(model: pin.Model, count: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Configurations with random joint angles and unit base attitudes, and random velocities."""
    rng = np.random.default_rng(seed)
    configurations = np.tile(pin.neutral(model), (count, 1))
    attitudes = rng.normal(size=(count, 4))
    configurations[:, 3:7] = attitudes / np.linalg.norm(attitudes, axis=1)[:, None]
    configurations[:, 7:] = rng.uniform(-np.pi, np.pi, (count, model.nq - 7))
    return configurations, rng.normal(size=(count, model.nv))


def _model(name: str) -> pin.Model:
    return Problem.from_config(load_config(ROOT / "configs" / name)).follower.robot.model


@needs_compiled
@pytest.mark.parametrize("name", CONFIGS)
def test_the_compiled_loop_gives_the_bindings_numbers_bit_for_bit(name):
    model = _model(name)
    configurations, velocities = _states(model, 50, seed=len(name))
    derivatives = md.MomentumDerivatives(model, model.createData())
    got = derivatives(configurations, velocities)
    assert derivatives.compiled
    assert np.array_equal(got, md.python_loop(model, model.createData(), configurations, velocities))


def test_dh_dq_is_the_derivative_of_the_centroidal_momentum(example2):
    """Central differences of h = A_g(q) v along each arm joint (Pinocchio's computeCentroidalMomentum)."""
    model = example2.follower.robot.model
    data = model.createData()
    configurations, velocities = _states(model, 4, seed=3)
    got = md.MomentumDerivatives(model, model.createData())(configurations, velocities)
    step = 1e-6
    for x, v, dh_dq in zip(configurations, velocities, got):
        for j in range(7, model.nq):
            up, down = x.copy(), x.copy()
            up[j] += step
            down[j] -= step
            difference = (
                pin.computeCentroidalMomentum(model, data, up, v).vector
                - pin.computeCentroidalMomentum(model, data, down, v).vector
            ) / (2 * step)
            np.testing.assert_allclose(dh_dq[:, j - 1], difference, atol=1e-7 * (1 + np.abs(difference).max()))


def _fake(run) -> SimpleNamespace:
    sizes = lambda m: (m.nq, m.nv, m.njoints, m.nframes)  # noqa: E731
    return SimpleNamespace(momentum_derivatives=run, model_sizes=sizes, PINOCCHIO_VERSION=pin.__version__)


def test_an_extension_without_the_function_leaves_the_python_loop(example1, monkeypatch):
    model = example1.follower.robot.model
    monkeypatch.setattr(pp, "_load", lambda: (SimpleNamespace(), pp.PassPath(True, "an older extension")))
    derivatives = md.MomentumDerivatives(model, model.createData())
    configurations, velocities = _states(model, 3, seed=4)
    assert not derivatives.compiled
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = derivatives(configurations, velocities)
    assert np.array_equal(got, md.python_loop(model, model.createData(), configurations, velocities))


def _recording(monkeypatch, model, calls: list, ulp_off: bool = False) -> md.MomentumDerivatives:
    """A MomentumDerivatives on a fake extension with the bindings' numbers (one entry one ulp off, if asked),
    which records each call's row count in ``calls``."""

    def run(model, data, configurations, velocities, out):
        calls.append(configurations.shape[0])
        out[:] = md.python_loop(model, data, configurations, velocities)
        if ulp_off:
            out[0, 5, 7] = np.nextafter(out[0, 5, 7], np.inf)

    monkeypatch.setattr(pp, "_load", lambda: (_fake(run), pp.PassPath(True, "a test's extension")))
    return md.MomentumDerivatives(model, model.createData())


def test_an_extension_whose_first_state_differs_is_dropped_with_a_warning(example1, monkeypatch):
    model = example1.follower.robot.model
    calls: list[int] = []
    derivatives = _recording(monkeypatch, model, calls, ulp_off=True)
    configurations, velocities = _states(model, 6, seed=5)
    with pytest.warns(UserWarning, match="differ from Pinocchio's Python bindings"):
        got = derivatives(configurations, velocities)
    assert not derivatives.compiled and calls == [1]
    assert np.array_equal(got, md.python_loop(model, model.createData(), configurations, velocities))


def test_an_extension_that_agrees_fills_every_row(example1, monkeypatch):
    model = example1.follower.robot.model
    calls: list[int] = []
    derivatives = _recording(monkeypatch, model, calls)
    configurations, velocities = _states(model, 6, seed=6)
    assert derivatives(configurations[:0], velocities[:0]).shape == (0, 6, model.nv)  # nothing to check on yet
    got = derivatives(configurations, velocities)
    assert derivatives.compiled and calls == [1, 6]
    assert np.array_equal(got, md.python_loop(model, model.createData(), configurations, velocities))


def test_the_environment_variable_forces_the_python_loop(example1, monkeypatch):
    monkeypatch.setenv("FFSR_PIN_COMPILED", "0")
    pp._load.cache_clear()
    try:
        model = example1.follower.robot.model
        assert not md.MomentumDerivatives(model, model.createData()).compiled
    finally:
        monkeypatch.delenv("FFSR_PIN_COMPILED")
        pp._load.cache_clear()


@needs_compiled
def test_the_extension_refuses_wrong_arguments_with_python_errors(example2):
    model = example2.follower.robot.model
    data = model.createData()
    K, nq, nv = 3, model.nq, model.nv
    Q, V, out = np.tile(pin.neutral(model), (K, 1)), np.zeros((K, nv)), np.empty((K, 6, nv))
    COMPILED(model, data, Q, V, out)
    with pytest.raises(ValueError, match="configurations"):
        COMPILED(model, data, np.zeros((K, nq + 1)), V, out)
    with pytest.raises(ValueError, match="velocities"):
        COMPILED(model, data, Q, np.zeros((K + 1, nv)), out)
    with pytest.raises(ValueError, match="derivatives"):
        COMPILED(model, data, Q, V, np.empty((K, 6, nv), dtype=np.float32))
    with pytest.raises(TypeError, match="pinocchio.Data"):
        COMPILED(model, model, Q, V, out)


def test_it_pickles_and_the_copy_checks_again(example2):
    import pickle

    model = example2.follower.robot.model
    derivatives = md.MomentumDerivatives(model, model.createData())
    configurations, velocities = _states(model, 3, seed=7)
    before = derivatives(configurations, velocities)
    copy = pickle.loads(pickle.dumps(derivatives))
    assert np.array_equal(copy(configurations, velocities), before)
    assert copy.compiled == derivatives.compiled


def test_any_error_of_the_first_call_drops_the_compiled_loop(example1, monkeypatch):
    """Not only TypeError and ValueError: Pinocchio's own RuntimeError, say, leaves the Python loop, said once."""
    model = example1.follower.robot.model

    def fails(*args):
        raise RuntimeError("boost::bad_get")

    fake = SimpleNamespace(momentum_derivatives=fails, model_sizes=lambda m: (m.nq, m.nv, m.njoints, m.nframes))
    monkeypatch.setattr(pp, "_load", lambda: (fake, pp.PassPath(True, "a test's extension")))
    derivatives = md.MomentumDerivatives(model, model.createData())
    configurations, velocities = _states(model, 4, seed=8)
    with pytest.warns(UserWarning, match="failed on the first state: boost::bad_get"):
        got = derivatives(configurations, velocities)
    assert not derivatives.compiled and "bad_get" in derivatives.path.reason
    assert np.array_equal(got, md.python_loop(model, model.createData(), configurations, velocities))


@needs_compiled
def test_a_data_of_another_model_or_another_layout_is_never_passed_to_the_compiled_loop(example1, example2):
    model, other = example1.follower.robot.model, example2.follower.robot.model
    derivatives = md.MomentumDerivatives(model, other.createData())
    assert derivatives.compiled  # to be tried: the Data check comes before the first compiled call
    with pytest.warns(UserWarning, match="its Data is not the model's"):
        with pytest.raises(Exception):  # noqa: B017 - the bindings' own answer to a foreign Data, whatever it is
            derivatives(*_states(model, 2, seed=9))
    assert not derivatives.compiled


def test_states_of_the_wrong_shape_are_refused_without_dropping_the_compiled_loop(example2):
    model = example2.follower.robot.model
    derivatives = md.MomentumDerivatives(model, model.createData())
    compiled = derivatives.compiled
    configurations, velocities = _states(model, 2, seed=10)
    for bad in (
        (configurations[0], velocities[0]),
        (configurations, velocities[:, :-1]),
        (configurations[:1], velocities),
    ):
        with pytest.raises(ValueError, match="states of shapes"):
            derivatives(*bad)
    derivatives(configurations, velocities)
    assert derivatives.compiled == compiled


def test_a_nan_in_the_first_state_does_not_drop_a_compiled_loop_that_agrees(example2):
    model = example2.follower.robot.model
    derivatives = md.MomentumDerivatives(model, model.createData())
    compiled = derivatives.compiled
    configurations, velocities = _states(model, 2, seed=11)
    velocities[0, 6] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        derivatives(configurations, velocities)
    assert derivatives.compiled == compiled
