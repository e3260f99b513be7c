"""A control-oriented reduced model of the axisymmetric and sector models: :func:`build` (balanced
truncation), :func:`check` against the full model on held-out duties, :func:`invert` (the axial
force for a target torque), :func:`export` (an FMI 2.0 co-simulation FMU of the same C code).
"""

import lazy_loader as lazy

__getattr__, __dir__, __all__ = lazy.attach(
    __name__,
    submod_attrs={
        "_check": ["check", "full_model", "held_out", "invert"],
        "_compiled": ["CModel"],
        "_fmu": ["export"],
        "_reduction": ["Envelope", "build", "dropped_effects", "problems"],
        "_step": ["run"],
        "_workflow": ["build_checked"],
    },
)
