"""The layout stays a pipeline: each module imports only earlier stages, at its top.

The stage order is the one of docs/architecture.rst.  Imports inside functions
(a ``.plot()`` method importing its plot module, the CLI importing a command's
module on demand) are deferred on purpose and are not counted.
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
    ("errors", "realvalue", "engine", "io.inputfile", "io.output", "io.figure"),
    ("vehicle.beam", "vehicle.modaldata"),
    ("vehicle.params", "vehicle.argument", "vehicle.paramfile"),
    ("vehicle.carbody",),
    ("model.memo", "model.assembly", "model.eom", "model.pm"),
    ("model.statespace", "model.poles", "model.modal", "model.prepared"),
    (
        "track.spectra",
        "track.standard",
        "track.measured",
        "track.estimate",
        "track.excitation",
        "track.sampled",
    ),
    ("standards.en12299", "standards.iso2631", "standards.sperling"),
    ("standards.weighting", "standards.indices"),
    ("covariance.tables", "covariance.lyapunov", "covariance.spectral"),
    ("covariance.batched", "covariance.stacked", "covariance.integral"),
    ("covariance.profile", "covariance.band"),
    ("active.plant", "active.controllers"),
    ("active.closedloop", "active.loopint", "active.loopcov", "active.loopbatch"),
    ("ride.comfort_result", "ride.profile_result", "ride.comfort_index", "ride.comfort_profile"),
    ("ride.measured_comfort",),
    ("ride.frequency", "ride.spectrum", "ride.bands"),
    (
        "studies.cases",
        "studies.rows",
        "studies.result",
        "studies.chunks",
        "studies.sweep",
        "studies.figures",
    ),
    ("design.pade", "design.lqg"),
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


def _top_imports(module: str) -> set[str]:
    """railss modules imported at module level (not inside functions or classes)."""
    path = ROOT.joinpath(*module.split(".")[1:]).with_suffix(".py")
    tree = ast.parse(path.read_text())
    package = module.rsplit(".", 1)[0]
    found = set()
    for node in tree.body:
        if isinstance(node, ast.If):  # `if TYPE_CHECKING:` blocks are not run
            continue
        for sub in ast.walk(node):
            if isinstance(sub, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
                break
            if isinstance(sub, ast.ImportFrom):
                base = sub.module or ""
                if sub.level:
                    parts = package.split(".")[: len(package.split(".")) - sub.level + 1]
                    base = ".".join([*parts, base]) if base else ".".join(parts)
                if base.startswith("railss"):
                    for alias in sub.names:
                        candidate = f"{base}.{alias.name}"
                        found.add(candidate if candidate in MODULES else base)
            elif isinstance(sub, ast.Import):
                found.update(a.name for a in sub.names if a.name.startswith("railss."))
    found.discard("railss")
    return {m for m in found if m in MODULES}


@pytest.mark.parametrize("module", MODULES)
def test_imports_only_earlier_stages(module):
    mine = _rank(module)
    later = sorted(m for m in _top_imports(module) if _rank(m) > mine)
    assert not later, f"{module} (stage {mine}) imports later stages at its top: {later}"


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
