"""Active suspension: the plant, controllers and the closed loop.

Actuators and the control plant, skyhook and controller files, the closed loop, its direct
integral and its exact covariances.
"""
