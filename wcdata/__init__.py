"""Lab data: the canonical schemas, units, the readers of instrument exports, and the store.

``wetclutch.wcdata`` knows data; it never fits (:mod:`wetclutch.calibration`) and never simulates
(:mod:`wetclutch.simulate`). :func:`read` turns a lab file into a validated, self-describing
dataset; :class:`Store` keeps the raw file under its sha256, writes the canonical netCDF
atomically and catalogs it; :func:`export_table` writes a dataset as a spreadsheet's tables.
"""

import lazy_loader as lazy

__getattr__, __dir__, __all__ = lazy.attach(
    __name__,
    submodules=["readers"],
    submod_attrs={
        "_catalog": ["Record", "StoreError", "catalog_table"],
        "_config": ["Field", "apply_schema", "missing_error", "nearest", "unknown_keys",
            "value_of"],
        "_errors": ["InputError", "ValidationError"],
        "_export": ["export_table", "write_workbook"],
        "_schema": ["CONVENTIONS", "KINDS", "SCHEMA_VERSION", "valid_samples", "validate"],
        "_inbox": ["InboxFile", "scan_inbox"],
        "_lineage": ["data_digest"],
        "_maintenance": ["StoreCheck"],
        "_paths": ["regular_file"],
        "_store": ["IngestResult", "Store", "atomic_target", "check_name", "open_dataset",
            "write_netcdf_atomic", "write_text_atomic"],
        "_units": ["convert", "split_quantity"],
        "_version": ["__version__"],
        "readers": ["read"],
    },
)
