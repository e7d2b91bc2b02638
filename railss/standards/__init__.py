"""The comfort standards.

One module per standard's weighting constants, the weighting filters and the registry of
comfort indices.
"""
