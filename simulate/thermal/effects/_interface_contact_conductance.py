"""``interface_contact_conductance``: a contact conductance h_c between the separator's and the
lining's surfaces, so that the two sides of the interface have temperatures of their own (ours:
the thesis, Marklund 2008, has one interface temperature, Eq. A.4's source split by continuity).

The heat is generated midway through the contact's resistance 1 / h_c and split by the
resistances each side presents at that plane; the friction sees the temperature there, the
thermocouple the separator's own surface (the thermal models' docstrings, "Two interface
temperatures"). As h_c grows the results tend to those without the effect as O(1 / h_c).

Bounds: thermal contact resistances of metal interfaces are 0.1e-4 to 25e-4 m2 K W-1 in vacuum
and 0.07e-4 to 2.75e-4 m2 K W-1 with a fluid in the gaps (oils and greases 0.07e-4 to 0.5e-4)
at 0.1-10 MPa (Incropera et al., Fundamentals of Heat and Mass Transfer, 6th ed., Tables 3.1 and
3.2; Madhusudana, Thermal Contact Conductance, 1996): h_c from 400 to 1.4e5 W m-2 K-1. The lower
bound 1e3 is a dry contact at low pressure (an oil-soaked lining pressed at MPa conducts
better); the default 2e4 an oil-filled metal contact (R = 0.5e-4 m2 K W-1, silicone oil, Table
3.2); the upper bound 1e7, 70 times the best tabulated contact, a resistance of 4 um of steel,
where the contact no longer shows (the results are within O(1 / h_c) of those without it).
"""

from __future__ import annotations

from wetclutch.simulate.thermal.effects._base import Effect, Param


def interface_contact(params: dict, ctx) -> float:
    """The ``interface_contact`` hook: the contact conductance h_c between the two surfaces.

    Parameters
    ----------
    params : dict
        The effect's parameter values: ``h_c`` [W m-2 K-1].
    ctx : wetclutch.simulate.thermal.Context
        The simulation.

    Returns
    -------
    float
        The contact conductance over the nominal contact area [W m-2 K-1].
    """
    return params["h_c"]


EFFECT = Effect(
    "interface_contact_conductance",
    "a contact conductance h_c between the separator's and the lining's surfaces: two interface "
    "temperatures, the heat generated midway through 1 / h_c (ours)",
    (Param("h_c", 2e4, "W m-2 K-1", 1e3, 1e7,
           "contact conductance between the surfaces (nominal area)"),),
    "one interface temperature (the surfaces touch)",
    hooks={"interface_contact": interface_contact})
