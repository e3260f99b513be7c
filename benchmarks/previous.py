"""An older revision of the package beside today's, in this process: the peer of a benchmark
that compares with the previous version.

``previous(rev)`` takes the package's folders at git revision ``rev`` (``git archive``, so the
checkout is not touched) into a temporary folder laid out as the installed package
(:func:`layout`), and yields a :class:`Version`. Code of that version runs inside
``version.active()``: its ``wetclutch`` modules are then the ones in ``sys.modules`` and its
folder is first on ``sys.path``, so that its absolute and lazy imports resolve to itself; today's
modules are put back on leaving. Both versions thus run in one process, alternately, on the same
inputs.
"""

from __future__ import annotations

import importlib
import inspect
import subprocess
import sys
import tarfile
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from io import BytesIO
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# the previous version the benchmarks compare with unless they name another: main before
# issue 41 (benchmarks run by CI); move it forward when a release is made
PREVIOUS = "39fd955"
PACKAGE = "wetclutch"
# the thermocouple traces of two versions on the default step agree within its stated time error
# (docs/physics.md: 0.035 K on Case 2): the sump, which the versions before issue 41 stepped by
# explicit Euler (a first-order part), moves them by a few mK
SAME_K = 0.035
SUBPACKAGES = ("wcdata", "simulate", "calibration", "workflows")


def layout(source: Path, folder: Path) -> Path:
    """A folder where ``import wetclutch`` finds the code of the checkout ``source`` whole.

    The repository keeps the subpackages beside ``wetclutch/`` (the editable install maps
    them); ``source`` itself first on the path would give its ``wetclutch/`` only, and the
    editable install's finder would import today's subpackages under it.

    Parameters
    ----------
    source : pathlib.Path
        A checkout (or archive) of the repository.
    folder : pathlib.Path
        Where to make the layout (created).

    Returns
    -------
    pathlib.Path
        ``folder``, to put first on ``sys.path`` or ``PYTHONPATH``.
    """
    pkg = folder / PACKAGE
    pkg.mkdir(parents=True)
    for name in ("__init__.py", "__main__.py", "cli"):
        (pkg / name).symlink_to(source / PACKAGE / name)
    for name in SUBPACKAGES:
        (pkg / name).symlink_to(source / name)
    return folder


def _today() -> dict:
    return {k: m for k, m in sys.modules.items() if k == PACKAGE or k.startswith(PACKAGE + ".")}


class Version:
    """An older revision's package, importable in this process (see the module's text).

    Parameters
    ----------
    rev : str
        The git revision.
    source : pathlib.Path
        Its files.
    folder : pathlib.Path
        Their layout (:func:`layout`).
    """

    def __init__(self, rev: str, source: Path, folder: Path):
        self.rev, self.source, self.folder = rev, source, folder
        self._modules: dict = {}

    @contextmanager
    def active(self) -> Iterator[None]:
        """Run the block with this version's modules as ``wetclutch``."""
        today = _today()
        for name in today:
            del sys.modules[name]
        sys.modules.update(self._modules)
        sys.path.insert(0, str(self.folder))
        importlib.invalidate_caches()
        try:
            yield
        finally:
            sys.path.remove(str(self.folder))
            self._modules = _today()
            for name in self._modules:
                del sys.modules[name]
            sys.modules.update(today)

    def module(self, name: str):
        """This version's module ``name`` (``"wetclutch.simulate"``, ...).

        Parameters
        ----------
        name : str
            A module of the package.

        Returns
        -------
        module
        """
        with self.active():
            module = importlib.import_module(name)
        self._check(name, module.__file__)
        return module

    def get(self, dotted: str):
        """This version's ``module.attribute`` (``"wetclutch.workflows.gap.close"``), resolved
        inside :meth:`active`: a face attaches its names lazily, and outside it the lookup
        would import today's submodule.

        Parameters
        ----------
        dotted : str
            A public name of the package with its module.

        Returns
        -------
        object
        """
        name, attr = dotted.rsplit(".", 1)
        with self.active():
            obj = getattr(importlib.import_module(name), attr)
            where = inspect.getfile(inspect.unwrap(obj))
        self._check(dotted, where)
        return obj

    def _check(self, name: str, where: str) -> None:
        # today's code in its place would compare today with itself
        if not Path(where).resolve().is_relative_to(self.source.resolve()):
            raise RuntimeError(f"{name} of {self.rev} imported from {where}")


@contextmanager
def previous(rev: str) -> Iterator[Version]:
    """The package at git revision ``rev``, for the duration of the block.

    Parameters
    ----------
    rev : str
        A revision of this repository.

    Yields
    ------
    Version
    """
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev, PACKAGE, *SUBPACKAGES],
                             check=True, capture_output=True).stdout
    with tempfile.TemporaryDirectory(prefix=f"wetclutch-{rev}.") as tmp:
        source = Path(tmp) / "source"
        with tarfile.open(fileobj=BytesIO(archive)) as tar:
            tar.extractall(source, filter="data")
        yield Version(rev, source, layout(source, Path(tmp) / "package"))
