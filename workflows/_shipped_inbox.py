"""The shipped datasets laid out as a lab's inbox: ``MATERIAL/FLUID/KIND/`` folders, each level
with the ``wetclutch.toml`` that says what it adds (the material, the fluid, the kind), and
``[[files]]`` entries for the files that need a format or attributes of their own. The how-to,
the tests and the update benchmark start from it.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

from wetclutch.workflows._demo import DATASETS, load_manifest


def _toml_value(value: object) -> str:
    return "true" if value is True else "false" if value is False else f'"{value}"'


def shipped_inbox(folder: str | Path, *, datasets: Path = DATASETS,
                  keep: Callable[[dict], bool] | None = None) -> Path:
    """Copy the shipped files (those ``keep`` accepts) into an inbox tree at ``folder``.

    Parameters
    ----------
    folder : str or Path
        The inbox (created; files already there are replaced).
    datasets : pathlib.Path, optional
        The folder with ``manifest.json``.
    keep : callable, optional
        ``keep(entry) -> bool`` on each manifest entry (default: every file).

    Returns
    -------
    pathlib.Path
        The inbox.
    """
    root = Path(folder)
    entries = [e for e in load_manifest(datasets) if keep is None or keep(e)]
    special: dict[Path, list[str]] = {}
    for e in entries:
        leaf = root / e["material"] / e["fluid"] / e["kind"]
        leaf.mkdir(parents=True, exist_ok=True)
        src = datasets / e["path"]
        shutil.copyfile(src, leaf / src.name)
        for path, text in ((root / e["material"], f'material = "{e["material"]}"\n'),
                           (root / e["material"] / e["fluid"], f'fluid = "{e["fluid"]}"\n')):
            (path / "wetclutch.toml").write_text(text)
        if e.get("format") or e.get("attrs"):
            lines = ["[[files]]", f'pattern = "{src.name}"']
            if e.get("format"):
                lines.append(f'format = "{e["format"]}"')
            if e.get("attrs"):
                lines.append("[files.attrs]")
                lines += [f"{k} = {_toml_value(v)}" for k, v in e["attrs"].items()]
            special.setdefault(leaf, []).append("\n".join(lines))
        (leaf / "wetclutch.toml").write_text(f'kind = "{e["kind"]}"\n')
    for leaf, blocks in special.items():
        with open(leaf / "wetclutch.toml", "a") as f:
            f.write("\n" + "\n\n".join(blocks) + "\n")
    return root
