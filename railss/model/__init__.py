"""The equations of motion of a vehicle, prepared once.

Unit matrices of a geometry, eqs. (7)-(22) by two routes, the first-order form, poles,
residues and modes; the prepared model that the public functions hand down
(:func:`railss.model.prepared.prepare`) and the one memo that keeps it (:mod:`railss.model.memo`).
"""
