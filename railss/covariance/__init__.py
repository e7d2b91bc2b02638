"""Exact covariance of the weighted carbody accelerations (eq. 29).

Residue, Lyapunov and integral forms, one vehicle at many speeds (batched) and many
vehicles at once (stacked), and the profile along the carbody.
"""
