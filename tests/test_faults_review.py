"""The faults of issue 31's review (the causes outside reorient and mission), each at the boundary where the user
meets it. Every test here failed on the tree the issue was filed against.

Subprocesses get a timeout. A permission failure needs a user other than root: those tests run the command as
``nobody`` through ``setpriv`` (and are skipped where it is missing or where the tests do not run as root).
"""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from test_bad_input import fails_cleanly

from tests.faults_support import ENV, EXAMPLE1

REPO = Path(__file__).resolve().parents[1]

# -- output names: a folder or a device is refused before a suffix is added ----------------------------------


@pytest.mark.parametrize(
    "argv, flag",
    [
        (["plan", str(EXAMPLE1), "--plot"], "--plot"),
        (["torques", str(EXAMPLE1), "--csv"], "--csv"),
        (["viz", str(EXAMPLE1), "--html"], "--html"),
        (["search", str(EXAMPLE1), "--theta0", "10", "--yaml"], "--yaml"),
        (["info", str(EXAMPLE1), "--urdf"], "--urdf"),
    ],
)
def test_an_existing_folder_as_output_name_is_refused(capsys, tmp_path, argv, flag):
    folder = tmp_path / "out"
    folder.mkdir()
    fails_cleanly(capsys, [*argv, str(folder)], flag, "is a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no out.png, out.csv, ... beside it


def test_a_folder_name_with_a_trailing_slash_is_refused(capsys, tmp_path):
    fails_cleanly(capsys, ["info", str(EXAMPLE1), "--urdf", f"{tmp_path}/out/"], "--urdf", "not a folder")
    fails_cleanly(capsys, ["plan", str(EXAMPLE1), "--plot", f"{tmp_path}/"], "--plot", "not a folder")
    assert list(tmp_path.iterdir()) == []


def test_a_device_as_output_name_is_refused_not_suffixed(capsys):
    fails_cleanly(capsys, ["info", str(EXAMPLE1), "--urdf", "/dev/full"], "--urdf /dev/full", "device")
    assert not os.path.lexists("/dev/full.urdf")


def test_a_dangling_symlink_as_output_name_is_refused_before_the_run(capsys, tmp_path):
    link = tmp_path / "fig.png"
    link.symlink_to(tmp_path / "nowhere.png")
    fails_cleanly(capsys, ["plan", str(EXAMPLE1), "--plot", str(link)], "--plot", "symbolic link", "--force")
    assert not (tmp_path / "nowhere.png").exists()


# -- an output folder that cannot be written is said before the computation, once -----------------------------


def _as_nobody() -> list[str]:
    """The prefix that runs a command as a user the 0o555 folder refuses: any user but root is refused already;
    root, whom permissions do not bind, drops to nobody with setpriv (util-linux, which .ci/run's Debian has)."""
    if os.geteuid() != 0:
        return []
    assert shutil.which("setpriv"), "setpriv (util-linux) is needed to run the command as another user than root"
    return ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]


def test_an_unwritable_output_folder_is_refused_before_the_computation():
    prefix = _as_nobody()
    top = Path(tempfile.mkdtemp(prefix="ffsr-ro-"))
    try:
        os.chmod(top, 0o755)
        folder = top / "ro"
        folder.mkdir(mode=0o555)
        os.chmod(folder, 0o555)
        commands = [
            ["plan", str(EXAMPLE1), "--plot", str(folder / "fig.png")],
            ["search", str(EXAMPLE1), "--theta0", "150", "--evaluations", "100000", "--yaml", str(folder / "p")],
        ]
        processes = [
            subprocess.Popen(
                [*prefix, sys.executable, "-m", "ffsr_pin", *argv],
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                env=ENV,
                cwd=top,
            )
            for argv in commands
        ]
        for process in processes:
            _, err = process.communicate(timeout=120)
            lines = err.decode().strip().splitlines()
            assert process.returncode == 2, err
            assert len(lines) == 1 and "cannot be written (permission denied)" in lines[0], err
        assert list(folder.iterdir()) == []
    finally:
        os.chmod(top / "ro", 0o755)
        shutil.rmtree(top)


