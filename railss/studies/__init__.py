"""Design studies.

The grid of cases, the rows, the sweep and its result, and the paper's figures.
"""
