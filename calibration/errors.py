"""The error of a fit that cannot be trusted (too few points, not identifiable, no covariance)."""

from wcdata.errors import InputError


class CalibrationError(InputError):
    """The data cannot support the fit asked for; the command line exits with code 2."""
