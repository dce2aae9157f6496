"""The one cache directory of mpadrc: generated plant modules (``plants/``) and simulation loop modules
(``loops/``), each loaded from numba's on-disk cache by later processes.  Deleting it is always safe.

The root is ``$MPADRC_CACHE_DIR`` when set, else the platform's user cache: ``$XDG_CACHE_HOME/mpadrc`` (default
``~/.cache/mpadrc``) on Linux, ``~/Library/Caches/mpadrc`` on macOS, ``%LOCALAPPDATA%\\mpadrc\\Cache`` on
Windows.  When that folder cannot be written (a read-only home, a sandbox), the cache is
``<tempdir>/mpadrc-<uid>`` instead, so a run never fails for want of a cache.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

__all__ = ["cache_dir"]


def _root() -> Path:
    env = os.environ.get("MPADRC_CACHE_DIR")
    if env:
        return Path(env)
    if sys.platform == "darwin":
        return Path.home() / "Library" / "Caches" / "mpadrc"
    if os.name == "nt":
        return Path(os.environ.get("LOCALAPPDATA", Path.home() / "AppData" / "Local")) / "mpadrc" / "Cache"
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "mpadrc"


def cache_dir(kind: str | None = None) -> Path:
    """The cache root (module docstring), or its subfolder ``kind`` (``"plants"``, ``"loops"``), created and
    proved writable (a file is created and removed there); the temporary-folder fallback otherwise.  Never raises:
    when the fallback cannot be made either, it is returned as it is, and the caller's write fails there (the
    plants then compile in memory, saying why)."""
    folder = _root() if kind is None else _root() / kind
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / f".probe-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError:
        user = os.getuid() if hasattr(os, "getuid") else "user"
        base = Path(tempfile.gettempdir()) / f"mpadrc-{user}"
        folder = base if kind is None else base / kind
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError:
            pass
    return folder
