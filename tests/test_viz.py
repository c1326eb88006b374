"""meshcat scene, self-contained HTML rendered in headless Chromium, and the loopback-only viewer server."""

from __future__ import annotations

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import urllib.request
from pathlib import Path

import numpy as np
import pinocchio as pin
import psutil
import pytest
from cdp import Browser
from PIL import Image

from ffsr_pin.cli import main
from ffsr_pin.config import load_config
from ffsr_pin.problem import Problem
from ffsr_pin.viz import LoopbackServer, Run, ViewerError, build_scene, configurations, resample, task_point

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE1 = ROOT / "configs" / "example1.yaml"
EXAMPLE2 = ROOT / "configs" / "example2.yaml"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install -y chromium)")


def test_chromium_is_present_where_required():
    """.ci/run installs chromium and sets FFSR_REQUIRE_CHROMIUM=1: there the browser tests must not skip."""
    if os.environ.get("FFSR_REQUIRE_CHROMIUM") == "1":
        assert CHROMIUM is not None, "FFSR_REQUIRE_CHROMIUM=1 but no chromium on PATH"


MB = 1_000_000


def _problem(config: Path) -> Problem:
    return Problem.from_config(load_config(config), load_visuals=True)


def _follow(problem: Problem, theta0=None):
    attitude = problem.attitude(theta0, None)
    return problem.follower.follow(problem.start_joint_angles(attitude), attitude)


# -- the motion that is animated ----------------------------------------------------------------------------


def test_animation_ends_at_the_singular_point_for_theta0_150():
    problem = _problem(EXAMPLE1)
    result = _follow(problem, 150.0)
    assert result.singular_point is not None
    joint_angles, quaternions = resample(result, np.array([result.times[-1]]))
    q = configurations(problem.robot, joint_angles, quaternions)[0]
    robot = problem.robot
    pin.framesForwardKinematics(robot.model, robot.data, q)
    ee = robot.data.oMf[robot.ee_frame_id].translation.copy()
    marker = task_point(robot, result.singular_point[:2])
    assert np.linalg.norm(ee - marker) < 1e-3
    assert np.linalg.norm(pin.centerOfMass(robot.model, robot.data, q)) < 1e-9  # the CM stays at the origin


def test_resampled_motion_follows_the_path_and_keeps_unit_quaternions():
    problem = _problem(EXAMPLE2)
    result = _follow(problem)
    times = np.linspace(result.times[0], result.times[-1], 25)
    joint_angles, quaternions = resample(result, times)
    np.testing.assert_allclose(np.linalg.norm(quaternions, axis=1), 1.0, atol=1e-12)
    robot = problem.robot
    for q in configurations(robot, joint_angles, quaternions):
        pin.framesForwardKinematics(robot.model, robot.data, q)
        ee = robot.data.oMf[robot.ee_frame_id].translation.copy()
        # distance from the straight line AB
        a, b = np.asarray(problem.path.start), np.asarray(problem.path.end)
        u = (b - a) / np.linalg.norm(b - a)
        assert np.linalg.norm((ee - a) - ((ee - a) @ u) * u) < 2e-3


def test_scene_rejects_a_robot_without_visuals():
    problem = Problem.from_config(load_config(EXAMPLE1), load_visuals=False)
    with pytest.raises(ViewerError, match="load_visuals=True"):
        build_scene(None, problem.robot, problem.path, [Run("x", _follow(problem, 10.0))])


# -- self-contained HTML in a real browser ------------------------------------------------------------------


