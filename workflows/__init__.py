"""What combines lab data, fits and models: the gap workflow (:mod:`~wetclutch.workflows.gap`),
screening (:func:`run_screen`, locally or on Dask), the reports (:mod:`~wetclutch.workflows.report`)
and the demo (:func:`run_demo`).
"""

import lazy_loader as lazy

__getattr__, __dir__, __all__ = lazy.attach(
    __name__,
    submodules=["gap", "report"],
    submod_attrs={
        "_demo": ["DATASETS", "calibrate_shipped", "ingest_shipped", "load_manifest", "run_demo"],
        "_progress": ["progress", "ticker"],
        "_screen": ["Screen", "ranking", "ranking_table"],
        "_screen_run": ["run_screen"],
        "_screen_config": ["load_screen"],
        "_update": ["update"],
    },
)
