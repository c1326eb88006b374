"""Campaign benchmark, printed as ratios measured in one run (machines are shared and noisy).

    python scripts/bench_campaign.py [--samples 4096] [--chunk 256] [--repeat 2]

One case (Example 2, its own path and margin) of ``--samples`` attitudes on the SO(3) grid:

- the plain local scan (``scan_attitudes``, a process pool of 2) of those attitudes;
- the same attitudes as an embedded campaign on 2 workers (cluster start-up, Dask, SQLite included);
- the campaign on 1 worker;
- and as whole commands, what a user runs and waits for: ``ffsr campaign --no-robustness`` against
  ``ffsr scan --no-robustness``, both with their imports.

Neither computes the best attitude's robustness radius (the campaign's ``robustness=False``, the scan's
default), so both classify the same attitudes and nothing more.

Prints campaign(2) / scan(2), which is the campaign's overhead (the goal: under 1.15), in process and as
commands, and campaign(1) / campaign(2), the speed-up of a second worker (at most 2 on 2 cores; less when
other work shares them). The overhead is mostly a fixed cost (the cluster's start-up, about 1 s), so it falls
as ``--samples`` grows.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ffsr_pin.analysis.scan import scan_attitudes  # noqa: E402
from ffsr_pin.campaign import Store, load_campaign  # noqa: E402
from ffsr_pin.campaign.executor import dask_client, run_campaign  # noqa: E402
from ffsr_pin.config import load_config  # noqa: E402


def campaign_seconds(campaign_file: Path, workers: int, folder: Path) -> tuple[float, list]:
    """Wall time of a whole embedded campaign: parsing, cluster start and stop, every chunk in SQLite."""
    db = folder / f"bench_{workers}.sqlite"
    start = time.perf_counter()
    campaign = load_campaign(campaign_file)
    store = Store.open_for_run(db, campaign, force=True)
    with dask_client(workers=workers) as client:
        run_campaign(campaign, store, client, progress=False, robustness=False)
    seconds = time.perf_counter() - start
    rows = store.sample_rows()
    store.close()
    return seconds, rows


def command_seconds(command: list[str], cwd: Path) -> float:
    start = time.perf_counter()
    subprocess.run(command, cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--samples", type=int, default=4096)
    parser.add_argument("--chunk", type=int, default=256)
    parser.add_argument("--repeat", type=int, default=2, help="interleaved rounds; the best time of each is kept")
    args = parser.parse_args()
    config = load_config(ROOT / "configs" / "example2.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        campaign_file = folder / "bench.yaml"
        campaign_file.write_text(
            yaml.safe_dump(
                {
                    "configuration": str(ROOT / "configs" / "example2.yaml"),
                    "samples": args.samples,
                    "chunk": args.chunk,
                }
            )
        )
        (case,) = load_campaign(campaign_file).cases
        quaternions = case.attitudes()

        ffsr = str(Path(sys.executable).with_name("ffsr"))
        scan_command = [
            ffsr,
            "scan",
            str(ROOT / "configs" / "example2.yaml"),
            "--samples",
            str(args.samples),
            "--no-robustness",
            "--no-progress",
        ]
        campaign_command = [
            ffsr,
            "campaign",
            str(campaign_file),
            "--db",
            str(folder / "command.sqlite"),
            "--force",
            "--no-robustness",
            "--no-progress",
        ]
        scan_2 = campaign_2 = campaign_1 = scan_command_2 = campaign_command_2 = float("inf")
        for _ in range(args.repeat):  # interleaved, best of each: the load of a shared machine drifts
            start = time.perf_counter()
            scan = scan_attitudes(config, quaternions, workers=2, progress=False)
            scan_2 = min(scan_2, time.perf_counter() - start)
            seconds, rows = campaign_seconds(campaign_file, 2, folder)
            campaign_2 = min(campaign_2, seconds)
            seconds, rows_1 = campaign_seconds(campaign_file, 1, folder)
            campaign_1 = min(campaign_1, seconds)
            scan_command_2 = min(scan_command_2, command_seconds(scan_command, folder))
            campaign_command_2 = min(campaign_command_2, command_seconds(campaign_command, folder))

    same = rows == rows_1 and [bool(r[7]) for r in rows] == [s.admissible for s in scan.samples]
    print(
        f"{args.samples} attitudes of Example 2, chunks of {args.chunk}, best of {args.repeat} interleaved rounds; "
        f"rows identical across runs and to the scan: {same}"
    )
    print(f"  plain scan, process pool of 2 : {scan_2:7.2f} s")
    print(f"  campaign, 2 workers           : {campaign_2:7.2f} s")
    print(f"  campaign, 1 worker            : {campaign_1:7.2f} s")
    print(f"  ffsr scan --no-robustness     : {scan_command_2:7.2f} s  (the whole command)")
    print(f"  ffsr campaign --no-robustness : {campaign_command_2:7.2f} s  (the whole command)")
    print(f"campaign(2 workers) / plain scan(2)   = {campaign_2 / scan_2:.3f}  (overhead in process; goal < 1.15)")
    print(
        f"ffsr campaign / ffsr scan             = {campaign_command_2 / scan_command_2:.3f}  (overhead of the commands; goal < 1.15)"
    )
    print(f"campaign(1 worker) / campaign(2)      = {campaign_1 / campaign_2:.3f}  (speed-up of the second worker)")


if __name__ == "__main__":
    main()
