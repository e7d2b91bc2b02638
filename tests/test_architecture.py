"""The layout stays a pipeline: each module imports only earlier stages, at its top or not.

The stage order is the one of docs/architecture.rst.  An import inside a
function may reach a later stage only to draw (a ``.plot()`` method or a
paper figure importing its plot module) or in the CLI (a command's module on
demand); any other deferred import of a later stage is a call going back up
the pipeline.  The vehicle is checked only by the public layer (:data:`PUBLIC`).
"""

import ast
import importlib
import pkgutil
from pathlib import Path

import pytest

import railss

# stage of each module, in pipeline order (docs/architecture.rst); a package's
# modules are listed in the order they may import each other
STAGES = [
    ("errors", "realvalue", "progress", "forkpool", "engine"),
    ("io.inputfile", "io.held", "io.output", "io.figure"),
    ("vehicle.beam", "vehicle.modalcheck", "vehicle.modaldata", "vehicle.equipment"),
    ("vehicle.params", "vehicle.argument", "vehicle.paramfile"),
    ("vehicle.carbody",),
    (
        "model.memo",
        "model.assembly",
        "model.sensitivity",
        "model.eom",
        "model.pm",
        "model.mounts",
        "model.tangents",
    ),
    ("model.statespace", "model.poles", "model.modal", "model.prepared"),
    (
        "track.spectra",
        "track.standard",
        "track.measured",
        "track.fitcheck",
        "track.estimate",
        "track.excitation",
        "track.sampled",
    ),
    ("standards.en12299", "standards.iso2631", "standards.sperling"),
    ("standards.weighting", "standards.indices"),
    ("covariance.tables", "covariance.kernel", "covariance.lyapunov", "covariance.spectral"),
    (
        "covariance.heap",
        "covariance.profile",
        "covariance.batched",
        "covariance.stacked",
        "covariance.integral",
    ),
    (
        "covariance.band",
        "covariance.gradient",
        "covariance.gradient_batch",
        "covariance.suspension",
    ),
    ("active.actuator", "active.plant", "active.controllers", "active.structures"),
    ("active.kfreq",),
    (
        "active.closedloop",
        "active.loopint",
        "active.loopcov",
        "active.loopbatch",
        "active.looppoints",
        "active.loopgrad",
        "active.actuator_columns",
    ),
    ("active.schedule",),
    (
        "ride.suspension_result",
        "ride.comfort_row",
        "ride.comfort_table",
        "ride.comfort_result",
        "ride.profile_result",
        "ride.comfort_gradient",
        "ride.comfort_index",
        "ride.comfort_profile",
    ),
    ("ride.measured_comfort",),
    ("ride.frequency", "ride.spectrum", "ride.bands"),
    (
        "studies.cases",
        "studies.rows",
        "studies.result",
        "studies.chunks",
        "studies.robust",
        "studies.sweep",
        "studies.figures",
    ),
    (
        "design.pade",
        "design.target",
        "design.lqg",
        "design.schedule",
        "design.epigraph",
        "design.terms",
    ),
    ("design.optimize_result", "design.tune", "design.optimize"),
    ("timedomain.cascade", "timedomain.scatter", "timedomain.records"),
    ("timedomain.actuator_records", "timedomain.result", "timedomain.run"),
    ("report.build", "report.html"),
]
RANK = {name: i for i, names in enumerate(STAGES) for name in names}
PLOTS, CLI = len(STAGES), len(STAGES) + 1

ROOT = Path(railss.__file__).parent
MODULES = sorted(
    info.name for info in pkgutil.walk_packages(railss.__path__, "railss.") if not info.ispkg
)


def _rank(module: str) -> int:
    short = module.removeprefix("railss.")
    if short.startswith("plots."):
        return PLOTS
    if short.startswith("cli."):
        return CLI
    if short not in RANK:
        raise AssertionError(f"{module} has no stage: add it to STAGES and docs/architecture.rst")
    return RANK[short]


def _tree(module: str) -> ast.Module:
    return ast.parse(ROOT.joinpath(*module.split(".")[1:]).with_suffix(".py").read_text())


