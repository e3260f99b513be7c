"""A lab's inbox: a folder tree where instruments drop files, described by ``wetclutch.toml``.

A ``wetclutch.toml`` in a folder says what its files are, for every file below it::

    kind = "pin_on_disc"
    material = "bronze_normal"
    fluid = "atf"
    format = "csv"                   # optional: the reader (default: from the suffix)
    profile = "rig.toml"             # optional: a TOML profile, beside this file
    ignore = ["*.md", "notes/*"]     # optional: files that are not data

    [attrs]                          # attributes the files lack (as --attr)
    pin_diameter = "3 mm"
    [units]                          # column units (as --unit)
    Fx = "gf"
    [map]                            # canonical name = column (as --map)
    friction_force = "Fx"
    [const]                          # constant channels (as --const)
    temperature = "23 degC"

    [[files]]                        # files matching a pattern (relative to this folder)
    pattern = "*_hs.csv"
    [files.attrs]
    sweep = "high_speed"

A subfolder's file overrides its parent's keys (the tables key by key); a folder's ``[[files]]``
entries apply to the files below it that match, in order, after that folder's own keys and
before its subfolders' (the last match winning). TOML files in the inbox are configuration,
never data. One inbox per store: a file is known by its path in the inbox. Keys are checked
as strictly as the other TOML files: an unknown one is refused naming the nearest valid key.
"""

from __future__ import annotations

import fnmatch
import hashlib
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from wetclutch.wcdata._config import nearest
from wetclutch.wcdata._errors import InputError
from wetclutch.wcdata._schema import KINDS

CONFIG = "wetclutch.toml"
_SCALARS = {"kind": str, "material": str, "fluid": str, "format": str, "profile": str,
            "range_check": bool, "consistency_check": bool, "confirm_units": bool}
_TABLES = ("attrs", "units", "map", "const")
_REQUIRED = ("kind", "material", "fluid")


@dataclass
class InboxFile:
    """One file of an inbox and what its ``wetclutch.toml`` files say it is.

    Parameters
    ----------
    path : pathlib.Path
        The file.
    rel : str
        Its path relative to the inbox (``/``-separated): its name in the inbox.
    options : dict
        ``kind``, ``material``, ``fluid`` and the ingest options (``fmt``, ``attrs``,
        ``mapping``, ``units``, ``constants``, ``range_check``, ``confirm_units``,
        ``consistency_check``) and ``profile`` (a path or None).
    problem : str, optional
        Why the file cannot be ingested as described (a bad or incomplete
        ``wetclutch.toml``); empty when it can.
    """

    path: Path
    rel: str
    options: dict = field(default_factory=dict)
    problem: str = ""

    @property
    def settings_sha256(self) -> str:
        """sha256 of the options and of the profile's bytes (a changed setting, or a
        corrected profile, makes the file new again)."""
        h = hashlib.sha256(json.dumps(self.options, sort_keys=True, default=str).encode())
        profile = self.options.get("profile")
        if profile and Path(profile).is_file():
            h.update(Path(profile).read_bytes())
        return h.hexdigest()


def _table(raw: dict, where: str, *, entry: bool) -> dict:
    valid = (*_SCALARS, *_TABLES, *(("pattern",) if entry else ("ignore", "files")))
    out: dict = {}
    for key, value in raw.items():
        if key not in valid:
            what = "table" if isinstance(value, dict) else "key"
            raise InputError(f"{where}: unknown {what} {key!r}{nearest(key, valid)}; valid "
                             f"here: {', '.join(valid)}")
        if key in _SCALARS or key == "pattern":
            kind = _SCALARS.get(key, str)
            if not isinstance(value, kind):
                raise InputError(f"{where}: {key!r} must be a {kind.__name__}, found "
                                 f"{value!r}")
            if key == "kind" and value not in KINDS:
                raise InputError(f"{where}: unknown kind {value!r}{nearest(value, KINDS)}; "
                                 f"kinds: {', '.join(sorted(KINDS))}")
            out[key] = value
        elif key in _TABLES:
            if not isinstance(value, dict) or any(isinstance(v, dict | list)
                                                  for v in value.values()):
                raise InputError(f"{where}: [{key}] must be a table of NAME = VALUE")
            out[key] = {str(k): str(v) for k, v in value.items()}
        elif key == "ignore":
            if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
                raise InputError(f"{where}: 'ignore' must be a list of file patterns")
            out[key] = value
        else:   # files
            if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
                raise InputError(f"{where}: 'files' must be [[files]] tables")
            entries = []
            for i, item in enumerate(value, 1):
                spot = f"{where}: [[files]] entry {i}"
                entry = _table(item, spot, entry=True)
                if "pattern" not in entry:
                    raise InputError(f"{spot} has no 'pattern'")
                entries.append(entry)
            out[key] = entries
    return out