def test_a_read_only_file_system_is_said_once(capsys, tmp_path, monkeypatch):
    import ffsr_pin.cli.output as output

    def read_only(*args, **kwargs):
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(output.tempfile, "mkstemp", read_only)
    message = fails_cleanly(capsys, ["plan", str(EXAMPLE1), "--plot", str(tmp_path / "fig.png")], "--plot")
    assert "read-only file system" in message and message.lower().count("read-only file system") == 1
    # and a write that fails so anyway (the folder became read-only during the run) is said once too
    from ffsr_pin.cli.exits import os_error

    assert os_error(OSError(errno.EROFS, "Read-only file system", "x.png")) == 1
    assert capsys.readouterr().err.lower().count("read-only file system") == 1


# -- names: escaped in tables and headers, and a file name that is not UTF-8 --------------------------------------

HOSTILE_NAME = "ant\x00nna\x1b[31m\nred\u202eevil"


def test_names_with_control_and_bidi_characters_are_escaped_in_tables(capsys, tmp_path):
    from test_bad_input import config_file

    from ffsr_pin.cli import main

    config = config_file(
        tmp_path,
        EXAMPLE1,
        pointing=[{"name": HOSTILE_NAME, "body_axis": [1, 0, 0], "toward": [1, 0, 0], "within_deg": 179}],
    )
    assert main(["follow", str(config), "--theta0", "10"]) == 0
    out = capsys.readouterr().out
    assert not any(ch in out for ch in "\x00\x1b\u202e")
    assert "ant\\x00nna\\x1b[31m\\nred\\u202eevil" in out  # as a figure's label shows it: every character there
    assert main(["follow", str(config), "--theta0", "10", "--json"]) == 0
    import json

    assert json.loads(capsys.readouterr().out)["pointing"][0]["name"] == HOSTILE_NAME  # JSON keeps the name exact


def test_a_newline_in_the_config_name_cannot_inject_yaml_into_the_search_output(tmp_path):
    import yaml
    from test_bad_input import config_file

    from ffsr_pin.cli import main

    config = config_file(tmp_path, EXAMPLE1, name="a\nmomentum: [0, 0, 9]\n#.yaml")
    out = tmp_path / "found.yaml"
    argv = ["search", str(config), "--theta0", "150", "--evaluations", "4", "--population", "4", "--no-progress"]
    assert main([*argv, "--yaml", str(out)]) == 0
    text = out.read_text()
    assert text.splitlines()[0].startswith("# a\\nmomentum")
    assert yaml.safe_load(text)["momentum"] == yaml.safe_load(config.read_text())["momentum"]


