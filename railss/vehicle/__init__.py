"""The vehicle: its parameters, parameter files and carbody.

Table 1 parameters (:class:`~railss.vehicle.params.Vehicle`), parameter files, the
carbody's flexible description (beam or modal data) and its shapes at named points.
"""
