"""Reading the project's TOML files (scenario, campaign study, report study) and finding the bundled ones.

The bundled analysis files (the two-link arm's and the rigid body's scenarios, the report study ``two-link-arm``,
the campaign study ``campaign-two-link-arm``) are package data in ``mpadrc/analysis/`` (a study package adds
its own folder through the entry point ``mpadrc.studies``),
read through :mod:`importlib.resources`, so a non-editable install finds them from any directory.  In a
checkout, ``analysis/`` at the top is a link to that folder.
"""

from __future__ import annotations

import os
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from mpadrc.errors import ConfigError, InputError

# ``read_toml``, ``file_errors`` and ``resolve_relative`` are the file loaders' plumbing, ``check_out_dir`` (and
# its write test ``probe_writable``) the commands' output-folder check, ``STUDY_GROUP`` the entry-point group
# ``study_dirs`` reads (importable, not exported).
__all__ = ["analysis_dir", "bundled_file", "bundled_names", "study_dirs"]


def file_errors(fn):
    """Decorate a file validator: a bad value (:class:`InputError`) leaves it as a :class:`ConfigError` (the same
    one-line message naming the key), the error type of a bad file."""
    import functools

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except ConfigError:
            raise
        except InputError as exc:
            raise ConfigError(str(exc)) from None

    return wrapper


def analysis_dir() -> Path:
    """The folder of the bundled analysis files (``mpadrc/analysis`` inside the installed package)."""
    return Path(str(resources.files("mpadrc") / "analysis"))


#: The entry-point group through which an installed study package offers its folder of study files (the
#: entry point loads a :class:`~pathlib.Path`); its files are found by bare name like the core's own.
STUDY_GROUP = "mpadrc.studies"


def study_dirs() -> tuple[Path, ...]:
    """The folders searched for a bare file name: the core's :func:`analysis_dir`, then each installed study
    package's folder (entry-point group :data:`STUDY_GROUP`, in name order)."""
    from importlib.metadata import entry_points

    dirs = [analysis_dir()]
    for ep in sorted(entry_points(group=STUDY_GROUP), key=lambda e: e.name):
        d = Path(ep.load())
        if d not in dirs:
            dirs.append(d)
    return tuple(dirs)


#: The report study of the core, built by ``mpadrc report`` when no installed study package names its own.
CORE_STUDY = "two-link-arm"


def default_study() -> str:
    """The report study ``mpadrc report`` builds without ``--study``: that of the first installed study package
    (entry-point group :data:`STUDY_GROUP`, in name order) whose folder holds a study file named as its entry
    point (``NAME = "pkg:DIR"`` offering ``DIR/NAME.toml``), else the core's :data:`CORE_STUDY`."""
    from importlib.metadata import entry_points

    for ep in sorted(entry_points(group=STUDY_GROUP), key=lambda e: e.name):
        if (Path(ep.load()) / f"{ep.name}.toml").is_file():
            return ep.name
    return CORE_STUDY


def bundled_names() -> tuple[str, ...]:
    """The names (file stems) of the bundled analysis files (the core's and the study packages'), sorted."""
    return tuple(sorted({p.stem for d in study_dirs() for p in d.glob("*.toml")}))


def bundled_file(name: str, prefix: str = "") -> Path | None:
    """The bundled file ``prefix + name + ".toml"``, or None when ``name`` is not a bundled name.

    Parameters
    ----------
    name : str
        A bare name (no folder, no ``.toml``): ``"two-link-arm-sim"``, ``"two-link-arm"``...
    prefix : str
        Prepended to the file stem (``"campaign-"`` for campaign studies).

    Raises InputError when more than one folder of :func:`study_dirs` holds the file (two study packages, or a
    stale copy of one in an old build, offering the same name).
    """
    text = str(name)
    if not text or "/" in text or "\\" in text or text.endswith(".toml"):
        return None
    found = [d / f"{prefix}{text}.toml" for d in study_dirs() if (d / f"{prefix}{text}.toml").is_file()]
    if len(found) > 1:  # two packages (or a stale copy of one) offer the name: neither is taken silently
        raise InputError(f"bundled name {text!r} is offered by more than one folder: {', '.join(map(str, found))}")
    return found[0] if found else None


