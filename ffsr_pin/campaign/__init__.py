"""Campaigns: many scans (robots × paths × margins × momenta × samples), or many capture windows (a ``target``
axis), on Dask, with results in SQLite.

- :mod:`.cases`: a campaign file -> self-contained cases (configuration mapping + URDF text);
- :mod:`.tasks`: what a worker runs, one chunk of attitudes of one case (or a capture case's whole window);
- :mod:`.executor`: the Dask client (embedded LocalCluster or a scheduler) and the run loop;
- :mod:`.store`: the SQLite database (campaign, cases, samples, summary, captures) and resuming;
- :mod:`.captures`: a capture case's row.
"""

from ffsr_pin.campaign.cases import AXES, Campaign, Case, load_campaign
from ffsr_pin.campaign.store import Store

__all__ = ["AXES", "Campaign", "Case", "Store", "load_campaign"]
