"""The time domain.

The discretised cascade, the scatter of an estimate, the EN 12299 windows and indices of a
record, actuator records and the simulation.
"""
