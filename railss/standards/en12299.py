"""EN 12299: the Wa·Wb weighting of vertical acceleration (eqs. 27-28 of the paper).

EN 12299 ``Wab = Wa · Wb``, as used by the paper; railss's default weighting.

``Wa`` (eq. 28) is the band limit, a 2nd-order high-pass at f1 and a
2nd-order low-pass at f2, both with quality factor Q1; ``Wb`` (eq. 27) an
acceleration-velocity transition (f3, f4, Q2) and an upward step (f5, Q3,
f6, Q4), scaled so that ``Wb(0) = K``: f1 = 0.4 Hz, f2 = 100 Hz,
Q1 = 0.71; f3 = f4 = 16 Hz, Q2 = 0.63, f5 = 2.5 Hz, Q3 = 0.8, f6 = 4 Hz,
Q4 = 0.8, K = 0.4.  The paper does not print Q3; 0.8 is the EN 12299 value.

Magnitude of the EN 12299 and ISO 2631-4 weightings:

========  ==========  ==========  =====================
f (Hz)    en12299     iso2631-4   iso2631-4 / en12299 - 1
========  ==========  ==========  =====================
1         0.3916      0.3853      -1.6 %
2         0.4368      0.4173      -4.5 %
4         0.8219      0.8891      +8.2 %
8         1.0560      1.0251      -2.9 %
16        0.9184      0.8103      -11.8 %
========  ==========  ==========  =====================

Between 4 and 16 Hz the ISO weighting is up to 8.5 % higher (near 4.3 Hz)
and up to 11.8 % lower (at 16 Hz) than EN 12299.  EN 12299 is the default
throughout railss.
"""

__all__ = [
    "EN12299_F1",
    "EN12299_F2",
    "EN12299_F3",
    "EN12299_F4",
    "EN12299_F5",
    "EN12299_F6",
    "EN12299_K",
    "EN12299_Q1",
    "EN12299_Q2",
    "EN12299_Q3",
    "EN12299_Q4",
    "NMV_CLASSES",
    "WAB",
    "comfort_class",
]

# EN 12299, Wa band limit (eq. 28 of the paper)
EN12299_F1 = 0.4  # Hz, high-pass corner
EN12299_F2 = 100.0  # Hz, low-pass corner
EN12299_Q1 = 0.71  # quality factor of both band-limiting sections

# EN 12299, Wb vertical weighting (eq. 27 of the paper)
EN12299_F3 = 16.0  # Hz, transition zero
EN12299_F4 = 16.0  # Hz, transition pole pair
EN12299_Q2 = 0.63
EN12299_F5 = 2.5  # Hz, step zero pair
EN12299_Q3 = 0.8  # not printed in the paper; EN 12299 value
EN12299_F6 = 4.0  # Hz, step pole pair
EN12299_Q4 = 0.8
EN12299_K = 0.4  # gain, Wb(0) = K

WAB = (
    EN12299_F1, EN12299_F2, EN12299_Q1,
    EN12299_F3, EN12299_F4, EN12299_Q2,
    EN12299_F5, EN12299_Q3, EN12299_F6, EN12299_Q4,
    EN12299_K,
)  # fmt: skip
"""The constants in the order of eqs. (27)-(28): f1, f2, Q1, f3, f4, Q2, f5, Q3, f6, Q4, K."""


NMV_CLASSES = (
    (1.0, "very comfortable"),
    (2.0, "comfortable"),
    (4.0, "medium"),
    (5.0, "uncomfortable"),
    (float("inf"), "very uncomfortable"),
)
"""The comfort scale of N_MV (EN 12299, UIC 513): each class up to (not including) its bound."""


def comfort_class(n_mv: float) -> str:
    """The comfort class of an N_MV value on the EN 12299 / UIC 513 scale.

    Below 1 very comfortable, 1 to 2 comfortable, 2 to 4 medium, 4 to 5
    uncomfortable, 5 and above very uncomfortable (a bound belongs to the
    class above it).

    Parameters
    ----------
    n_mv : float
        The comfort index N_MV (eq. 29), >= 0.

    Returns
    -------
    str
        The class's name; ``"undefined"`` for NaN.
    """
    value = float(n_mv)
    for bound, name in NMV_CLASSES:
        if value < bound:
            return name
    return "undefined"  # NaN compares False with every bound
