"""Shared helpers for the campaign tests: study dictionaries built from the bundled campaign-quick.toml."""

from __future__ import annotations

import copy
import os
import tomllib

from mpadrc.config import analysis_dir, bundled_file

ANALYSIS = analysis_dir()  # the bundled files (package data)
QUICK = bundled_file("campaign-quick")
IS_QUICK = os.environ.get("MPADRC_QUICK") == "1"


def quick_dict() -> dict:
    """A fresh copy of the quick study as a dict."""
    return copy.deepcopy(tomllib.loads(QUICK.read_text()))


def study(**campaign):
    """The quick study with ``[campaign]`` keys replaced."""
    from mpadrc.campaign import CampaignStudy

    d = quick_dict()
    d["campaign"].update(campaign)
    return CampaignStudy.from_dict(d, base_dir=ANALYSIS)
