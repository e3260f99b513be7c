"""The wetclutch command line (``wetclutch --help``); the library lives in wcdata, calibration
and simulate."""
