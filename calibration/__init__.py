"""calibration: lmfit models that turn canonical lab datasets into fitted datasets."""
