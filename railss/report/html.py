"""The HTML page of the railss report: one function per section, from computed data.

Every number comes from a :class:`railss.report.build.ReportData`; nothing is
computed here.  Each numeric table cell carries the full-precision value in a
``data-value`` attribute.
"""

from __future__ import annotations

import html
import math
from collections.abc import Iterable, Sequence

from ..model.eom import POINT_NAMES
from ..ride.comfort_index import model_error
from ..standards.en12299 import comfort_class
from ..standards.indices import INDICES
from ..vehicle.params import PARAMETER_NAMES, Vehicle, parameter_doc

__all__ = ["GENERATOR", "report_html"]

GENERATOR = "railss report"
"""Content of the generator meta tag; marks a directory as a railss report."""


def _esc(text: object) -> str:
    return html.escape(str(text), quote=True)


def _num(value: float, fmt: str) -> str:
    """A numeric cell: the formatted text, the full value in data-value."""
    if value is None or (isinstance(value, float) and math.isinf(value)):
        return '<td class="num" data-value="inf">∞</td>'
    return f'<td class="num" data-value="{float(value)!r}">{format(value, fmt)}</td>'


def _txt(value: object) -> str:
    return f"<td>{_esc(value)}</td>"


def _table(table_id: str, head: Sequence[str], rows: Iterable[Sequence[str]], caption: str) -> str:
    out = [f'<table id="{_esc(table_id)}">', f"<caption>{_esc(caption)}</caption>", "<thead><tr>"]
    out += [f"<th>{_esc(h)}</th>" for h in head]
    out.append("</tr></thead><tbody>")
    out += ["<tr>" + "".join(r) + "</tr>" for r in rows]
    out.append("</tbody></table>")
    return "\n".join(out)


def _figure(src: str, caption: str) -> str:
    return (
        f'<figure><img src="{_esc(src)}" alt="{_esc(caption)}">'
        f"<figcaption>{_esc(caption)}</figcaption></figure>"
    )


_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto;
       max-width: 78em; padding: 0 1.5em; color: #222; line-height: 1.45; }
