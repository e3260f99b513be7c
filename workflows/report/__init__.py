"""Reports: one papermill notebook per material/fluid pair, built from registered sections.

:mod:`~workflows.report.registry` holds the sections (title, the data kinds they need, the
function that renders them), :mod:`~workflows.report.sections` the built-in ones, and
:mod:`~workflows.report.render` executes the notebook, and :mod:`~workflows.report.compare`
writes the index of all reports as the page that compares the pairs.
"""

from . import drag, engagement, pack, reference, sections  # noqa: F401  (the built-in sections register themselves)
from .registry import (
    Context,
    Section,
    compare_column,
    get,
    registered,
    section,
    show,
    title,
    write_sidecar,
)

__all__ = ["Context", "Section", "compare_column", "get", "registered", "section", "show",
           "title", "write_sidecar"]
