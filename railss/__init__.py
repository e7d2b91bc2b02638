"""railss: vertical vibration of railway vehicles and passenger comfort.

After M. Dumitriu, "On the critical points of vertical vibration in a railway
vehicle".  The pipeline, one package per stage (see ``docs/architecture.rst``):

``io`` → ``vehicle`` → ``model`` → ``track`` → ``standards`` → ``covariance`` →
``active`` → ``ride`` → ``studies`` → ``design`` → ``timedomain`` → ``report`` →
``plots`` → ``cli``.

Each stage's entry point and its result class are exported here.  They are
imported on first use, so that ``import railss`` (and the CLI) stays light.
"""

import importlib

__version__ = "0.1.0"

# public name -> the module that defines it
_EXPORTS = {
    "Vehicle": "vehicle.params",
    "BeamCarbody": "vehicle.modaldata",
    "ModalCarbody": "vehicle.modaldata",
    "CarbodyMode": "vehicle.modaldata",
    "Equipment": "vehicle.equipment",
    "static_axle_loads": "vehicle.equipment",
    "parameter_value": "vehicle.equipment",
    "read_modal_file": "vehicle.modaldata",
    "write_modal_file": "vehicle.carbody",
    "RailssError": "errors",
    "InputError": "errors",
    "ParameterError": "errors",
    "ParameterFileError": "errors",
    "EquationsOfMotion": "model.eom",
    "physical_model": "model.eom",
    "symmetric_model": "model.pm",
    "antisymmetric_model": "model.pm",
    "vehicle_system": "model.statespace",
    "pm_systems": "model.statespace",
    "plant": "active.plant",
    "Actuator": "active.actuator",
    "ScheduledController": "active.schedule",
    "write_controller": "active.schedule",
    "read_controller": "active.schedule",
    "scheduled_lqg": "design.schedule",
    "design_plant": "design.pade",
    "ModalResult": "model.modal",
    "modal_analysis": "model.modal",
    "ComfortResult": "ride.comfort_index",
    "ProfileResult": "ride.profile_result",
    "comfort": "ride.comfort_index",
    "comfort_profile": "ride.comfort_profile",
    "SweepResult": "studies.sweep",
    "sweep": "studies.sweep",
    "acceleration_response": "ride.frequency",
    "SimulationResult": "timedomain.run",
    "simulate": "timedomain.run",
    "write_report": "report.build",
    "optimize": "design.optimize",
    "OptimizeResult": "design.optimize_result",
    "tune": "design.tune",
    "ControllerStructure": "active.structures",
    "BandPassSkyhook": "active.structures",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'railss' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
