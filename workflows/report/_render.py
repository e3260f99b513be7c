"""Rendering the report notebook (papermill) to executed .ipynb + self-contained HTML, and the
index of all reports.

The template (``template.ipynb`` beside this module) holds the parameters and the set-up; one
cell per registered section (:func:`wetclutch.workflows.report.registered`) and the sidecar cell
are appended before it runs, so the notebook never lists sections itself. It runs in the
``python3`` kernel that ``ipykernel`` installs into the environment (named explicitly: papermill
raises NoSuchKernel otherwise). Figures are embedded in the HTML as PNG data.

A report is published whole: its notebook, HTML, sidecar and tables (``STEM.xlsx``, a sheet per
table, and ``STEM.tables/NAME.csv``) are made in a staging folder beside
the report (``.report_MATERIAL_FLUID.PID.XXXX.partial``, the kernel's working folder, which
also holds the kernel's connection file) and renamed into place together. A failed or stopped
render leaves the previous report as it was; a killed one leaves its staging folder, which the
next render in that folder removes.
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import signal
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import nbformat
from nbconvert import HTMLExporter

from wetclutch.wcdata import InputError, Store
from wetclutch.workflows.report._compare import (
    criteria,
    write,
)
from wetclutch.workflows.report._registry import registered
from wetclutch.workflows.report._style import REPORT_CSS

TEMPLATE = Path(__file__).resolve().with_name("template.ipynb")
KERNEL = "python3"


class ReportError(RuntimeError):
    """A report cell failed: the command exits 1 naming the pair, the cell and the error."""


def _literal(path: Path) -> str:
    """A path papermill takes as it is: it formats its paths with the parameters, so a brace
    in a folder or a pair's name would be a placeholder."""
    return str(path).replace("{", "{{").replace("}", "}}")


def render(store: str | Path, material: str, fluid: str, out: str | Path,
           template: Path | None = None, *, kernel: SharedKernel | None = None,
           inputs_key: str | None = None) -> dict:
    """Execute and render the report of one pair, and publish it.

    The notebook, the HTML and the sidecar are made in a staging folder beside them and moved
    into place together when all three are done: a render that fails or is stopped leaves the
    pair's previous report as it was, and no partial notebook (a failed cell's notebook is kept
    as ``report_MATERIAL_FLUID.failed.ipynb``). The kernel's connection file lives in the
    staging folder too, and goes with it.

    Parameters
    ----------
    store : str or Path
        The store's folder.
    material, fluid : str
        The pair.
    out : str or Path
        The report folder (created); ``report_MATERIAL_FLUID.{ipynb,html,json}`` go there.
    template : Path, optional
        Another template notebook (default: ``TEMPLATE``).
    kernel : SharedKernel, optional
        A kernel that runs several reports (``shared_kernel``); default: one started for
        this report.
    inputs_key : str, optional
        The hash of what the report was made from (``wetclutch update``), kept in its sidecar
        as ``inputs_key``.

    Returns
    -------
    dict
        ``material``, ``fluid``, ``html`` and ``ipynb`` paths, the ``sidecar`` numbers and the
        ``seconds`` it took.

    Raises
    ------
    wetclutch.wcdata.InputError
        No store at ``store`` (bad input: nothing is written).
    ReportError
        A cell failed: names the pair, the cell (and its section) and the error.
    """
    template = template or TEMPLATE
    Store(store).records()   # bad input (no store) before anything is written
    out = Path(out).resolve()
    if not template.is_file():
        raise InputError("report template not found (run from a clone installed with "
                         "'pip install -e .')", file=str(template))
    stem = f"report_{material}_{fluid}"
    out.mkdir(parents=True, exist_ok=True)
    if kernel is None:
        _sweep(out)
    # beside the report (one file system: the moves into place are renames)
    staging = Path(tempfile.mkdtemp(prefix=f".{stem}.{os.getpid()}.", suffix=".partial",
                                    dir=out))
    start = time.monotonic()
    try:
        _execute(_notebook(template, staging), staging, stem,
                 {"store": str(Path(store).resolve()), "material": material, "fluid": fluid,
                  "out": str(out)}, kernel)
        body = _html(staging / f"{stem}.ipynb")
        (staging / f"{stem}.html").write_text(printable(body), encoding="utf-8")
        sidecar = json.loads((staging / f"{stem}.json").read_text())
        if inputs_key is not None:
            sidecar["inputs_key"] = inputs_key
            (staging / f"{stem}.json").write_text(json.dumps(sidecar, indent=2))
        _publish(staging, out, stem)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return {"material": material, "fluid": fluid, "html": out / f"{stem}.html",
            "ipynb": out / f"{stem}.ipynb", "sidecar": sidecar,
            "seconds": time.monotonic() - start}