@pytest.fixture(scope="module")
def pages(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("viz")
    page1, page2 = folder / "example1.html", folder / "example2.html"
    assert main(["viz", str(EXAMPLE1), "--theta0", "150", "--compare-theta0", "10", "--html", str(page1)]) == 0
    assert main(["viz", str(EXAMPLE2), "--html", str(page2)]) == 0
    return {"example1": page1, "example2": page2}


def test_pages_are_self_contained_and_small(pages):
    for page in pages.values():
        text = page.read_text()
        assert page.stat().st_size < 2 * MB
        assert re.search(r"<script[^>]+src=", text) is None  # nothing loaded from elsewhere
        assert "MeshCat.Viewer" in text and "data:application/octet-binary;base64," in text


def test_html_is_not_overwritten_without_force(tmp_path, capsys):
    page = tmp_path / "scene.html"
    page.write_text("keep me")
    assert main(["viz", str(EXAMPLE1), "--html", str(page)]) == 2
    assert "--force" in capsys.readouterr().err
    assert page.read_text() == "keep me"


SEEK = """(() => {{ const a = viewer.animator; a.pause(); a.seek({fraction} * a.duration);
  return new Promise(done => requestAnimationFrame(() => requestAnimationFrame(() => done(a.duration)))); }})()"""


def _screenshot(page: Path, fraction: float, out: Path) -> np.ndarray:
    """The page at ``fraction`` of its animation, 800 × 600: loaded on virtual time, then meshcat's own player is
    stopped there (``viewer.animator.seek``) rather than played through, so no screenshot waits on hundreds of
    software-rendered frames (a 9 s playback on loaded cores once took Chromium minutes)."""
    with Browser(width=800, height=600, timeout_s=180.0) as browser:
        browser.open(page.as_uri(), budget_ms=1500)
        assert browser.evaluate("viewer.animator.playing")  # the page plays its animation as it opens
        browser.run_freely()
        browser.call("Emulation.setDeviceMetricsOverride", width=800, height=600, deviceScaleFactor=1, mobile=False)
        assert browser.evaluate(SEEK.format(fraction=fraction)) > 0.0  # an animation of some length
        browser.screenshot(out)
        assert browser.console_errors() == [] and browser.external_requests() == []
    return np.asarray(Image.open(out).convert("RGB")).astype(int)


def _masks(image: np.ndarray) -> dict[str, np.ndarray]:
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return {
        "base": (r > 140) & (r - b > 90) & (g > 80) & (g < r),  # the paper robots' gold base, shaded
        "path": (r > 200) & (g > 200) & (b < 90),  # the yellow path rod
        "red": (r > 170) & (g < 90) & (b < 90),  # singular-point marker and end-effector
    }


@needs_chromium
@pytest.mark.xdist_group("chromium")  # one Chromium at a time (see the README's test command)
@pytest.mark.parametrize("name", ["example1", "example2"])
def test_page_renders_and_the_robot_moves(pages, name, tmp_path):
    early = _screenshot(pages[name], 0.0, tmp_path / "early.png")
    late = _screenshot(pages[name], 1.0, tmp_path / "late.png")  # the end of the playback
    for image in (early, late):
        assert image.shape == (600, 800, 3)
        assert len(np.unique(image.reshape(-1, 3), axis=0)) > 500  # not blank
        masks = _masks(image)
        assert masks["base"].sum() > 1000  # the robot's base is drawn
        assert masks["path"].sum() > 100  # so is the path
        if name == "example1":
            assert masks["red"].sum() > 200  # the singular-point marker of θ0 = 150°
    changed = np.abs(early - late).sum(axis=-1) > 40
    assert changed.mean() > 0.005  # the animation played
    moved_base = _masks(early)["base"] ^ _masks(late)["base"]
    assert moved_base.sum() > 1000  # ... and it is the robot that moved


# -- the live server ----------------------------------------------------------------------------------------


def _listening(pid: int) -> list:
    return [c for c in psutil.Process(pid).net_connections(kind="inet") if c.status == psutil.CONN_LISTEN]


def _non_loopback_addresses() -> list[str]:
    return [
        address.address
        for addresses in psutil.net_if_addrs().values()
        for address in addresses
        if address.family == socket.AF_INET and not address.address.startswith("127.")
    ]


def test_server_listens_on_loopback_only_and_is_gone_after_close():
    with LoopbackServer(web_port=0) as server:
        pid = server.pid
        listening = _listening(pid)
        assert len(listening) >= 2  # the web server and the zmq socket
        assert {c.laddr.ip for c in listening} == {"127.0.0.1"}
        port = int(server.web_url.rsplit(":", 1)[1].split("/")[0])
        assert server.web_url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(server.web_url, timeout=30) as response:
            assert response.status == 200 and b"meshcat" in response.read().lower()
        for address in _non_loopback_addresses():
            with pytest.raises(OSError):
                socket.create_connection((address, port), timeout=5).close()
        server.visualizer["probe"].set_property("visible", True)  # the zmq side answers
    assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE


def test_server_is_killed_when_the_body_raises():
    with pytest.raises(RuntimeError, match="boom"):
        with LoopbackServer(web_port=0) as server:
            pid = server.pid
            raise RuntimeError("boom")
    assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE


def test_port_taken_is_a_clear_error_and_leaves_no_process():
    before = {p.pid for p in psutil.Process().children(recursive=True)}
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(ViewerError, match=f"port {port} on 127.0.0.1 is already in use"):
            LoopbackServer(web_port=port).start()
    after = {p.pid for p in psutil.Process().children(recursive=True) if p.status() != psutil.STATUS_ZOMBIE}
    assert after <= before


def test_server_dies_with_a_killed_parent():
    script = "import time; from ffsr_pin.viz import LoopbackServer; s = LoopbackServer(web_port=0).start(); print(s.pid, flush=True); time.sleep(120)"
    parent = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        pid = int(parent.stdout.readline())
        assert psutil.pid_exists(pid)
        parent.send_signal(signal.SIGKILL)  # no atexit, no context manager: the kernel must kill the server
        parent.wait()
        try:
            psutil.Process(pid).wait(timeout=60)
        except psutil.NoSuchProcess:
            pass
        assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE
    finally:
        parent.kill()
        parent.wait()
        parent.stdout.close()


def test_cli_serve_prints_the_loopback_url_and_cleans_up_on_ctrl_c():
    command = [sys.executable, "-m", "ffsr_pin", "viz", str(EXAMPLE1), "--theta0", "10", "--serve", "--port", "0"]
    cli = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        url = None
        for line in cli.stdout:
            match = re.search(r"(http://\S+)", line)
            if match:
                url = match.group(1)
                break
        assert url is not None and url.startswith("http://127.0.0.1:")
        servers = psutil.Process(cli.pid).children(recursive=True)
        assert servers
        with urllib.request.urlopen(url, timeout=30) as response:
            assert response.status == 200
        cli.send_signal(signal.SIGINT)
        assert cli.wait(timeout=60) == 0
        for server in servers:
            assert not psutil.pid_exists(server.pid) or server.status() == psutil.STATUS_ZOMBIE
    finally:
        if cli.poll() is None:
            cli.kill()
        cli.wait()
        cli.stdout.close()
        cli.stderr.close()


def _off_line_pixels(mask: np.ndarray) -> float:
    """95th percentile distance [px] of the mask's pixels from their best-fitting straight line."""
    ys, xs = np.nonzero(mask)
    points = np.column_stack([xs, ys]).astype(float)
    points -= points.mean(axis=0)
    normal = np.linalg.svd(points, full_matrices=False)[2][1]
    return float(np.percentile(np.abs(points @ normal), 95))


@needs_chromium
@pytest.mark.xdist_group("chromium")  # one Chromium at a time (see the README's test command)
def test_the_page_draws_a_curved_path_as_a_curve(tmp_path):
    """The arc of configs/example1_arc.yaml is drawn bent, the line of example1.yaml straight (same view)."""
    bends = {}
    for name in ("example1", "example1_arc"):
        page = tmp_path / f"{name}.html"
        assert main(["viz", str(EXAMPLE1.parent / f"{name}.yaml"), "--theta0", "10", "--html", str(page)]) == 0
        path = _masks(_screenshot(page, 0.0, tmp_path / f"{name}.png"))["path"]
        assert path.sum() > 500
        bends[name] = _off_line_pixels(path)
    assert bends["example1"] < 4.0  # a rod a few pixels thick
    assert bends["example1_arc"] > 8.0  # the arc's sagitta is ~17 px in this view


def test_the_table_gives_a_planar_ds_point_in_the_plane(tmp_path, capsys):
    """Fig. 5's point C, in x and y as `ffsr follow` prints it (the scene keeps z = 0 for meshcat)."""
    assert main(["viz", str(EXAMPLE1), "--theta0", "150", "--html", str(tmp_path / "c.html")]) == 0
    assert "meets a DS at [0.7251, 0.6374] m;" in capsys.readouterr().out