def read_config(path: str | Path) -> dict:
    """One ``wetclutch.toml``, checked; relative ``profile`` paths resolved beside it.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    dict
        Its keys, checked.

    Raises
    ------
    InputError
        It cannot be read or parsed, or a key or value is wrong; names the file.
    """
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
        raise InputError(f"cannot read: {err}", file=str(path)) from None
    config = _table(raw, str(path), entry=False)
    for part in (config, *config.get("files", [])):
        if "profile" in part:
            part["profile"] = str((path.parent / part["profile"]).resolve())
    return config


def _merge(base: dict, over: dict) -> dict:
    out = {**base, **{k: v for k, v in over.items() if k not in (*_TABLES, "files", "ignore",
                                                               "pattern")}}
    for key in _TABLES:
        if key in over:
            out[key] = {**base.get(key, {}), **over[key]}
    return out


def _options(config: dict, where: str) -> tuple[dict, str]:
    missing = [k for k in _REQUIRED if k not in config]
    if missing:
        return {}, (f"{', '.join(missing)} not given for this file (by a {CONFIG} in its "
                    f"folder or above: {where})")
    if config.get("format") and config.get("profile"):
        return {}, (f"both 'format' and 'profile' given for this file ({where}): a profile is "
                    "the format; give one")
    return {"kind": config["kind"], "material": config["material"], "fluid": config["fluid"],
            "fmt": config.get("format"), "profile": config.get("profile"),
            "attrs": config.get("attrs", {}), "mapping": config.get("map", {}),
            "units": config.get("units", {}), "constants": config.get("const", {}),
            "range_check": config.get("range_check", True),
            "confirm_units": config.get("confirm_units", False),
            "consistency_check": config.get("consistency_check", True)}, ""


def _for_file(item: Path, chain: list[tuple[Path, dict]]) -> dict:
    """A file's configuration: from the inbox down to its folder, each folder's keys, then its
    ``[[files]]`` entries that match the file (so a subfolder's own keys override a parent's
    entries)."""
    config: dict = {}
    for folder, own in chain:
        config = _merge(config, own)
        for entry in own.get("files", []):
            if fnmatch.fnmatch(item.relative_to(folder).as_posix(), entry["pattern"]):
                config = _merge(config, entry)
    return config


def scan_inbox(root: str | Path) -> list[InboxFile]:
    """Every data file of an inbox with what its ``wetclutch.toml`` files say it is.

    Hidden files, TOML files (the ``wetclutch.toml`` files and profiles) and the files the
    ``ignore`` patterns match are not data. A folder whose ``wetclutch.toml`` is bad lists its
    files with the problem (the other folders are not held up).

    Parameters
    ----------
    root : str or Path
        The inbox folder.

    Returns
    -------
    list of InboxFile
        Sorted by their path in the inbox.

    Raises
    ------
    InputError
        ``root`` is not a folder.
    """
    root = Path(root)
    if not root.is_dir():
        raise InputError("the inbox is not a folder", file=str(root))
    found: list[InboxFile] = []

    def walk(folder: Path, chain: list[tuple[Path, dict]], problem: str) -> None:
        here = folder / CONFIG
        if here.is_file() and not problem:
            try:
                chain = [*chain, (folder, read_config(here))]
            except InputError as err:
                problem = str(err)
        for item in sorted(folder.iterdir()):
            if item.name.startswith("."):
                continue
            if item.is_dir():
                walk(item, chain, problem)
                continue
            # TOML files are configuration (wetclutch.toml, the profiles), never lab data
            if item.suffix.lower() == ".toml" or not item.is_file():
                continue
            if any(fnmatch.fnmatch(item.relative_to(base).as_posix(), pattern)
                   for base, own in chain for pattern in own.get("ignore", [])):
                continue
            rel = item.relative_to(root).as_posix()
            if problem:
                found.append(InboxFile(item, rel, problem=problem))
                continue
            options, why = _options(_for_file(item, chain), str(folder))
            found.append(InboxFile(item, rel, options, why))

    walk(root, [], "")
    return sorted(found, key=lambda f: f.rel)
