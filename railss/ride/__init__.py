"""Ride comfort of a vehicle.

N_MV and the other indices at points and along the carbody, on measured tracks; frequency
responses, the weighted spectrum and its bands.
"""