def _notebook(template: Path, staging: Path) -> nbformat.NotebookNode:
    """The template with a cell per registered section and the sidecar cell (writing into
    ``staging``) appended."""
    nb = nbformat.read(template, as_version=4)
    for s in registered():
        module = s.render.__module__
        if module == "__main__" or module.startswith("<"):
            raise ReportError(f"report section {s.name!r} is defined in a script ({module}): "
                              "the report's kernel cannot import it; put it in a module, or "
                              "register it through the entry-point group "
                              "wetclutch.report_sections")
        # importing the section's module registers it in the kernel too
        cell = nbformat.v4.new_code_cell(f"import {module}\nreport.show(ctx, {s.name!r})")
        cell.metadata["tags"] = [f"section:{s.name}"]
        nb.cells.append(cell)
    # the sidecar and the tables beside the notebook, in the staging folder (a shared kernel
    # runs elsewhere); the appendix (how the report was made) ends it
    folder = repr(str(staging))
    nb.cells.append(nbformat.v4.new_code_cell(f"report.write_sidecar(ctx, {folder})\n"
                                              f"report.write_tables(ctx, {folder})\n"
                                              "report.appendix(ctx)"))
    return nb


def _execute(nb: nbformat.NotebookNode, staging: Path, stem: str, parameters: dict,
             kernel: SharedKernel | None = None) -> None:
    """Run ``nb`` with papermill into ``staging/STEM.ipynb`` (in ``kernel``, or in a kernel
    of its own whose working folder is ``staging``); a failed cell's notebook is kept beside
    the report (``STEM.failed.ipynb``)."""
    # start-up time: papermill (and its jupyter client stack) loads only to render
    import papermill

    built, executed = staging / f"{stem}.template.ipynb", staging / f"{stem}.ipynb"
    nbformat.write(nb, built)
    own = kernel is None
    kernel = kernel or SharedKernel(staging)

    kernel.ready()

    def run() -> None:
        papermill.execute_notebook(
            _literal(built), _literal(executed), kernel_name=KERNEL, progress_bar=False,
            parameters=parameters, cwd=str(kernel.folder), km=kernel.manager(),
            extra_arguments=["--IPKernelApp.log_level=ERROR"])  # no transport chatter

    try:
        _stoppable(run, kernel.kill)
    except papermill.PapermillExecutionError as err:
        kept = Path(parameters["out"]) / f"{stem}.failed.ipynb"
        if executed.is_file():
            os.replace(executed, kept)
        raise ReportError(f"report {parameters['material']}/{parameters['fluid']} failed in "
                          f"cell {err.exec_count}{_section_of(kept, err.exec_count)}: "
                          f"{err.ename}: {err.evalue} (executed notebook kept: {kept}; the "
                          "previous report is unchanged)") from None
    finally:
        if own:
            kernel.kill()


def _stoppable(run: Callable[[], None], stop: Callable[[], None]) -> None:
    """``run()`` in a worker thread, its exception raised here; a Ctrl-C here calls ``stop``
    (which makes ``run`` end) and is raised once ``run`` has ended.

    In the main thread nbclient takes SIGINT and SIGTERM while a notebook runs and only
    schedules the kernel's shutdown: the render went on to its end. In a worker it cannot take
    them, and a Ctrl-C stops the render.
    """
    failed: list[BaseException] = []
    done = threading.Event()

    def target() -> None:
        try:
            run()
        except BaseException as err:   # handed to the caller's thread
            failed.append(err)
        finally:
            done.set()

    # an Event, not Thread.join: a join interrupted by Ctrl-C can mark the running thread
    # stopped (CPython 3.11's bpo-45274 handling), and the render would go on unwaited for
    threading.Thread(target=target, name="wetclutch-report", daemon=True).start()
    try:
        while not done.wait(0.2):
            pass
    except BaseException:
        stop()
        done.wait(60)   # nbclient sees the dead kernel within a second, and cleans up
        raise
    if failed:
        raise failed[0]


