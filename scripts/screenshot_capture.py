"""A meshcat screenshot of a capture at the grasp, by headless Chromium: the README's picture of ``ffsr capture``.

    python scripts/screenshot_capture.py configs/example1_capture.yaml docs/example1_capture_meshcat.png

It plans the capture as ``ffsr capture CONFIG --attitudes N`` does, builds the page ``--html`` writes
(:func:`~ffsr_pin.intercept.scene.capture_scene_html`), opens it in Chromium with no network (tests/cdp.py), stops
meshcat's player at the grasp (``viewer.animator.seek``: the animation is not played through) and saves the view
as a PNG (about 40 kB at 800 × 600).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the DevTools driver of the browser tests

SEEK = """(() => {{ const a = viewer.animator; a.pause(); a.seek({fraction} * a.duration);
  return new Promise(done => requestAnimationFrame(() => requestAnimationFrame(() => done(a.duration)))); }})()"""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config")
    parser.add_argument("out", type=Path)
    parser.add_argument("--attitudes", type=int, default=8)
    parser.add_argument("--width", type=int, default=800)
    parser.add_argument("--height", type=int, default=600)
    args = parser.parse_args()

    from cdp import CHROMIUM, Browser
    from PIL import Image

    from ffsr_pin.config import load_config
    from ffsr_pin.intercept.run import run_capture
    from ffsr_pin.intercept.scene import capture_scene_html
    from ffsr_pin.problem import Problem

    if CHROMIUM is None:
        print("chromium is not installed (apt-get install -y chromium)", file=sys.stderr)
        return 2
    problem = Problem.from_config(load_config(args.config), load_visuals=True)
    run = run_capture(problem, attitudes=args.attitudes, replay=False)
    if run.timeline is None:
        print(f"{args.config}: no capture ({run.payload['approach']['stop_reason']})", file=sys.stderr)
        return 1
    page, _ = capture_scene_html(run.plan, run.timeline)
    times = run.timeline.times
    fraction = (run.plan.grasp_time - times[0]) / (times[-1] - times[0])
    with tempfile.TemporaryDirectory() as folder:
        html = Path(folder) / "capture.html"
        html.write_text(page, encoding="utf-8")
        with Browser(width=args.width, height=args.height, timeout_s=180.0) as browser:
            browser.open(html.as_uri(), budget_ms=1500)
            metrics = {"width": args.width, "height": args.height, "deviceScaleFactor": 1, "mobile": False}
            browser.call("Emulation.setDeviceMetricsOverride", **metrics)  # the whole view, not the window's
            browser.advance(200)
            browser.run_freely()  # a stopped clock may hold the frames (see tests/test_report.py)
            browser.evaluate(SEEK.format(fraction=float(fraction)))
            raw = browser.screenshot(Path(folder) / "raw.png")
            problems = browser.console_errors() + browser.external_requests()
        if problems:
            print("the page had problems: " + "; ".join(problems), file=sys.stderr)
            return 1
        Image.open(raw).convert("RGB").save(args.out, optimize=True)
    print(
        f"{args.out}: grasp at t = {run.plan.grasp_time:.4g} s ({fraction:.3f} of the timeline), "
        f"{args.out.stat().st_size / 1e3:.0f} kB"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
