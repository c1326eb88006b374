"""The engine's Pinocchio pass: the compiled loop against the Python loop, bit for bit, on every shipped robot; the
path each takes, and the fallbacks (FFSR_PIN_COMPILED=0, a missing or mismatched extension, numbers that differ).

.ci/run installs a C++ compiler and sets FFSR_REQUIRE_COMPILED=1: there the comparison must run, not skip."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from ffsr_pin.cli import main
from ffsr_pin.config import load_config
from ffsr_pin.follow.engine.rates import BatchModel
from ffsr_pin.model import pinocchio_pass as pp
from ffsr_pin.problem import Problem
from tests.conftest import ROOT
from tests.conftest import needs_compiled as compiled_mark

CONFIGS = sorted(p.name for p in (ROOT / "configs").glob("*.yaml") if not p.name.startswith("campaign"))
COMPILED = pp.compiled_pass_function()


@pytest.fixture(autouse=True)
def _require_compiled():
    if os.environ.get("FFSR_REQUIRE_COMPILED") == "1":
        assert COMPILED is not None, f"FFSR_REQUIRE_COMPILED=1 but {pp.pass_path().describe()}"


needs_compiled = compiled_mark(COMPILED, pp.pass_path().describe())


def _configurations(bm: BatchModel, count: int, seed: int) -> np.ndarray:
    """Joint angles across and beyond the limits (the engine evaluates both), the base as the engine sets it."""
    rng = np.random.default_rng(seed)
    configurations = np.empty((count, bm.model.nq))
    configurations[:] = bm._q
    configurations[:, 7:] = rng.uniform(-2 * np.pi, 2 * np.pi, (count, bm.dof))
    return configurations


def _fresh_pass_path(monkeypatch) -> pp.PassPath:
    """The path a new pass takes, loaded again now (the environment variable unset), and forgotten after."""
    monkeypatch.delenv("FFSR_PIN_COMPILED", raising=False)
    pp._load.cache_clear()
    try:
        return pp.pass_path()
    finally:
        pp._load.cache_clear()


@needs_compiled
@pytest.mark.parametrize("name", CONFIGS)
def test_the_compiled_loop_gives_the_python_loops_numbers_bit_for_bit(name):
    """Ag, the LOCAL_WORLD_ALIGNED frame Jacobian and the frame's position, with np.array_equal, on 300 random
    configurations (more than a block of the Python loop) of each shipped configuration's robot."""
    problem = Problem.from_config(load_config(ROOT / "configs" / name))
    bm = BatchModel(problem.follower.mm)
    configurations = _configurations(bm, 300, seed=len(name))
    for positions in (True, False):
        expected = pp.python_loop(bm.model, bm.data, bm.frame_id, configurations, positions)
        runner = pp.PinocchioPass(bm.model, bm.model.createData(), bm.frame_id)
        got = runner(configurations, positions)
        assert runner.path.compiled
        for a, b in zip(got, expected):
            assert (a is None and b is None) or np.array_equal(a, b)


def test_batch_model_terms_are_the_same_by_either_path(example2, monkeypatch):
    """BatchModel.terms (eq 7's blocks and S) by the path this install takes and by the forced Python loop."""
    bm = BatchModel(example2.follower.mm)
    joints = np.random.default_rng(3).uniform(-np.pi, np.pi, (50, bm.dof))
    default = bm.terms(joints, positions=True)
    monkeypatch.setattr(pp, "_load", lambda: (None, pp.PassPath(False, "forced by the test")))
    python = BatchModel(example2.follower.mm).terms(joints, positions=True)
    for name in ("D", "Dq", "J11", "J12", "S", "ee"):
        assert np.array_equal(getattr(default, name), getattr(python, name)), name


def test_a_pickled_batch_model_passes_alike(example2):
    """A BatchModel after its first pass pickles (its runner as model, data and frame) and passes the same."""
    import pickle

    bm = BatchModel(example2.follower.mm)
    joints = np.random.default_rng(4).uniform(-np.pi, np.pi, (9, bm.dof))
    before = bm._pinocchio_pass(joints, positions=True)
    copy = pickle.loads(pickle.dumps(bm))
    for a, b in zip(copy._pinocchio_pass(joints, positions=True), before):
        assert np.array_equal(a, b)