def test_a_report_on_a_file_name_that_is_not_utf8(capsys, tmp_path):
    from test_bad_input import config_file

    from ffsr_pin.cli import main

    name = os.fsdecode(b"bad\xff.yaml")
    config = config_file(tmp_path, EXAMPLE1, name=name)
    page = tmp_path / "r.html"
    status = main(["report", str(config), "--html", str(page), "--samples", "8", "--no-animation"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert "bad\\xff.yaml" in page.read_text(encoding="utf-8")


# -- flags checked before the work they would be used in ---------------------------------------------------------


@pytest.mark.parametrize(
    "config, flags, words",
    [
        ("example2.yaml", ["--from-theta0", "10"], ("theta0 applies to planar systems", "--from-quat")),
        ("example1.yaml", ["--from-quat", "1", "1", "1", "1"], ("norm 2", "--from-theta0")),
    ],
)
def test_report_checks_the_mission_start_before_the_scan(capsys, tmp_path, monkeypatch, config, flags, words):
    import ffsr_pin.analysis.scan as scan

    def no_scan(*args, **kwargs):
        raise AssertionError("the scan ran before the mission's start was checked")

    monkeypatch.setattr(scan, "scan_theta0", no_scan)
    monkeypatch.setattr(scan, "scan_attitudes", no_scan)
    page = tmp_path / "r.html"
    fails_cleanly(capsys, ["report", str(REPO / "configs" / config), "--html", str(page), *flags], *words)
    assert not page.exists()


@pytest.mark.parametrize("samples", ["19999", "500"])
def test_a_long_scan_is_estimated_whatever_its_sample_count(capsys, monkeypatch, samples):
    """A slow attitude (many pointing cones, many spans) makes a long scan of few samples: stand-in timings say
    1 s per attitude, and the scan must then ask for --yes instead of starting."""
    import ffsr_pin.analysis.scan as scan
    import ffsr_pin.cli.scan as cli_scan

    def no_scan(*args, **kwargs):
        raise AssertionError("the scan started without an estimate")

    monkeypatch.setattr(cli_scan, "seconds_per_sample", lambda *args, **kwargs: 5.0)
    monkeypatch.setattr(scan, "scan_grid", no_scan)
    fails_cleanly(capsys, ["scan", str(EXAMPLE1), "--samples", samples, "--workers", "1"], "this scan", "--yes")


def test_a_long_plan_is_estimated_whatever_its_follow_count(capsys, monkeypatch):
    """The estimate runs once the tangency method's child has started and before the edge finder, and its refusal
    ends the plan: neither method's result is used."""
    import ffsr_pin.cli.scan as cli_scan
    import ffsr_pin.planners as planners
    import ffsr_pin.planners.edges as edges

    def no_plan(*args, **kwargs):
        raise AssertionError("the plan went on past its estimate")

    monkeypatch.setattr(cli_scan, "seconds_per_sample", lambda *args, **kwargs: 10.0)
    monkeypatch.setattr(edges, "planar_edges", no_plan)
    monkeypatch.setattr(planners, "_tangency_plan", no_plan)
    fails_cleanly(capsys, ["plan", str(EXAMPLE1)], "this plan", "--yes")


def test_the_estimate_times_one_attitude_when_that_shows_the_run_is_short(example1, monkeypatch):
    import ffsr_pin.analysis.classify as classify
    from ffsr_pin.cli.scan import PROBES, seconds_per_sample

    calls = []
    real = classify.classify
    monkeypatch.setattr(classify, "classify", lambda *args, **kwargs: calls.append(1) or real(*args, **kwargs))
    seconds_per_sample(example1, 360, enough=1e9)
    assert len(calls) == 1
    seconds_per_sample(example1, 360, enough=0.0)
    assert len(calls) == 1 + PROBES


# -- the follow-ups found while fixing the above --------------------------------------------------------------------


def test_a_cone_name_is_escaped_in_the_plans_table(capsys, tmp_path):
    from test_bad_input import config_file

    from ffsr_pin.cli import main

    cone = {"name": "ant\x1b[31m\u202eenna", "body_axis": [1, 0, 0], "toward": [1, 0, 0], "within_deg": 179}
    config = config_file(tmp_path, EXAMPLE1, pointing=[cone], plan={"edge_samples": 36})
    assert main(["plan", str(config)]) == 0
    out = capsys.readouterr().out
    assert "ant\\x1b[31m\\u202eenna" in out and "\x1b" not in out and "\u202e" not in out


def test_the_written_file_is_announced_with_its_name_escaped(capsys, tmp_path):
    from ffsr_pin.cli.output import announce

    path = tmp_path / "fig\x1b[2J\u202e.png"
    path.write_bytes(b"x")
    announce(path)
    err = capsys.readouterr().err
    assert "fig\\x1b[2J\\u202e.png" in err and "\x1b" not in err


def test_an_engine_scan_is_estimated_on_the_engine(example1, monkeypatch):
    """The per-sample follower is several times slower per attitude than the batched engine: a scan by the engine
    is timed on the engine, a larger chunk only when the first one does not show the scan short."""
    import ffsr_pin.analysis.classify as classify
    from ffsr_pin.cli.scan import ENGINE_PROBES, seconds_per_sample

    chunks, singles = [], []
    real_chunk, real_single = classify.classify_chunk, classify.classify
    monkeypatch.setattr(classify, "classify_chunk", lambda p, q, *a, **k: chunks.append(len(q)) or real_chunk(p, q))
    monkeypatch.setattr(classify, "classify", lambda *a, **k: singles.append(1) or real_single(*a, **k))
    seconds_per_sample(example1, 360, enough=1e9, engine=True)
    assert chunks == [ENGINE_PROBES[0]] and not singles
    seconds_per_sample(example1, 360, enough=0.0, engine=True)
    assert chunks == [ENGINE_PROBES[0], *ENGINE_PROBES] and not singles


def test_a_figure_titled_with_a_file_name_that_is_not_utf8_is_drawn(capsys, tmp_path):
    from test_bad_input import config_file

    from ffsr_pin.cli import main
    from ffsr_pin.plots import plain

    config = config_file(tmp_path, EXAMPLE1, name=os.fsdecode(b"bad\xff.yaml"))
    assert main(["torques", str(config), "--plot", str(tmp_path / "t.png")]) == 0, capsys.readouterr().err
    assert (tmp_path / "t.png").stat().st_size > 0
    assert plain("two\nlines \x1b$x$") == "two\nlines \\x1b\\$x\\$"  # a title's own line breaks stay