class SharedKernel:
    """A kernel that runs the notebooks of several reports, one after the other: started
    once (the imports and the store's first opening paid once), with its connection file in
    ``folder``, so that it goes with the folder however the run ends.

    Parameters
    ----------
    folder : pathlib.Path
        The kernel's working folder and the place of its connection file.
    """

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self._km = None
        self._warming: threading.Thread | None = None

    def warm_up(self) -> None:
        """Start the kernel and import the report's modules in it, in a background thread,
        while the caller does other work (an update's fits): the first report then starts at
        once. A failed warm-up is harmless: the report starts the kernel as usual."""
        if self._warming is not None:
            return
        # start-up time: papermill loads only to render
        import papermill

        nb = nbformat.v4.new_notebook()
        nb.cells.append(nbformat.v4.new_code_cell(
            "%matplotlib inline\nimport matplotlib.pyplot as plt\n"
            "from wetclutch.workflows import report\n"
            + "".join(f"import {m}\n" for m in sorted({s.render.__module__
                                                       for s in registered()}))))
        built = self.folder / "warm-up.ipynb"
        nbformat.write(nb, built)

        def run() -> None:
            try:
                papermill.execute_notebook(
                    _literal(built), _literal(built), kernel_name=KERNEL, progress_bar=False,
                    cwd=str(self.folder), km=self.manager(),
                    extra_arguments=["--IPKernelApp.log_level=ERROR"])
            except Exception:   # the report then starts its kernel itself, and says why
                self.kill()
        self._warming = threading.Thread(target=run, name="wetclutch-warm-up", daemon=True)
        self._warming.start()

    def ready(self) -> None:
        """Wait for a warm-up under way to end."""
        if self._warming is not None:
            self._warming.join()

    def manager(self):
        """The kernel manager, made on first use (nbclient starts its kernel then, and leaves
        it running for the next notebook: it does not own it).

        Returns
        -------
        jupyter_client.manager.AsyncKernelManager
        """
        # start-up time: the jupyter client stack loads only to render
        from nbclient import NotebookClient

        if self._km is None or (self._km.has_kernel and not self._alive()):
            # the kernel manager nbclient uses by default (jupyter_client's)
            cls = NotebookClient(nbformat.v4.new_notebook()).kernel_manager_class
            self._km = cls(kernel_name=KERNEL)
            self._km.connection_file = str(self.folder / "kernel.json")
        return self._km

    def _alive(self) -> bool:
        process = getattr(getattr(self._km, "provisioner", None), "process", None)
        return process is not None and process.poll() is None

    def kill(self) -> None:
        """Kill the kernel if it runs (a stopped render's, or at the end of a run)."""
        if self._km is not None and self._alive():
            self._km.provisioner.process.kill()
            self._km.provisioner.process.wait()
        self._km = None


@contextmanager
def shared_kernel(out: str | Path) -> Iterator[SharedKernel]:
    """One kernel for the reports rendered in the block, in a folder of its own in ``out``
    (removed at the end; a killed run's is swept by the next render there).

    Parameters
    ----------
    out : str or Path
        The report folder (created).

    Yields
    ------
    SharedKernel
    """
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    _sweep(out)
    folder = Path(tempfile.mkdtemp(prefix=f".report_kernel.{os.getpid()}.", suffix=".partial",
                                   dir=out))
    kernel = SharedKernel(folder)
    try:
        yield kernel
    finally:
        kernel.kill()
        shutil.rmtree(folder, ignore_errors=True)


def _html(executed: Path) -> str:
    """The executed notebook as HTML, its outputs only."""
    exporter = HTMLExporter()
    exporter.exclude_input = True
    exporter.exclude_input_prompt = True
    exporter.exclude_output_prompt = True
    body, _ = exporter.from_notebook_node(nbformat.read(executed, as_version=4))
    return body


# what the report's files are published in: the page last, so that a reader (and the
# comparison page's link) finds it only when its numbers, notebook and tables are in place
# (.tables: the folder of its CSV files)
PUBLISHED = (".json", ".ipynb", ".xlsx", ".tables", ".html")
# a staging folder: .STEM.PID.RANDOM.partial (tempfile.mkdtemp's random part has no dots)
STAGING = re.compile(r"\.report_.*\.(\d+)\.[a-z0-9_]+\.partial")


def _publish(staging: Path, out: Path, stem: str) -> None:
    """Move the report's files from ``staging`` into ``out``, flushed to disk first, with
    Ctrl-C held until all are there; a stale failed notebook of the pair goes."""
    for suffix in PUBLISHED:
        _fsync(staging / f"{stem}{suffix}")
    with _uninterrupted():
        for suffix in PUBLISHED:
            new, old = staging / f"{stem}{suffix}", out / f"{stem}{suffix}"
            if new.is_dir() and old.is_dir():
                # a folder renames onto no folder: the old one goes into the staging folder,
                # removed with it
                os.replace(old, staging / f"previous{suffix}")
            os.replace(new, old)
        (out / f"{stem}.failed.ipynb").unlink(missing_ok=True)
        _fsync_folder(out)   # the renames themselves