h1 { font-size: 1.7em; margin-bottom: 0.2em; }
h2 { border-bottom: 1px solid #ccc; padding-bottom: 0.2em; margin-top: 2em; }
h3 { margin-top: 1.4em; }
nav a { margin-right: 1em; }
table { border-collapse: collapse; margin: 0.8em 0 1.4em; font-size: 0.92em; }
caption { text-align: left; font-weight: 600; padding-bottom: 0.3em; }
th, td { border-bottom: 1px solid #ddd; padding: 0.25em 0.8em; text-align: left; }
th { background: #f3f3f3; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.changed { background: #fff6dd; font-weight: 600; }
figure { margin: 1em 0 2em; }
figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { color: #555; font-size: 0.9em; }
p.note { color: #555; font-size: 0.92em; }
.grid { display: flex; flex-wrap: wrap; gap: 2em; align-items: flex-start; }
"""


def _changed(v: Vehicle) -> list[str]:
    """Parameters that differ from Table 1."""
    base = Vehicle()
    return [n for n in PARAMETER_NAMES if getattr(v, n) != getattr(base, n)]


def _head(data, version: str) -> list[str]:
    v = data.vehicle
    changed = _changed(v)
    title = (
        "Table 1 vehicle"
        if not changed
        else "vehicle: " + ", ".join(f"{n} = {getattr(v, n):g}" for n in changed)
    )
    if v.equipment:
        title += f", with {len(v.equipment)} equipment item" + ("s" * (len(v.equipment) > 1))
    speeds = ", ".join(f"{s:g}" for s in data.speeds_kmh)
    return [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f'<meta name="generator" content="{GENERATOR} {_esc(version)}">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>railss report: {_esc(title)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>railss report</h1><p>{_esc(title)}. Speeds {speeds} km/h; track "
        f"{_esc(data.track)}"
        + (f", A = {data.track_A:.4g} rad·m" if data.track_A > 0 else "")
        + f"; weighting {data.standard.upper()}; "
        + (
            ""
            if data.controller is None
            else f"controller {_esc(data.controller)} in the loop of the summary, comfort, "
            "critical points and indices (modes, responses and bands: passive); "
        )
        + f"N_MV is the Gaussian comfort index of eq. (29).  railss {_esc(version)}.</p>",
        '<nav><a href="#summary">Summary</a>'
        '<a href="#parameters">Parameters</a><a href="#modes">Modes</a>'
        '<a href="#bode">Frequency responses</a><a href="#comfort">Comfort</a>'
        '<a href="#critical">Critical points</a><a href="#indices">Comfort indices</a>'
        '<a href="#bands">Band breakdown</a></nav>',
    ]


def _summary(data) -> list[str]:
    """Per speed and model: N_MV at the points, the maximum along x, the critical point, class."""
    crit = {(r.model, r.speed_kmh): r for r in data.table.critical()}
    rows = []
    for s in data.speeds_kmh:
        for m in data.models:
            at = {r.point: r.N_MV for r in data.table.select(model=m) if r.speed_kmh == s}
            c, prof = crit[(m, s)], data.profiles[(m, s)]
            rows.append(
                [_num(s, "g"), _txt(m), *(_num(at[p], ".3f") for p in POINT_NAMES),
                 _num(prof.N_max, ".3f"), _num(prof.x_max, ".2f"), _txt(c.point),
                 _txt(comfort_class(c.N_MV))]
            )  # fmt: skip
    loop = "" if data.controller is None else f" In closed loop: {_esc(data.controller)}."
    return [
        '<h2 id="summary">Summary</h2>',
        _table("summary",
               ["speed [km/h]", "model", *(f"N_MV {p}" for p in POINT_NAMES),
                "max N_MV along the carbody", "at x [m]", "critical point", "comfort class"],
               rows,
               "N_MV (eq. 29) at the reference points, its maximum along the carbody and the "
               "comfort class of the critical point"),
        '<p class="note">Comfort classes on the N_MV scale (EN 12299, UIC 513): below 1 very '
        "comfortable, 1-2 comfortable, 2-4 medium, 4-5 uncomfortable, 5 and above very "
        f"uncomfortable.  x is measured from the front end; bogie 1 leads.{loop}</p>",
    ]  # fmt: skip


def _parameters(data) -> list[str]:
    v = data.vehicle
    changed = _changed(v)
    rows = []
    for n in PARAMETER_NAMES:
        cls = ' class="changed"' if n in changed else ""
        name = f"<td{cls}>{_esc(n)}</td>"
        rows.append([name, _num(getattr(v, n), ".6g"), _txt(parameter_doc(n))])
    return [
        '<h2 id="parameters">Vehicle parameters</h2>',
        _table("parameters", ["name", "value (SI)", "meaning; Table 1"], rows,
               "Primary parameters (per spring element; changed values highlighted)"),
        *_equipment(v),
        _table("derived", ["name", "value (SI)"],
               [[_txt(k), _num(val, ".6g")] for k, val in v.derived().items()],
               "Derived quantities (rho_c, eq. 32 damping ratios, eq. 5 modal values)"),
    ]  # fmt: skip


def _equipment(v: Vehicle) -> list[str]:
    if not v.equipment:
        return []
    rows = [
        [_num(i, "d"), _num(e.mass, ".6g"), _num(e.frequency_hz, ".6g"), _num(e.zeta, ".4g"),
         _num(e.x, ".6g"), _num(e.stiffness, ".6g"), _num(e.damping, ".6g")]
        for i, e in enumerate(v.equipment, 1)
    ]  # fmt: skip
    head = ["item", "mass [kg]", "f [Hz]", "zeta", "x [m]", "k_e [N/m]", "c_e [N s/m]"]
    return [_table("equipment", head, rows, "Suspended equipment on its mounts")]


def _modes(data, figures: dict[str, str]) -> list[str]:
    parts = ['<h2 id="modes">Modes</h2>']
    for m in data.models:
        rows = [
            [_num(i, "d"), _num(md.frequency_hz, ".3f"), _num(md.damping_ratio, ".4f"),
             _txt(md.label), _txt(md.symmetry)]
            for i, md in enumerate(data.modes[m].modes, 1)
        ]  # fmt: skip
        parts.append(f"<h3>{m.capitalize()} carbody</h3>")
        parts.append(
            _table(f"modes-{m}", ["#", "f [Hz]", "ζ", "label", "symmetry"], rows,
                   f"Modes of the {m} carbody")
        )  # fmt: skip
        parts.append(_figure(figures[f"modes_{m}"], f"Mode shapes of the {m} carbody"))
    return parts


def _responses(data, figures: dict[str, str]) -> list[str]:
    tag = data.speed_tags
    parts = [
        '<h2 id="bode">Frequency responses</h2>',
        '<p class="note">Carbody acceleration per unit track irregularity at the three points. '
        "Solid: the four axles with their delays (the exact wheelbase filtering); dashed: "
        "axle 1 alone, without the filtering.</p>",
    ]
    for s in data.speeds_kmh:
        parts.append(_figure(figures[f"bode_{tag[s]}"], f"Bode plots at {s:g} km/h"))
    parts.append(_figure(figures["inputs"], "Comfort weighting |Wa·Wb| and track spectrum G(ω)"))
    return parts


def _comfort(data, figures: dict[str, str]) -> list[str]:
    rows = []
    for s in data.speeds_kmh:
        for p in POINT_NAMES:
            (f,) = [r for r in data.table.select(model="flexible", point=p) if r.speed_kmh == s]
            (r_,) = [r for r in data.table.select(model="rigid", point=p) if r.speed_kmh == s]
            rows.append(
                [_num(s, "g"), _txt(p), _num(f.x_m, ".3f"), _num(f.a_w_rms, ".5f"),
                 _num(f.N_MV, ".4f"), _num(r_.a_w_rms, ".5f"), _num(r_.N_MV, ".4f"),
                 _num(100 * float(model_error(f.N_MV, r_.N_MV)), ".2f")]
            )  # fmt: skip
    return [
        '<h2 id="comfort">Comfort index and model error</h2>',
        _table("comfort",
               ["speed [km/h]", "point", "x [m]", "a_w rms flexible [m/s²]", "N_MV flexible",
                "a_w rms rigid [m/s²]", "N_MV rigid", "model error [%]"],
               rows,
               "N_MV (eq. 29) at the reference points; model error (N_flexible − N_rigid) / "
               "N_flexible as in Fig. 3"),
        '<div class="grid">',
        _figure(figures["comfort_speed"], "N_MV against speed"),
        _figure(figures["model_error"], "Model error against speed"),
        "</div>",
    ]  # fmt: skip


def _critical(data, figures: dict[str, str]) -> list[str]:
    tag = data.speed_tags
    rows = []
    crit = {(r.model, r.speed_kmh): r for r in data.table.critical()}
    for s in data.speeds_kmh:
        for m in data.models:
            c, prof = crit[(m, s)], data.profiles[(m, s)]
            rows.append(
                [_num(s, "g"), _txt(m), _txt(c.point), _num(c.N_MV, ".4f"),
                 _num(prof.x_max, ".3f"), _num(prof.N_max, ".4f")]
            )  # fmt: skip
    parts = [
        '<h2 id="critical">Critical points</h2>',
        _table("critical",
               ["speed [km/h]", "model", "critical reference point", "N_MV",
                "x of the maximum along the carbody [m]", "maximum N_MV"],
               rows,
               "The reference point with the largest N_MV, and the true maximum of N_MV(x)"),
    ]  # fmt: skip
    for s in data.speeds_kmh:
        parts.append(_figure(figures[f"profile_{tag[s]}"], f"N_MV along the carbody at "
                             f"{s:g} km/h"))  # fmt: skip
    return parts


def _indices(data, figures: dict[str, str]) -> list[str]:
    """Every comfort index at the three points, and the critical point by each."""
    res = data.indices
    names = list(dict.fromkeys(["nmv", *res.indices]))
    cols = [INDICES[n].column for n in names]
    rows, crit_rows = [], []
    crit = {n: {(r.model, r.speed_kmh): r for r in res.critical(n)} for n in names}
    for s in data.speeds_kmh:
        for m in data.models:
            for r in res.select(model=m):
                if r.speed_kmh == s:
                    rows.append([_num(s, "g"), _txt(m), _txt(r.point), _num(r.x_m, ".3f"),
                                 *(_num(r.value(n), ".4f") for n in names)])  # fmt: skip
            crit_rows.append([_num(s, "g"), _txt(m), *(_txt(crit[n][(m, s)].point) for n in names)])
    units = "; ".join(f"{INDICES[n].column} in {INDICES[n].unit}" for n in names if INDICES[n].unit)
    parts = [
        '<h2 id="indices">Comfort indices</h2>',
        '<p class="note">N_MV (EN 12299, eq. 29), Sperling\'s Wz = (2·10⁴ a_B²)^0.15 with the DB '
        "weighting B_z, and the r.m.s. a_w of ISO 2631-1 (Wk) and ISO 2631-4 (Wb), each from the "
        f"covariance through its own weighting ({_esc(units)}).  The critical point by one "
        "index need not be the one by another.</p>",
        _table("indices", ["speed [km/h]", "model", "point", "x [m]", *cols], rows,
               "Comfort indices at the reference points"),
        _table("indices-critical", ["speed [km/h]", "model", *(f"critical by {c}" for c in cols)],
               crit_rows, "The reference point with the largest value of each index"),
    ]  # fmt: skip
    if "indices_speed" in figures:
        parts.append(_figure(figures["indices_speed"], "N_MV and Wz against speed; dots: the "
                             "critical point by each"))  # fmt: skip
    return parts


def _band_table(bd, table_id: str, caption: str) -> str:
    rows = []
    for b, share, var in zip(bd.bands, bd.shares, bd.variance, strict=True):
        rows.append(
            [_txt(b.label), _num(b.f_low, ".3f"), _num(b.f_high, ".3f"),
             _txt(", ".join(f"{f:.3f}" for f in b.frequencies_hz)),
             *(_num(100 * x, ".2f") for x in share),
             *(_num(x, ".4g") for x in var)]
        )  # fmt: skip
    head = ["band", "from [Hz]", "to [Hz]", "modes [Hz]"]
    head += [f"share {p} [%]" for p in bd.points]
    head += [f"variance {p} [(m/s²)²]" for p in bd.points]
    return _table(table_id, head, rows, caption)


def _bands(data, figures: dict[str, str]) -> list[str]:
    tag = data.speed_tags
    parts = [
        '<h2 id="bands">Where the comfort index comes from</h2>',
        '<p class="note">Share of the weighted-acceleration variance in frequency bands around '
        "the natural frequencies.  The bands partition the frequency axis: each is centred on "
        "a resonant mode (ζ &lt; 1/√2; modes within 5 % share a band) and bounded by the "
        "geometric means of adjacent natural frequencies, so the shares at a point sum to "
        "100 %.</p>",
    ]
    for s in data.speeds_kmh:
        for m in data.models:
            bd = data.bands[(m, s)]
            parts.append(f"<h3>{m.capitalize()} carbody, {s:g} km/h</h3>")
            parts.append(
                _band_table(bd, f"bands-{m}-{tag[s]}", f"Variance by band, {m} carbody, {s:g} km/h")
            )
            lead = []
            for p in bd.points:
                band, share = bd.dominant(p)
                lead.append(f"{p}: {band.label} ({100 * share:.1f} %)")
            parts.append(f'<p class="note">Largest share: {_esc("; ".join(lead))}.</p>')
            parts.append(_figure(figures[f"bands_{m}_{tag[s]}"],
                                 f"Weighted PSD, cumulative variance and band shares, {m} "
                                 f"carbody, {s:g} km/h"))  # fmt: skip
    return parts


def report_html(data, figures: dict[str, str], version: str) -> str:
    """The report page: parameters, modes, responses, comfort, critical points, indices, bands.

    Parameters
    ----------
    data : ReportData
        The computed report (:func:`railss.report.build.compute_report`).
    figures : dict of str to str
        File name of each figure by key (``modes_flexible``, ``bode_1_250kmh``, ...).
    version : str
        railss version, for the generator tag and the heading.

    Returns
    -------
    str
        The HTML document.
    """
    parts = _head(data, version)
    parts += _summary(data)
    parts += _parameters(data)
    parts += _modes(data, figures)
    parts += _responses(data, figures)
    parts += _comfort(data, figures)
    parts += _critical(data, figures)
    if data.indices is not None:
        parts += _indices(data, figures)
    parts += _bands(data, figures)
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"
