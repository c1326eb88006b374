"""The faults of a hostile review (issue 24), each at the boundary where the user meets it: the Python API,
the command's streams, its file names and signals, the configuration's keys. Each case is one clear line (or
one FfsrError with a reason), never a traceback or an internal error.

Subprocesses get a timeout; servers bind and are reached on 127.0.0.1 only.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import urllib.request
from pathlib import Path

import psutil
import pytest
import yaml
from test_bad_input import config_file, fails_cleanly

import ffsr_pin
from ffsr_pin.errors import FfsrError, InputValueError
from tests.faults_support import ENV, EXAMPLE1, EXAMPLE2, PLANAR_URDF, all_fail, one_line

REPO = Path(__file__).resolve().parents[1]


# -- 1. the Python API checks its arguments as the CLI checks its flags ---------------------------------------


@pytest.fixture(scope="module")
def study1():
    return ffsr_pin.load(EXAMPLE1)


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda s: s.scan(samples=2.5), ("samples must be a positive integer", "2.5")),
        (lambda s: s.scan(samples=True), ("samples must be a positive integer", "True")),
        (lambda s: s.scan(samples="36"), ("samples must be a positive integer",)),
        (lambda s: s.scan(samples=0), ("samples must be a positive integer",)),
        (lambda s: s.scan(samples=10**30), ("samples", "too many")),  # was a MemoryError (or an OverflowError)
        (lambda s: s.scan(samples=36, workers=1.5), ("workers must be an integer",)),
        (lambda s: s.torques(samples=2), ("samples must be an integer ≥ 3",)),
        (lambda s: s.torques(samples=10**12), ("samples", "too many")),
        (lambda s: s.follow(theta0_deg=1e300), ("theta0_deg must be a finite number from", "1e+300")),
        (lambda s: s.follow(theta0_deg="ten"), ("theta0_deg must be a finite number",)),
        (lambda s: s.follow(theta0_deg=True), ("theta0_deg must be a finite number",)),
        (lambda s: s.follow(quaternion="abc"), ("quaternion must be 4 finite numbers",)),
        (lambda s: s.follow(theta0_deg=10.0, q=["a", 1.0]), ("q must be 2 finite numbers",)),
        (lambda s: s.follow(to="middle"), ("to must be 'end' or 'start'",)),
        (lambda s: s.attitude(theta0_deg=float("nan")), ("theta0_deg must be a finite number",)),
    ],
)
def test_the_api_refuses_bad_arguments_with_a_reason(study1, call, words):
    with pytest.raises(FfsrError) as raised:
        call(study1)
    assert raised.value.reason == "input"
    for word in words:
        assert word in str(raised.value)


def test_the_api_and_the_cli_use_one_bound():
    """--theta0 and theta0_deg refuse the same value with the same requirement."""
    from ffsr_pin import bounds
    from ffsr_pin.cli import ANGLE_DEG

    with pytest.raises(Exception) as cli:
        ANGLE_DEG("1e300")
    with pytest.raises(InputValueError) as api:
        bounds.ANGLE_DEG.check(1e300, "theta0_deg")
    assert bounds.ANGLE_DEG.requirement() in str(cli.value) and bounds.ANGLE_DEG.requirement() in str(api.value)


def test_load_refuses_what_is_not_a_configuration():
    with pytest.raises(FfsrError, match="configuration file name or a dict"):
        ffsr_pin.load(42)


# -- 2. any stdout encoding ----------------------------------------------------------------------------------

ASCII_ENV = dict(ENV, PYTHONIOENCODING="ascii")


def run_ascii(*args, timeout: float = 180) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "ffsr_pin", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=ASCII_ENV,
        start_new_session=True,
    )


def test_tables_survive_an_ascii_stdout(tmp_path):
    """θ0, ±, ≥ and ° in the tables (and in the messages) were a UnicodeEncodeError after the work was done."""
    commands = [
        ("plan", EXAMPLE1, "--plot", tmp_path / "plan.png"),
        ("follow", EXAMPLE1, "--theta0", "150"),
        ("scan", EXAMPLE1, "--samples", "12", "--no-progress", "--no-robustness"),
        ("torques", EXAMPLE1, "--theta0", "10"),
        ("info", EXAMPLE1),
        ("workspace", EXAMPLE1),
    ]
    processes = [run_ascii(*command) for command in commands]
    for command, process in zip(commands, processes):
        out, err = process.communicate(timeout=180)
        assert process.returncode == 0, (command, err.decode())
        said = [line for line in err.decode("ascii").splitlines() if not line.startswith("ffsr: wrote ")]
        assert out.decode("ascii") and not said, (command, err.decode())
    assert (tmp_path / "plan.png").stat().st_size > 0
    # and an error message with a character outside ASCII is still its one line
    process = run_ascii("follow", EXAMPLE1, "--theta0", "1e300")
    _, err = process.communicate(timeout=60)
    one_line(process.returncode, err.decode("ascii"), 2, "--theta0", "1e+06")


# -- 3. an empty output file name ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "argv, flag",
    [
        (["follow", str(EXAMPLE1), "--plot", ""], "--plot"),
        (["plan", str(EXAMPLE1), "--plot", ""], "--plot"),
        (["scan", str(EXAMPLE1), "--plot", ""], "--plot"),
        (["workspace", str(EXAMPLE1), "--plot", ""], "--plot"),
        (["torques", str(EXAMPLE1), "--plot", ""], "--plot"),
        (["torques", str(EXAMPLE1), "--csv", ""], "--csv"),
        (["viz", str(EXAMPLE1), "--html", ""], "--html"),
        (["report", str(EXAMPLE1), "--html", ""], "--html"),
        (["campaign", "--report", "study.sqlite", "--csv", ""], "--csv"),
        (["campaign", "--report", "study.sqlite", "--plot", ""], "--plot"),
        (["campaign", "--report", "study.sqlite", "--html", ""], "--html"),
    ],
)
def test_an_empty_output_name_names_the_flag(capsys, argv, flag):
    fails_cleanly(capsys, argv, f"{flag} must be a file name, got ''")


@pytest.mark.parametrize("name", [".", "/", ".."])
def test_a_folder_as_output_name_is_a_folder(capsys, name):
    fails_cleanly(capsys, ["follow", str(EXAMPLE1), "--plot", name], f"--plot {name} is a folder; give a file name")


# -- 5. --playback is bounded ---------------------------------------------------------------------------------


@pytest.mark.parametrize("value", ["1e300", "1e9", "601", "0", "-1", "nan", "inf", "six"])
def test_playback_is_bounded(capsys, tmp_path, value):
    fails_cleanly(
        capsys,
        ["viz", str(EXAMPLE1), "--html", str(tmp_path / "v.html"), "--playback", value],
        "--playback must be a finite number from 0.1 to 600",
    )
    assert not (tmp_path / "v.html").exists()


def test_the_library_bounds_playback_as_the_flag_does(example1):
    from ffsr_pin.viz import scene_html

    with pytest.raises(InputValueError, match="playback must be a finite number from 0.1 to 600"):
        scene_html(example1.robot, example1.path, [], playback=1e300)


# -- 6. viz --serve stops on SIGTERM and SIGHUP with their status ----------------------------------------------


def _serve() -> subprocess.Popen:
    command = [sys.executable, "-m", "ffsr_pin", "viz", str(EXAMPLE1), "--theta0", "10", "--serve", "--port", "0"]
    return subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV, cwd=REPO, start_new_session=True
    )


def _url(process: subprocess.Popen) -> str:
    for line in process.stdout:  # the viewer line comes within the command's first seconds; the test's
        match = re.search(r"(http://\S+)", line)  # wait below is bounded
        if match:
            return match.group(1)
    raise AssertionError(f"no URL; stderr {process.stderr.read()!r}")


@pytest.mark.parametrize("signum, status", [(signal.SIGTERM, 143), (signal.SIGHUP, 129)])
def test_serve_ends_with_the_signal_status(signum, status):
    process = _serve()
    try:
        url = _url(process)
        assert url.startswith("http://127.0.0.1:")
        servers = psutil.Process(process.pid).children(recursive=True)
        assert servers
        with urllib.request.urlopen(url, timeout=30) as response:  # loopback only
            assert response.status == 200
        process.send_signal(signum)
        assert process.wait(timeout=60) == status
        err = process.stderr.read()
        one_line(process.returncode, err, status, signal.Signals(signum).name, prefix="ffsr: stopped by ")
        for server in servers:
            try:
                server.wait(timeout=30)
            except psutil.NoSuchProcess:
                pass
            assert not psutil.pid_exists(server.pid) or server.status() == psutil.STATUS_ZOMBIE
    finally:
        if process.poll() is None:
            process.kill()
        process.wait()
        process.stdout.close()
        process.stderr.close()


# -- 4. user text in a figure is drawn as written, never read as mathtext -------------------------------------

MATHTEXT = r"$\nosuchcmd$"


def _mathtext_config(folder: Path) -> Path:
    """Example 1 with a joint named $\\nosuchcmd$, in a file whose name has it too."""
    urdf = folder / "robot.urdf"
    urdf.write_text(PLANAR_URDF.read_text().replace('joint name="joint1"', f'joint name="{MATHTEXT}"'))
    data = yaml.safe_load(EXAMPLE1.read_text())
    data["robot"]["urdf"] = str(urdf)
    path = folder / f"c{MATHTEXT}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_mathtext_joint_name_and_file_name_are_drawn_as_written(tmp_path):
    config = _mathtext_config(tmp_path)
    commands = [
        (
            "report",
            config,
            "--html",
            tmp_path / "r.html",
            "--samples",
            "24",
            "--no-animation",
        ),  # the torques figure names the joints
        ("torques", config, "--theta0", "10", "--plot", tmp_path / "t.png"),  # its title names the file
    ]
    processes = [
        subprocess.Popen(
            [sys.executable, "-m", "ffsr_pin", *map(str, c)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=ENV,
            start_new_session=True,
        )
        for c in commands
    ]
    for command, process in zip(commands, processes):
        _, err = process.communicate(timeout=300)
        assert process.returncode == 0 and b"error" not in err, (command[0], err.decode())
    assert MATHTEXT.encode() in (tmp_path / "r.html").read_bytes()  # the page's tables name the joint
    assert (tmp_path / "t.png").stat().st_size > 0


def test_a_mathtext_case_name_is_drawn_as_written(tmp_path):
    base = yaml.safe_load(EXAMPLE1.read_text())
    base["robot"]["urdf"] = str(PLANAR_URDF)
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(base))
    campaign = tmp_path / "study.yaml"
    paths = [
        {"name": MATHTEXT, "start": [2.0, 0.0], "end": [-1.0, 1.5], "duration": 10.0},
        {"name": "short $x", "start": [2.0, 0.0], "end": [1.0, 1.0], "duration": 10.0},
    ]
    campaign.write_text(
        yaml.safe_dump({"configuration": "base.yaml", "samples": 8, "chunk": 8, "axes": {"path": paths}})
    )
    db = tmp_path / "study.sqlite"
    run = [
        sys.executable,
        "-m",
        "ffsr_pin",
        "campaign",
        str(campaign),
        "--db",
        str(db),
        "--workers",
        "1",
        "--no-robustness",
        "--no-progress",
        "--plot",
        str(tmp_path / "run.png"),
    ]
    done = subprocess.run(run, capture_output=True, text=True, env=ENV, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    report = [
        sys.executable,
        "-m",
        "ffsr_pin",
        "campaign",
        "--report",
        str(db),
        "--html",
        str(tmp_path / "study.html"),
        "--plot",
        str(tmp_path / "report.png"),
    ]
    done = subprocess.run(report, capture_output=True, text=True, env=ENV, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert MATHTEXT in done.stdout and (tmp_path / "report.png").stat().st_size > 0
    assert MATHTEXT in (tmp_path / "study.html").read_text()


def test_plain_keeps_text_as_written():
    from matplotlib.figure import Figure

    from ffsr_pin.plots import plain

    figure = Figure()
    axes = figure.subplots()
    axes.plot([0, 1], label=plain(MATHTEXT))
    axes.set_title(plain(r"a $\alpha$ b \$"))
    axes.legend()
    figure.canvas.draw()  # mathtext would raise ValueError here
    drawn = [t.get_text() for t in figure.findobj(lambda a: hasattr(a, "_get_layout") and a.get_text())]
    assert plain(MATHTEXT) in drawn


def test_an_internal_error_is_one_line_even_when_its_message_is_not(capsys, monkeypatch):
    """mathtext's ParseFatalException spans four lines; the command's line must stay one."""
    from ffsr_pin.cli import core, main

    def broken(args):
        raise ValueError("\n$\\nosuchcmd$\n^\nParseFatalException: Unknown symbol")

    monkeypatch.setattr(core, "run_info", broken)
    monkeypatch.delenv("FFSR_TRACEBACK", raising=False)
    status = main(["info", str(EXAMPLE1)])
    err = capsys.readouterr().err
    assert (
        status == 1
        and len(err.splitlines()) == 1
        and err.startswith("ffsr: internal error: ValueError: $\\nosuchcmd$ ^ Parse")
    )


# -- 8. an input that exists but is not a regular file ----------------------------------------------------------


def _with_urdf(folder: Path, urdf: str, name: str) -> Path:
    data = yaml.safe_load(EXAMPLE1.read_text())
    data["robot"]["urdf"] = urdf
    path = folder / name
    path.write_text(yaml.safe_dump(data))
    return path


def test_inputs_that_are_not_regular_files_say_what_they_are(tmp_path):
    """Each was "not found" (a FIFO as CONFIG would block a reader); a URDF symlink loop was an internal error.
    Run as subprocesses with a timeout, so that a command that blocks on the FIFO fails the test."""
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    os.mkfifo(tmp_path / "fifo.urdf")
    (tmp_path / "loop.urdf").symlink_to(tmp_path / "loop.urdf")
    (tmp_path / "loop.yaml").symlink_to(tmp_path / "loop.yaml")
    (tmp_path / "folder.urdf").mkdir()
    (tmp_path / "folder.yaml").mkdir()
    cases = [
        (("plan", fifo), (str(fifo), "is a FIFO (named pipe), not a regular file", "give a configuration file")),
        (("info", fifo), ("is a FIFO (named pipe), not a regular file",)),
        (("plan", "/dev/zero"), ("/dev/zero is a device, not a regular file",)),
        (("plan", tmp_path / "folder.yaml"), ("is a folder",)),
        (("plan", tmp_path / "loop.yaml"), ("loop.yaml is a symbolic link that loops",)),
        (("campaign", fifo), ("is a FIFO (named pipe), not a regular file", "campaign file")),
        (("info", tmp_path / "fifo.urdf"), ("fifo.urdf' is a FIFO (named pipe), not a regular file", "URDF")),
        (("info", tmp_path / "loop.urdf"), ("loop.urdf' is a symbolic link that loops", "URDF")),
        (("info", tmp_path / "folder.urdf"), ("folder.urdf' is a folder", "URDF")),
        (
            ("plan", _with_urdf(tmp_path, "/dev/zero", "zero.yaml")),
            ("URDF '/dev/zero' is a device, not a regular file",),
        ),
        (
            ("plan", _with_urdf(tmp_path, "fifo.urdf", "fifo_robot.yaml")),
            ("fifo.urdf' is a FIFO", "'fifo.urdf' is relative to"),
        ),
        (("plan", _with_urdf(tmp_path, "loop.urdf", "loop_robot.yaml")), ("loop.urdf' is a symbolic link that loops",)),
        (("plan", _with_urdf(tmp_path, "folder.urdf", "folder_robot.yaml")), ("folder.urdf' is a folder",)),
    ]
    all_fail(2, cases)


# -- 9. path.type, path.points and the orientation's keys ------------------------------------------------------


@pytest.mark.parametrize(
    "edits, words",
    [
        ({"path__type": ["line"]}, ("path.type ['line'] is unknown; choose one of line",)),
        ({"path__type": {"line": 1}}, ("path.type", "is unknown")),
        (
            {"path__type": "polyline", "path__points": [], "path__start": "DELETE", "path__end": "DELETE"},
            ("path.points needs at least 2 points, got none",),
        ),
        (
            {"path__type": "arc", "path__points": [], "path__start": "DELETE", "path__end": "DELETE"},
            ("path.points needs at least 3 points, got none",),
        ),
        (
            {"path__end_rpy": [0.0, 0.0, 0.1]},
            (
                "path.end_rpy is used only by path.orientation slerp",
                "the orientation is free",
                "remove path.end_rpy, or set path.orientation: slerp",
            ),
        ),
        (
            {"path__rpy": [[0.0, 0.0, 0.1]]},
            ("path.rpy is used only by path.orientation waypoints", "the orientation is free"),
        ),
        (
            {"path__orientation": "hold", "path__rpy": [[0.0, 0.0, 0.1]]},
            ("path.rpy is used only by path.orientation waypoints", "the orientation is hold"),
        ),
        (
            {"path__orientation": "waypoints", "path__rpy": [[0.0, 0.0, 0.1]], "path__end_rpy": [0.0, 0.0, 0.1]},
            ("path.end_rpy is used only by path.orientation slerp", "the orientation is waypoints"),
        ),
    ],
)
def test_path_keys_are_checked_before_use(capsys, tmp_path, edits, words):
    from test_bad_input import DELETE

    edits = {k: DELETE if v == "DELETE" else v for k, v in edits.items()}
    fails_cleanly(capsys, ["follow", str(config_file(tmp_path, EXAMPLE1, **edits))], *words)


# -- 7. a pose task on an arm with fewer joints than the task ----------------------------------------------------

UR5_POSE = REPO / "configs" / "ur5_spacecraft_pose.yaml"


@pytest.mark.parametrize(
    "source, edits, joints, rows",
    [
        (EXAMPLE1, {"path__orientation": "hold"}, 2, 3),  # planar: x, y and the angle
        (EXAMPLE2, {"path__orientation": "hold"}, 3, 6),
        (
            EXAMPLE2,
            {"path__orientation": "slerp", "path__end_rpy": [0.0, 0.0, 0.1], "singularity__measure": "manipulability"},
            3,
            6,
        ),
        (UR5_POSE, {"arm__locked_joints": ["wrist_3_joint"]}, 5, 6),  # an arm of 5 joints
    ],
)
def test_a_pose_task_needs_as_many_joints_as_rows(capsys, tmp_path, source, edits, joints, rows):
    """It was a LinAlgError, or a measure error recommending manipulability, which fails in turn."""
    path = config_file(tmp_path, source, **edits)
    message = fails_cleanly(
        capsys,
        ["follow", str(path)],
        str(path),
        "path.orientation",
        f"is a {rows}-D task",
        f"the arm has {joints} joints: it needs at least {rows}",
        "use path.orientation: free",
    )
    assert "manipulability" not in message
    with pytest.raises(FfsrError, match=f"the arm has {joints} joints"):  # the API too, when it loads the study
        ffsr_pin.load(path)
