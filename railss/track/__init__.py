"""The excitation.

Track spectra (eq. 23 and the standard ones), measured tracks, the axle delays and sampled
random tracks.
"""
