"""Fits (lmfit) that turn canonical lab datasets into fitted datasets with uncertainties,
residuals and their valid range: Eq. 7.1, the Eq. A.13 matrix, permeability (Eqs. C.3, C.6),
roughness, modulus, the A.12 cooling flow, flow factors and the drag factors.
:func:`calibrate` runs one of them on a store, as ``wetclutch calibrate`` does.
"""

import lazy_loader as lazy

__getattr__, __dir__, __all__ = lazy.attach(
    __name__,
    submod_attrs={
        "_drag": ["curve_drag", "curve_torque", "fit_drag"],
        "_errors": ["CalibrationError"],
        "_friction": ["Samples", "SurfaceFit", "fit_load_exponent", "fit_surface",
            "flooded_samples", "surface_dataset"],
        "_lineage": ["FIT_INPUTS", "fit_key"],
        "_matrix": ["published_matrix"],
        "_modulus": ["lining_displacement"],
        "_permeability": ["permeability_dataset"],
        "_plots": ["draw_slope_map", "plot_friction_surface"],
        "_roughness": ["level_plane"],
        "_run": ["Calibrated", "calibrate", "calibrate_cooling_flow", "calibrate_drag",
            "calibrate_flow_factors", "calibrate_friction", "calibrate_matrix",
            "calibrate_modulus", "calibrate_permeability", "calibrate_roughness", "flooded_sweeps",
            "friction_fits", "pressure_levels"],
        "_shudder": ["slope_map"],
        "_starved": ["starved_summary"],
    },
)
