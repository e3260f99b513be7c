"""Reports: one papermill notebook per material/fluid pair, built from registered sections.

:func:`section` registers a section (its title, the data kinds it needs, the function that
renders it) and :func:`compare_column` a column of the page that compares the pairs; the
built-in sections register on import. :func:`render` executes and renders the report of one
pair, :func:`render_all` every pair's and ``index.html``, the page that compares them, and
:func:`to_pdf` prints a page with headless Chromium.
"""

import lazy_loader as lazy

# importing the built-in sections registers them: every use finds them
from wetclutch.workflows.report import _drag, _engagement, _pack, _reference, _sections  # noqa: F401, I001

__getattr__, __dir__, __all__ = lazy.attach(
    __name__,
    submod_attrs={
        "_escape": ["md_code", "md_text"],
        "_pdf": ["chromium", "to_pdf"],
        "_registry": ["Context", "Section", "appendix", "compare_column", "get", "registered",
            "section", "show", "title", "write_sidecar", "write_tables"],
        "_render": ["ReportError", "render", "render_all"],
    },
)