def _fsync(path: Path) -> None:
    """``path`` to disk: a file, or a folder's files and entries."""
    if path.is_dir():
        for child in path.iterdir():
            _fsync(child)
        _fsync_folder(path)
        return
    with open(path, "rb") as f:
        os.fsync(f.fileno())


def _fsync_folder(path: Path) -> None:
    """A folder's entries to disk (POSIX: elsewhere a folder cannot be opened)."""
    if hasattr(os, "O_DIRECTORY"):
        fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextmanager
def _uninterrupted() -> Iterator[None]:
    """SIGINT and SIGTERM held (in the main thread) and delivered once the block is done."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    held = {s: signal.signal(s, lambda n, _: caught.append(n))
            for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in held.items():
            signal.signal(s, signal.SIG_DFL if handler is None else handler)
        if caught:
            signal.raise_signal(caught[0])


def _sweep(out: Path) -> None:
    """Remove the staging folders in ``out`` of renders whose process is gone (killed before
    they could clean up)."""
    if os.name != "posix":   # os.kill(pid, 0) tests a process only there
        return
    for folder in out.glob(".report_*.partial"):
        found = STAGING.fullmatch(folder.name)
        if found and folder.is_dir() and not _alive(int(found.group(1))):
            shutil.rmtree(folder, ignore_errors=True)


def _alive(pid: int) -> bool:
    """Whether the process ``pid`` runs (on this machine)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:   # another user's
        return True
    return True


def printable(page: str) -> str:
    """A report's HTML with its print style (A4, a section a page) and every figure numbered,
    the number naming the section it is in.

    Parameters
    ----------
    page : str
        The HTML nbconvert wrote.

    Returns
    -------
    str
        The HTML with ``REPORT_CSS`` in its head and a ``Figure N (section)`` line after each
        figure.
    """
    parts, n, title, last = [], 0, "", 0
    for m in re.finditer(r"<h2[^>]*>(.*?)</h2>|<img [^>]*>", page, flags=re.S):
        if m.group(0).startswith("<h2"):
            title = html.unescape(re.sub(r"<[^>]+>|¶", "", m.group(1))).strip()
            continue
        n += 1
        parts += [page[last:m.end()], f"<p class='figure-number'>Figure {n}"
                  + (f" ({html.escape(title)})" if title else "") + "</p>"]
        last = m.end()
    page = "".join(parts) + page[last:]
    return page.replace("</head>", f"<style>{REPORT_CSS}</style></head>", 1)


def _section_of(executed: Path, count: int | None) -> str:
    """`` (section NAME)`` for the executed cell numbered ``count``, if it renders a section."""
    try:
        nb = nbformat.read(executed, as_version=4)
    except (OSError, ValueError):
        return ""
    for cell in nb.cells:
        if cell.get("execution_count") == count:
            tags = [t for t in cell.metadata.get("tags", []) if t.startswith("section:")]
            return f" (section {tags[0].removeprefix('section:')})" if tags else ""
    return ""


def render_all(store: str | Path, out: str | Path, pairs: list[tuple[str, str]] | None = None,
               progress: Callable[[str], object] = print, rank_by: str | None = None
               ) -> list[dict]:
    """One report per material/fluid pair in the store, and ``index.html``, the page that
    compares them (:mod:`wetclutch.workflows.report`).

    Parameters
    ----------
    store : str or Path
        The store's folder.
    out : str or Path
        The report folder.
    pairs : list of (str, str), optional
        ``(material, fluid)`` pairs (default: every pair with pin-on-disc or rig data).
    progress : callable, optional
        Called with one line per finished report.
    rank_by : str, optional
        The comparison page's ranking criteria, comma-separated, in order (``positive_slope``,
        ``friction``, ``fade``, ``temperature``, ``gap``; default
        ``positive_slope,friction,fade``).

    Returns
    -------
    list of dict
        What :func:`render` returned for each pair.

    Raises
    ------
    wetclutch.wcdata.InputError
        No pair in the store, or an unknown ranking criterion (before anything renders).
    """
    criteria(rank_by)
    db = Store(store)
    if pairs is None:
        pairs = sorted({(r.material, r.fluid) for r in db.records()
                        if r.kind in ("pin_on_disc", "rig_trace")})
    if not pairs:
        raise InputError("no material/fluid pair with pin-on-disc or rig data in the store",
                         file=str(store))
    done = []
    with shared_kernel(out) as kernel:
        for material, fluid in pairs:
            result = render(store, material, fluid, out, kernel=kernel)
            progress(f"report {material}/{fluid}: {result['html']} "
                     f"({result['seconds']:.1f} s)")
            done.append(result)
    index = write(out, done, rank_by)
    progress(f"index: {index}")
    return done
