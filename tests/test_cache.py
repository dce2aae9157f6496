"""The one cache directory (mpadrc._cache): the environment variable, the platform rule, the fallback when the
folder cannot be written, and both users of it (plants/ and loops/) under the same root."""

from __future__ import annotations

import os
import sys

import pytest

from mpadrc import _cache
from mpadrc.plants import mechanical
from mpadrc.sim import _compile


def test_the_variable_names_the_root_and_both_kinds_live_under_it(tmp_path, monkeypatch):
    monkeypatch.setenv("MPADRC_CACHE_DIR", str(tmp_path / "c"))
    assert _cache.cache_dir() == tmp_path / "c"
    assert mechanical.cache_dir() == tmp_path / "c" / "plants" and mechanical.cache_dir().is_dir()
    assert _compile.cache_dir() == tmp_path / "c" / "loops" and _compile.cache_dir().is_dir()
    assert not list((tmp_path / "c" / "plants").glob(".probe-*"))  # the writability probe is removed


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the XDG rule is Linux's")
def test_without_the_variable_the_xdg_cache(tmp_path, monkeypatch):
    monkeypatch.delenv("MPADRC_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert _cache.cache_dir("plants") == tmp_path / "xdg" / "mpadrc" / "plants"


@pytest.mark.skipif(os.geteuid() == 0 if hasattr(os, "geteuid") else True, reason="root writes a read-only folder")
def test_an_unwritable_root_falls_back_to_the_temporary_folder(tmp_path, monkeypatch):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        monkeypatch.setenv("MPADRC_CACHE_DIR", str(ro / "cache"))
        got = _cache.cache_dir("loops")
        assert got.parent.name.startswith("mpadrc-") and got.name == "loops" and got.is_dir()
    finally:
        ro.chmod(0o700)


def test_a_file_in_place_of_the_root_falls_back_to_the_temporary_folder(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("MPADRC_CACHE_DIR", str(blocker))
    got = _cache.cache_dir("plants")
    assert got.name == "plants" and got.parent.name.startswith("mpadrc-") and got.is_dir()
