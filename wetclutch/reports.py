"""Rendering the report notebook (papermill) to executed .ipynb + self-contained HTML, and the
index of all reports.

The template is ``notebooks/calibration_report.ipynb``; it runs in the ``python3`` kernel that
``ipykernel`` installs into the environment (named explicitly: papermill raises NoSuchKernel
otherwise). Figures are embedded in the HTML as PNG data.
"""

from __future__ import annotations

import html
import json
import time
from pathlib import Path

from wcdata.errors import InputError
from wcdata.store import Store

TEMPLATE = Path(__file__).resolve().parents[1] / "notebooks" / "calibration_report.ipynb"
KERNEL = "python3"


class ReportError(RuntimeError):
    """A report cell failed: the command exits 1 naming the pair, the cell and the error."""


def render(store: str | Path, material: str, fluid: str, out: str | Path,
           template: Path | None = None) -> dict:
    """Execute and render the report of one pair; returns its paths, time and sidecar."""
    import nbformat
    import papermill
    from nbconvert import HTMLExporter

    template = template or TEMPLATE
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    if not template.is_file():
        raise InputError("report template not found (run from a clone installed with "
                         "'pip install -e .')", file=str(template))
    stem = f"report_{material}_{fluid}"
    executed = out / f"{stem}.ipynb"
    start = time.monotonic()
    try:
        papermill.execute_notebook(
            str(template), str(executed), kernel_name=KERNEL, progress_bar=False,
            parameters={"store": str(Path(store).resolve()), "material": material,
                        "fluid": fluid, "out": str(out)}, cwd=str(out),
            extra_arguments=["--IPKernelApp.log_level=ERROR"])  # no transport chatter
    except papermill.PapermillExecutionError as err:
        raise ReportError(f"report {material}/{fluid} failed in cell {err.exec_count}: "
                          f"{err.ename}: {err.evalue} (executed notebook kept: {executed})"
                          ) from None
    exporter = HTMLExporter()
    exporter.exclude_input = True
    exporter.exclude_input_prompt = True
    exporter.exclude_output_prompt = True
    body, _ = exporter.from_notebook_node(nbformat.read(executed, as_version=4))
    page = out / f"{stem}.html"
    page.write_text(body, encoding="utf-8")
    sidecar = json.loads((out / f"{stem}.json").read_text())
    return {"material": material, "fluid": fluid, "html": page, "ipynb": executed,
            "sidecar": sidecar, "seconds": time.monotonic() - start}


def verdict(sidecar: dict) -> str:
    """One line on a pair for the index."""
    parts = []
    if "shudder" in sidecar:
        parts.append(f"anti-shudder: {sidecar['shudder']}")
    if "load_exponent_n" in sidecar:
        parts.append(f"load exponent n = {sidecar['load_exponent_n']:.3f}")
    if "simulation_gap" in sidecar:
        parts.append(f"rig-trace gap {sidecar['simulation_gap']:.3f}")
    if "gap" in sidecar:
        g = sidecar["gap"]
        parts.append(f"the {g.get('preset', '')} model misses ".replace("  ", " ")
                     + (", ".join(g["added"]) or "nothing")
                     + ("; unexplained" if g["unexplained"] else ""))
    return "; ".join(parts) or "no fitted friction yet"


def render_all(store: str | Path, out: str | Path, pairs: list[tuple[str, str]] | None = None,
               progress=print) -> list[dict]:
    """One report per material/fluid pair in the store (with pin-on-disc or rig data), and
    ``index.html`` with a verdict each."""
    db = Store(store)
    if pairs is None:
        pairs = sorted({(r.material, r.fluid) for r in db.records()
                        if r.kind in ("pin_on_disc", "rig_trace")})
    if not pairs:
        raise InputError("no material/fluid pair with pin-on-disc or rig data in the store",
                         file=str(store))
    done = []
    for material, fluid in pairs:
        result = render(store, material, fluid, out)
        progress(f"report {material}/{fluid}: {result['html']} ({result['seconds']:.1f} s)")
        done.append(result)
    rows = "\n".join(
        f"<tr><td><a href='{html.escape(r['html'].name)}'>{html.escape(r['material'])}</a></td>"
        f"<td>{html.escape(r['fluid'])}</td><td>{html.escape(verdict(r['sidecar']))}</td></tr>"
        for r in done)
    index = Path(out) / "index.html"
    index.write_text("<!doctype html><html><head><meta charset='utf-8'><title>wetclutch "
                     "reports</title><style>body{font-family:sans-serif;margin:2em}td,th"
                     "{padding:.3em .8em;border-bottom:1px solid #ccc}</style></head><body>"
                     "<h1>wetclutch reports</h1><table><tr><th>material</th><th>fluid</th>"
                     f"<th>verdict</th></tr>{rows}</table></body></html>", encoding="utf-8")
    progress(f"index: {index}")
    return done
