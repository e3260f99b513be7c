"""wcdata: wet-clutch lab data: schemas, units, readers, the store and its catalog.

``wcdata`` knows data; it never fits (that is ``calibration``) and never simulates (``simulate``).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("wetclutch")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"

from .errors import InputError, ValidationError  # noqa: E402
from .readers import read  # noqa: E402
from .schema import KINDS, validate  # noqa: E402

__all__ = ["KINDS", "InputError", "ValidationError", "__version__", "read", "validate"]