def _targets(module: str, node: ast.Import | ast.ImportFrom) -> set[str]:
    """The railss modules an import statement of ``module`` loads."""
    found = set()
    if isinstance(node, ast.ImportFrom):
        package = module.rsplit(".", 1)[0]
        base = node.module or ""
        if node.level:
            parts = package.split(".")[: len(package.split(".")) - node.level + 1]
            base = ".".join([*parts, base]) if base else ".".join(parts)
        if base.startswith("railss"):
            for alias in node.names:
                candidate = f"{base}.{alias.name}"
                found.add(candidate if candidate in MODULES else base)
    else:
        found.update(a.name for a in node.names if a.name.startswith("railss."))
    found.discard("railss")
    return {m for m in found if m in MODULES}


def _top_imports(module: str) -> set[str]:
    """railss modules imported at module level (not inside functions or classes)."""
    found = set()
    for node in _tree(module).body:
        if isinstance(node, ast.If):  # `if TYPE_CHECKING:` blocks are not run
            continue
        for sub in ast.walk(node):
            if isinstance(sub, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
                break
            if isinstance(sub, ast.Import | ast.ImportFrom):
                found |= _targets(module, sub)
    return found


def _in_functions(module: str, kind: type) -> list[tuple[str, ast.AST]]:
    """``(enclosing function, node)`` of each node of ``kind`` inside a function or method."""
    out = []

    def visit(node, where):
        for child in ast.iter_child_nodes(node):
            inner = where
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                inner = child.name if where is None else where
            elif isinstance(child, ast.ClassDef) and where is None:
                inner = None
            if isinstance(child, kind) and where is not None:
                out.append((where, child))
            visit(child, inner)

    visit(_tree(module), None)
    return out


def _draws(function: str) -> bool:
    """A function whose job is to draw: ``plot``, ``plot_*``, a paper figure, the report's."""
    return function == "plot" or function.startswith(("plot_", "figure")) or function == "_render"


@pytest.mark.parametrize("module", MODULES)
def test_imports_only_earlier_stages(module):
    mine = _rank(module)
    later = sorted(m for m in _top_imports(module) if _rank(m) > mine)
    assert not later, f"{module} (stage {mine}) imports later stages at its top: {later}"


@pytest.mark.parametrize("module", MODULES)
def test_deferred_imports_only_earlier_stages(module):
    # the outer function names the exemption: a method's own name for a class's methods
    mine = _rank(module)
    if mine == CLI:  # the command line imports its commands' modules on demand
        return
    later = sorted(
        f"{where}: {target}"
        for where, node in _in_functions(module, ast.Import | ast.ImportFrom)
        for target in _targets(module, node)
        if _rank(target) > mine and not _draws(where)
    )
    assert not later, f"{module} (stage {mine}) imports later stages inside functions: {later}"


def test_no_import_loop():
    graph = {m: _top_imports(m) for m in MODULES}
    state: dict[str, int] = {}

    def visit(m, trail):
        state[m] = 1
        for n in graph[m]:
            if state.get(n) == 1:
                raise AssertionError("import loop: " + " -> ".join([*trail, m, n]))
            if n not in state:
                visit(n, [*trail, m])
        state[m] = 2

    for m in MODULES:
        if m not in state:
            visit(m, [])


@pytest.mark.parametrize("module", MODULES)
def test_module_is_importable_by_name_and_says_its_job(module):
    mod = importlib.import_module(module)
    assert mod.__name__ == module  # not a function hiding the module
    first = (mod.__doc__ or "").strip().splitlines()
    assert first, f"{module} has no docstring"
    assert first[0].strip(), f"{module} has no one-line summary"


@pytest.mark.parametrize("module", MODULES)
def test_module_length(module):
    path = ROOT.joinpath(*module.split(".")[1:]).with_suffix(".py")
    lines = len(path.read_text().splitlines())
    assert lines <= 500, f"{module} has {lines} lines: split it along its seams"


def test_top_level_exports_resolve():
    for name in railss.__all__:
        obj = getattr(railss, name)
        assert obj is not None
    assert isinstance(importlib.import_module("railss.ride.comfort_index"), type(railss))


# The public layer: the functions exported by railss/__init__.py, and the documented
# entry points of each package (docs/architecture.rst), which take a Vehicle (or None
# for Table 1) from the user; the CLI.  Everything below takes what they hand down
# (a checked Vehicle, or its railss.model.prepared.PreparedModel).
PACKAGE_ENTRY_POINTS = {
    "model.statespace": {"vehicle_system", "pm_systems"},
    "model.modal": {"modal_analysis"},
    "model.mounts": {"equipment_derivatives"},
    "track.measured": {"parse_track"},
    "covariance.spectral": {"spectral_model"},
    "covariance.band": {"band_covariance"},
    "active.plant": {"actuated_model", "actuated_pm_models", "plant_matrices"},
    "active.controllers": {"modal_skyhook", "check_signals"},
    "active.closedloop": {"closed_loop"},
    "active.structures": {"modal_skyhook_structure", "centre_skyhook_structure"},
    "ride.comfort_index": {"comfort", "carbody_covariance"},
    "ride.comfort_profile": {"comfort_profile", "profile_max", "profile_from_covariance"},
    "ride.measured_comfort": {"measured_comfort"},
    "ride.frequency": {
        "acceleration_response",
        "axle_response",
        "excitation_response",
        "track_inputs",
        "wheelbase_factors",
    },
    "ride.spectrum": {"weighted_psd", "comfort_spectrum"},
    "ride.bands": {"band_breakdown"},
    "studies.chunks": {"Study.__post_init__"},  # the sweep's argument, checked when made
    "studies.robust": {"robust_sweep"},  # sweep(controller=K) hands its vehicle on unchecked
    "design.pade": {"pade_system", "pade_n_mv", "design_plant_matrices"},
    "design.lqg": {"lqg_design", "design_comfort"},
    "design.schedule": {"skyhook_for_force"},
    "timedomain.run": {"simulate"},
    "report.build": {"compute_report"},
}
VALIDATION = ("as_vehicle",)  # railss.vehicle.argument: the check of a Vehicle argument


def _public_layer() -> dict[str, set[str]]:
    layer = {k: set(v) for k, v in PACKAGE_ENTRY_POINTS.items()}
    for name, where in railss._EXPORTS.items():
        if callable(getattr(railss, name)) and not isinstance(getattr(railss, name), type):
            layer.setdefault(where, set()).add(name)
    return layer


def _calls(module: str, names: tuple[str, ...]) -> list[tuple[str, int]]:
    """``(qualified enclosing function, line)`` of each call of one of ``names`` in ``module``."""
    out = []

    def visit(node, stack):
        for child in ast.iter_child_nodes(node):
            inner = stack
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                inner = [*stack, child.name]
            if isinstance(child, ast.Call):
                f = child.func
                called = f.id if isinstance(f, ast.Name) else getattr(f, "attr", None)
                if called in names:
                    out.append((".".join(stack) or "<module>", child.lineno))
            visit(child, inner)

    visit(_tree(module), [])
    return out


def test_vehicle_is_checked_only_by_the_public_layer():
    layer = _public_layer()
    where = {f"{m}:{fn}" for m in MODULES if _rank(m) != CLI for fn, _ in _calls(m, VALIDATION)}
    allowed = {f"railss.{m}:{fn}" for m, fns in layer.items() for fn in fns}
    below = sorted(where - allowed)
    assert not below, f"the vehicle is checked below the public layer: {below}"
    # the list names real functions, each of which checks its vehicle
    for m, fns in PACKAGE_ENTRY_POINTS.items():
        mod = importlib.import_module(f"railss.{m}")
        for fn in fns:
            owner = mod
            for part in fn.split("."):
                owner = getattr(owner, part)
            assert callable(owner), (m, fn)
    assert len(where) >= 20  # the walk finds the checks: about 30 public functions
