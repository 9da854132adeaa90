"""Campaigns: run a doe.yaml's design and optimiser against real LIGGGHTS.

The loop is ask -> run -> tell (:mod:`calib.campaign.loop`); each batch of runs goes
through :mod:`calib.campaign.batch` (claim, submit, store, mirror). Every simulation is a *run*
with an input hash (:func:`calib.identity.run_key`); a run already finished in the store is
never started again, so a killed campaign, rerun, replays the same asks, finds their
results and continues where it stopped. A failed run is recorded with LIGGGHTS's message
and told to the optimiser as a failure; the campaign goes on. A campaign that finished
records the digest of its question (:func:`doe_digest`); the same doe again starts
nothing. :mod:`~calib.campaign.checks` holds what is checked before any run,
:mod:`~calib.campaign.walltime` the ``--walltime`` pricing and the stop message,
:mod:`~calib.campaign.replay` what a resumed campaign reads back from its store.
"""

from calib.campaign.checks import check_campaign, doe_digest, is_answered, is_concluded
from calib.campaign.loop import Campaign, run_campaign
from calib.campaign.specs import CampaignResult, RunSpec

__all__ = [
    "Campaign",
    "CampaignResult",
    "RunSpec",
    "check_campaign",
    "doe_digest",
    "is_answered",
    "is_concluded",
    "run_campaign",
]
