"""The equations of motion of a vehicle.

Unit matrices of a geometry, eqs. (7)-(22) by two routes, the first-order form, poles,
residues and modes.
"""
