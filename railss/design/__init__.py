"""Design: the Padé design plant, LQG controllers and the optimiser of vehicle parameters.

``railss.design.lqg_design`` and the other design entry points are resolved on first use.
"""

import importlib

_EXPORTS = {
    "lqg_design": "lqg",
    "design_plant": "pade",
    "optimize": "optimize",
    "tune": "tune",
    "scheduled_lqg": "schedule",
    "skyhook_for_force": "schedule",
    "ScheduledController": ".active.schedule",  # railss.active.schedule (an earlier stage)
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'railss.design' has no attribute {name!r}")
    return getattr(importlib.import_module(f".{module}", __name__), name)