def resolve_relative(text: str, base_dir: Path | None, where: str) -> str:
    """A file named in a study: a path relative to ``base_dir`` (the study's folder) or absolute, else a bundled
    name (``two-link-arm-sim``); returns the bundled name or the resolved absolute path.  ``where`` labels the error."""
    p = Path(text)
    if not p.is_absolute() and base_dir is not None:
        p = base_dir / p
    if p.is_file():
        return str(p.resolve())
    if bundled_file(text) is not None:
        return text
    raise InputError(f"{where}: file not found: {text!r}")


def read_toml(path: Path) -> tuple[dict[str, Any], str]:
    """Parse the TOML file ``path``; return ``(data, text)``.

    Raises
    ------
    ConfigError
        The file is not UTF-8 text, not valid TOML, or nests arrays or inline tables deeper than the parser's
        recursion allows (the message names the file).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{path.name}: not a text file (UTF-8 TOML expected)") from None
    try:
        return tomllib.loads(text), text
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path.name}: not valid TOML: {exc}") from None
    except RecursionError:
        # tomllib's parser recurses once per level of nested arrays or inline tables: a file nested deeper
        # than the interpreter's recursion limit is refused here, at the parse of the user's text
        raise ConfigError(f"{path.name}: not valid TOML here: arrays or inline tables nest too deep") from None


def check_out_dir(
    out_dir: str | Path,
    *,
    replaces: str | None = None,
    journal: str | None = None,
    resume: bool = False,
    parents: bool = False,
    name: str = "out_dir",
    resume_name: str = "resume=True",
) -> Path:
    """Validate an output folder before any computation (the report's and the campaign's: one set of rules).

    ``out_dir`` is an existing folder, or does not exist and its parent is a writable folder (with ``parents``:
    its nearest existing ancestor; the caller creates the missing ones).

    Parameters
    ----------
    out_dir : str or Path
    replaces : str, optional
        The marker file of an output written wholesale (the report's ``report.json``): the folder is replaced,
        so its parent must be writable, and an existing non-empty folder without that file is refused.
    journal : str, optional
        The journal file of a resumable output (the campaign's): an existing journal needs ``resume``.
    resume : bool
    parents : bool
    name, resume_name : str
        How messages name the folder and the resume switch: the library's argument names by default; a command
        passes its flags (``"--out"``, ``"--resume"``).

    Returns
    -------
    Path
        ``out_dir`` as a Path.
    """
    path = Path(out_dir)
    if parents and not path.exists():
        top = path
        while not top.parent.exists() and top.parent != top:
            top = top.parent
        check_out_dir(top, replaces=replaces, journal=journal, resume=resume, name=name, resume_name=resume_name)
        return path
    if path.exists() and not path.is_dir():
        raise InputError(f"{name}: {path} exists and is not a folder")
    if replaces is not None and path.is_dir() and any(path.iterdir()) and not (path / replaces).is_file():
        raise InputError(f"{name}: {path} is a non-empty folder that holds no {replaces}; refusing to replace it")
    if journal is not None and (path / journal).exists() and not resume:
        raise InputError(
            f"{name}: {path} already holds a campaign journal; pass {resume_name} to continue it "
            "or choose another folder"
        )
    folder = (
        path
        if path.is_dir() and replaces is None
        else (path.resolve().parent if replaces is not None else (path.parent if str(path.parent) else Path(".")))
    )
    if not folder.is_dir():
        raise InputError(f"{name}: parent folder does not exist: {folder}")
    probe_writable(folder, name)
    return path


def probe_writable(folder: str | Path, name: str) -> None:
    """Prove that files can be created in the existing folder ``folder``: create one and remove it.

    ``os.access`` answers from the permission bits only: as root it says yes for ``/proc`` or a read-only
    mount, where the first real write fails after the computation.  Creating a file is the test the output
    itself will face.

    Parameters
    ----------
    folder : str or Path
        An existing folder.
    name : str
        How the message names the folder (the flag, e.g. ``"--out"``).

    Raises
    ------
    InputError
        When the file cannot be created there (the message carries the operating system's reason).
    """
    import tempfile

    try:
        fd, probe = tempfile.mkstemp(prefix=".mpadrc-write-probe-", dir=folder)
    except OSError as exc:
        raise InputError(f"{name}: folder is not writable: {folder} ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(probe)
