"""``ffsr info`` and ``ffsr follow`` as a user runs them: the JSON contract and the paper's numbers."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from ffsr_pin.cli import main


def run_json(capsys, *argv):
    status = main([*argv, "--json"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    return json.loads(captured.out)


def test_follow_example1_theta0_150(capsys, root):
    out = run_json(capsys, "follow", str(root / "configs/example1.yaml"), "--theta0", "150")
    assert out["reached"] is False and out["admissible"] is False
    assert np.linalg.norm(np.array(out["singular_point"]) - [0.7251, 0.6374]) < 5e-3
    for key in ("measure", "margin", "min_abs_measure", "stop_fraction", "start", "end"):
        assert key in out
    for state in (out["start"], out["end"]):
        assert set(state) >= {"q", "quaternion", "ee", "theta0_deg"}
    assert out["start"]["theta0_deg"] == pytest.approx(150.0)


def test_follow_example1_theta0_10(capsys, root):
    out = run_json(capsys, "follow", str(root / "configs/example1.yaml"), "--theta0", "10")
    assert out["reached"] is True and out["admissible"] is True and out["singular_point"] is None
    assert out["stop_fraction"] == pytest.approx(1.0)


def test_follow_example2_random_attitude(capsys, root):
    out = run_json(capsys, "follow", str(root / "configs/example2.yaml"), "--quat", "0.2", "0.5", "0.3", "-0.7874")
    assert out["reached"] is False
    assert np.linalg.norm(np.array(out["singular_point"]) - [0.1477, 0.4546, 0.1885]) < 5e-3
    assert "theta0_deg" not in out["start"]


def test_follow_example2_back_to_start(capsys, root):
    out = run_json(
        capsys,
        "follow",
        str(root / "configs/example2.yaml"),
        "--q",
        "0.1",
        "2.3",
        "-2.9417",
        "--quat",
        "0.0697",
        "-0.4808",
        "-0.3066",
        "-0.8186",
        "--to",
        "start",
    )
    quat = np.array(out["end"]["quaternion"])
    paper = np.array([0.0431, -0.3657, -0.3598, -0.8573])
    assert min(np.max(np.abs(quat - paper)), np.max(np.abs(quat + paper))) < 1e-3
    assert out["stop_fraction"] == pytest.approx(0.0)


def test_follow_prints_a_readable_summary(capsys, root):
    assert main(["follow", str(root / "configs/example1.yaml"), "--theta0", "150"]) == 0
    text = capsys.readouterr().out
    assert "DYNAMIC SINGULARITY" in text and "[0.7251, 0.6374]" in text


def test_info_on_config_and_on_urdf(capsys, root):
    out = run_json(capsys, "info", str(root / "configs/example2.yaml"))
    assert out["dof"] == 3 and out["planar"] is False and out["total_mass"] == pytest.approx(470.0)
    out = run_json(capsys, "info", str(root / "robots/planar_2dof.urdf"))
    assert out["planar"] is True and out["end_effector"] == "ee"


@pytest.mark.parametrize(
    "argv, expected",
    [
        (["follow", "{tmp}/missing.yaml"], "configuration file not found"),
        (["follow", "{root}/configs/example1.yaml", "--quat", "0", "0", "0.5", "0.5"], "norm"),
        (["follow", "{root}/configs/example2.yaml", "--theta0", "10"], "planar systems"),
        (
            [
                "follow",
                "{root}/configs/example2.yaml",
                "--q",
                "0.3",
                "2.3",
                "-2.9",
                "--quat",
                "0.0697",
                "-0.4808",
                "-0.3066",
                "-0.8186",
            ],
            "off the path",
        ),
        (["follow", "{root}/configs/example2.yaml", "--q", "0.3", "2.3"], "--q needs 3"),
        (["follow", "{root}/configs/example1.yaml", "--theta0", "nan"], "finite"),
        (["info", "{tmp}/nope.urdf"], "URDF file not found"),
        (["follow", "{root}/configs/example1.yaml", "--to", "middle"], "invalid choice"),
    ],
)
def test_bad_input_exits_2_with_one_line(argv, expected, capsys, root, tmp_path):
    argv = [a.format(root=root, tmp=tmp_path) for a in argv]
    status = (
        main(argv) if "--to" not in argv and "nan" not in argv else _argparse_status(argv)
    )  # argparse's own checks exit
    err = capsys.readouterr().err
    assert status == 2
    assert expected in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def _argparse_status(argv):
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    return exit_info.value.code


@pytest.mark.parametrize(
    "yaml_text, expected",
    [
        ("robot: [unclosed", "not valid YAML at line 1"),
        ("robot:\n  urdf: x.urdf\n", "robot.end_effector"),
        ("robot:\n  urdf: ../x.urdf\n  end_effector: ee\npath:\n  start: [1, 0]\n  end: [1, 0]\n", "zero length"),
        ("robot:\n  urdf: x.urdf\n  end_effector: ee\npath:\n  start: [1, .nan]\n  end: [0, 1]\n", "finite"),
        (
            "robot:\n  urdf: x.urdf\n  end_effector: ee\npath:\n  start: [1, 0]\n  end: [0, 1]\nsingularity:\n  measure: det\n",
            "singularity.measure 'det' is unknown",
        ),
        (
            "robot:\n  urdf: x.urdf\n  end_effector: ee\npath:\n  start: [1, 0]\n  end: [0, 1]\nmomentum: [0, 0]\n",
            "momentum must have 3",
        ),
        (
            "robot:\n  urdf: x.urdf\n  end_effector: ee\npath:\n  start: [1, 0]\n  end: [0, 1]\n  speed: 3\n",
            "unknown key path.speed",
        ),
    ],
)
def test_bad_configuration_exits_2(yaml_text, expected, tmp_path, capsys):
    config = tmp_path / "bad.yaml"
    config.write_text(yaml_text)
    assert main(["follow", str(config)]) == 2
    err = capsys.readouterr().err
    assert expected in err and str(config) in err and "Traceback" not in err


def test_missing_end_effector_lists_frames(tmp_path, root, capsys):
    config = tmp_path / "c.yaml"
    config.write_text(
        f"robot:\n  urdf: {root}/robots/planar_2dof.urdf\n  end_effector: tool\npath:\n  start: [2, 0]\n  end: [-1, 1.5]\n"
    )
    assert main(["follow", str(config)]) == 2
    err = capsys.readouterr().err
    assert "no frame named 'tool'" in err and "link2" in err and "ee" in err


def test_console_script_runs_as_a_process(root):
    """The installed `ffsr` entry point: exit status 2 and no traceback on a user error."""
    proc = subprocess.run(
        [sys.executable, "-m", "ffsr_pin", "follow", str(root / "configs/example1.yaml"), "--quat", "1", "1", "0", "0"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and "norm" in proc.stderr


def test_plan_plot_writes_fig_4b_and_keeps_existing_files(tmp_path, root, capsys):
    figure = tmp_path / "fig4b.png"
    assert main(["plan", str(root / "configs/example1.yaml"), "--plot", str(figure)]) == 0
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and figure.stat().st_size > 20000
    capsys.readouterr()
    before = figure.read_bytes()
    assert main(["plan", str(root / "configs/example1.yaml"), "--plot", str(figure)]) == 2
    assert "--force" in capsys.readouterr().err
    assert figure.read_bytes() == before


def test_yaml_exponents_without_a_sign_are_numbers(tmp_path, root, capsys):
    """PyYAML reads 1.0e-3 as a string (YAML 1.1); a user writing it means the number."""
    config = tmp_path / "sci.yaml"
    config.write_text(
        f"robot:\n  urdf: {root}/robots/planar_2dof.urdf\n  end_effector: ee\npath:\n  start: [2, 0]\n  end: [-1, 1.5]\n"
        "  duration: 1e1\nmomentum: [0, 0, 1.0e-3]\nsingularity:\n  measure: augmented\n  margin: 5e0\n"
    )
    out = run_json(capsys, "follow", str(config), "--theta0", "10")
    assert out["margin"] == 5.0 and out["reached"]


@pytest.mark.parametrize(
    "make, argv, expected",
    [
        (lambda d: d, ["follow", "{x}"], "is a folder"),
        (lambda d: d / "r.urdf", ["follow", "{x}"], "is a URDF; this command needs a configuration YAML"),
        (lambda d: d / "broken.urdf", ["info", "{x}"], "not a valid URDF"),
        (lambda d: d, ["torques", "{root}/configs/example1.yaml", "--q", "0", "0"], "unrecognized arguments: --q"),
    ],
)
def test_more_bad_input_is_one_line(make, argv, expected, tmp_path, root, capsys):
    (tmp_path / "r.urdf").write_text((root / "robots/planar_2dof.urdf").read_text())
    (tmp_path / "broken.urdf").write_text("<robot")
    target = make(tmp_path)
    argv = [a.format(x=target, root=root) for a in argv]
    proc = subprocess.run([sys.executable, "-m", "ffsr_pin", *argv], capture_output=True, text=True)
    assert proc.returncode == 2
    assert expected in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr  # urdfdom's own C++ output is silenced


@pytest.mark.parametrize("config, extra", [("example1.yaml", ["--theta0", "150"]), ("example2.yaml", [])])
def test_follow_plot(config, extra, tmp_path, root, capsys):
    """Fig. 7 / Fig. 10(a)-(e) of a run; a singular run is drawn up to the DS without infinities."""
    figure = tmp_path / "run.png"
    assert main(["follow", str(root / "configs" / config), *extra, "--plot", str(figure)]) == 0
    assert figure.read_bytes()[:4] == b"\x89PNG" and figure.stat().st_size > 30000
    capsys.readouterr()
    assert main(["follow", str(root / "configs" / config), *extra, "--plot", str(figure)]) == 2
