"""Algorithm versions of the workflows' products (the fits' are in
``wetclutch.calibration._lineage``): bump one when its results for the same inputs change, and
``wetclutch update`` redoes that kind of product only."""

SIMULATION_VERSION = 1   # the simulations a report shows (``report._products``)
REPORT_VERSION = 1       # the report notebook and the comparison page