def test_environment_variable_forces_the_python_loop():
    """FFSR_PIN_COMPILED=0, read when the module first loads (a fresh process)."""
    code = "from ffsr_pin.model.pinocchio_pass import pass_path as p; print(p().compiled, p().reason)"
    env = dict(os.environ, FFSR_PIN_COMPILED="0")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False FFSR_PIN_COMPILED=0"


def test_an_extension_built_for_another_pinocchio_is_not_used(monkeypatch):
    """The version the extension was built against must be the imported pin's (boost.python matches types by
    name, not layout)."""
    fake = type(sys)("fake_extension")
    fake.PINOCCHIO_VERSION = "0.0.1"
    fake.pinocchio_pass = lambda *args: None
    monkeypatch.setitem(sys.modules, pp.EXTENSION, fake)
    path = _fresh_pass_path(monkeypatch)
    assert not path.compiled
    assert path.reason == f"the extension was built against Pinocchio 0.0.1, pin is {pin.__version__}"


def test_a_missing_extension_says_so(monkeypatch):
    monkeypatch.setitem(sys.modules, pp.EXTENSION, None)  # import raises ImportError
    path = _fresh_pass_path(monkeypatch)
    assert not path.compiled
    assert path.reason == "the extension is not built; reinstall with a C++ compiler to build it"


def test_an_extension_that_does_not_load_says_why(monkeypatch):
    def failing(name, *args, **kwargs):
        raise ImportError("undefined symbol: _ZN9pinocchio")

    monkeypatch.setattr(pp.importlib, "import_module", failing)
    path = _fresh_pass_path(monkeypatch)
    assert not path.compiled
    assert path.reason == "the extension does not load (undefined symbol: _ZN9pinocchio); reinstall to rebuild it"


def _fake_extension(run, sizes=lambda m: (m.nq, m.nv, m.njoints, m.nframes)) -> SimpleNamespace:
    return SimpleNamespace(pinocchio_pass=run, model_sizes=sizes, PINOCCHIO_VERSION=pin.__version__)


def _python_loop_into(model, data, frame_id, configurations, maps, jacobians, positions):
    """What the extension does, by the Python loop: a fake extension whose numbers are right."""
    Ag, J, ee = pp.python_loop(model, data, frame_id, configurations, positions is not None)
    maps[:], jacobians[:] = Ag, J
    if positions is not None:
        positions[:] = ee


def _off_by_one_ulp(model, data, frame_id, configurations, maps, jacobians, positions):
    _python_loop_into(model, data, frame_id, configurations, maps, jacobians, positions)
    maps[0, 3, 2] = np.nextafter(maps[0, 3, 2], np.inf)


def _refuses(*args):
    raise ValueError("maps: a C-contiguous float64 array of the pass's shape is needed")


def _never_called(*args):
    raise AssertionError("the pass ran although the sizes differ")


@pytest.mark.parametrize(
    "extension, reason",
    [
        (_fake_extension(_off_by_one_ulp), "the extension's numbers differ from Pinocchio's Python bindings"),
        (_fake_extension(_refuses), "the extension failed on the first configuration: maps: a C-contiguous"),
        (
            _fake_extension(_never_called, lambda m: (m.nq + 8, m.nv, m.njoints, m.nframes)),
            "the extension reads (nq, nv, njoints, nframes) as (",
        ),
    ],
    ids=["one ulp off", "raises", "another layout"],
)
def test_an_extension_that_fails_its_first_check_is_dropped_with_a_warning(example1, monkeypatch, extension, reason):
    """Before the compiled loop is trusted for a model: its sizes as the extension reads them, then the first
    configuration bit for bit (a loop off by one ulp in one entry is not used); the Python loop's numbers after."""
    bm = BatchModel(example1.follower.mm)
    monkeypatch.setattr(pp, "_load", lambda: (extension, pp.PassPath(True, "a test's extension")))
    configurations = _configurations(bm, 5, seed=1)
    runner = pp.PinocchioPass(bm.model, bm.data, bm.frame_id)
    with pytest.warns(UserWarning, match="takes the Python loop"):
        got = runner(configurations, True)
    assert not runner.path.compiled and runner.path.reason.startswith(reason)
    for a, b in zip(got, pp.python_loop(bm.model, bm.data, bm.frame_id, configurations, True)):
        assert np.array_equal(a, b)


