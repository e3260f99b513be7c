"""wcdata: wet-clutch lab data: schemas, units, readers, the store and its catalog.

``wcdata`` knows data; it never fits (that is ``calibration``) and never simulates (``simulate``).
"""

from .errors import InputError, ValidationError
from .readers import read
from .schema import KINDS, valid_samples, validate
from .store import open_dataset
from .version import __version__

__all__ = ["KINDS", "InputError", "ValidationError", "__version__", "open_dataset", "read",
           "valid_samples", "validate"]