def test_an_extension_that_passes_its_check_is_used(example1, monkeypatch):
    """The check passes for a loop with the right numbers, and the loop then fills every row."""
    bm = BatchModel(example1.follower.mm)
    calls = []

    def counting(*args):
        calls.append(args[3].shape[0])
        _python_loop_into(*args)

    monkeypatch.setattr(pp, "_load", lambda: (_fake_extension(counting), pp.PassPath(True, "a test's extension")))
    runner = pp.PinocchioPass(bm.model, bm.data, bm.frame_id)
    configurations = _configurations(bm, 7, seed=2)
    assert runner(configurations[:0], False)[0].shape == (0, 6, bm.model.nv)  # nothing to check on yet
    got = runner(configurations, False)
    assert runner.path.compiled and calls == [1, 7]  # the check's first row, then the pass
    for a, b in zip(got, pp.python_loop(bm.model, bm.data, bm.frame_id, configurations, False)):
        assert (a is None and b is None) or np.array_equal(a, b)


@needs_compiled
def test_the_extension_refuses_wrong_arguments_with_python_errors(example2):
    """A wrong shape, dtype or object raises ValueError or TypeError, never writes out of bounds."""
    bm = BatchModel(example2.follower.mm)
    K, nq, nv = 4, bm.model.nq, bm.model.nv
    Q, Ag, J, ee = np.zeros((K, nq)), np.empty((K, 6, nv)), np.empty((K, 6, nv)), np.empty((K, 3))
    Q[:, 6] = 1.0
    COMPILED(bm.model, bm.data, bm.frame_id, Q, Ag, J, ee)
    with pytest.raises(ValueError, match="configurations"):
        COMPILED(bm.model, bm.data, bm.frame_id, np.zeros((K, nq + 1)), Ag, J, ee)
    with pytest.raises(ValueError, match="maps"):
        COMPILED(bm.model, bm.data, bm.frame_id, Q, np.empty((K, 6, nv), dtype=np.float32), J, ee)
    with pytest.raises(ValueError, match="jacobians"):
        COMPILED(bm.model, bm.data, bm.frame_id, Q, Ag, np.empty((K, nv, 6)).transpose(0, 2, 1), ee)
    with pytest.raises(ValueError, match="positions"):
        COMPILED(bm.model, bm.data, bm.frame_id, Q, Ag, J, np.empty((K + 1, 3)))
    with pytest.raises(ValueError, match="frame_id"):
        COMPILED(bm.model, bm.data, bm.model.nframes, Q, Ag, J, ee)
    with pytest.raises(TypeError, match="pinocchio.Data"):
        COMPILED(bm.model, bm.model, bm.frame_id, Q, Ag, J, ee)


def test_info_says_which_path_the_engine_takes(capsys):
    """``ffsr info`` prints the path and its reason: the table's line and the JSON's ``engine_pass``."""
    config = str(ROOT / "configs" / "example2.yaml")
    path = pp.pass_path()
    assert main(["info", config, "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["engine_pass"] == {"compiled": path.compiled, "reason": path.reason}
    derivatives = payload["momentum_derivatives"]  # the manoeuvre's ∂h/∂q (tests/test_momentum_derivatives.py)
    assert derivatives["compiled"] == (pp.compiled_function("momentum_derivatives") is not None)
    assert main(["info", config]) == 0
    table = capsys.readouterr().out
    assert f"engine pass {path.describe()}" in table
    assert (
        f"manoeuvre ∂h/∂q  {'compiled loop' if derivatives['compiled'] else 'Python loop'} ({derivatives['reason']})"
        in table
    )
