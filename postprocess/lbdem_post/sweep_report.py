"""The report of a sweep folder (sweep.csv and one run folder per case): each case's run report,
then the sweep's table against the paper's cases, the overlaid distributions over the beds and the
maxima against Q and porosity. `postprocess/report SWEEP_DIR` calls it (report.main)."""
import math
import os

from . import InputError
from . import distribution as distmod
from . import io
from . import leach as leachmod
from . import manifest
from .paper import PAPER_FIG10, PAPER_FIG12, PAPER_QUOTES, paper_cases
from .report import _write_json, _write_text, run_report
from .report_markdown import _cm, _fmt, _mm, _pct


def _float(v):
    try:
        x = float(v)
        return x if math.isfinite(x) else None
    except (TypeError, ValueError):
        return None


def _paper_rows(r):
    """The paper's rows for a case's run report `r`: none unless it is the paper's column."""
    return paper_cases(r["rate"], r["porosity"]) if r["paper_column"][0] else []


def sweep_report(sweep_dir, o, measured=None):
    from . import plots
    start = manifest.mark()
    rows = io.read_sweep_csv(os.path.join(sweep_dir, "sweep.csv"))
    csv_path = os.path.join(sweep_dir, "sweep.csv")
    done, skipped, todo = [], [], []
    for row in rows:  # every case folder checked before any report is written
        name = row.get("case", "")
        status = (row.get("status") or "").strip()
        case_dir = os.path.join(sweep_dir, name)
        if status not in ("0", ""):
            skipped.append((name, f"status {status} in sweep.csv"))
            continue
        if not name or not os.path.isdir(case_dir):
            raise InputError(case_dir, f"missing: the case folder of {name!r} (listed in {csv_path})")
        if not io.is_run(case_dir):
            raise InputError(case_dir, f"not a run folder: no summary.json (case {name!r} of {csv_path})")
        todo.append((row, name, case_dir))
    for row, name, case_dir in todo:
        res = run_report(case_dir, o)
        res["rate"] = _float(row.get("rate_ml_per_s")) if res["rate"] is None else res["rate"]
        tp = _float(row.get("target_porosity")) or _float(row.get("porosity_contact"))
        res["porosity"] = tp if tp is not None else res["porosity"]
        done.append(res)
        print(f"report: wrote {os.path.join(case_dir, 'report.md')}")
    if not done:
        raise InputError(csv_path, "no case to report (every case failed or the table is empty)")

    # Overlay on common bins: 0 to the largest maximum of all cases; over each case's bed where it
    # has one (the distributions compared with the paper), else over its whole fluid.
    upper = max(r["compared"]["max"] for r in done)
    common = []
    for r in done:
        f = io.read_fields(r["path"])
        w = f.fluid
        if r.get("bed") is not None:
            w = w * distmod.band_weights(f.vertical_nodes, f.dx, r["bed"]["band"][0], r["bed"]["band"][1], f.dim)
        common.append(distmod.distribution(f.speed, w, bins=o.bins, upper=upper))
    names = [r["name"] for r in done]
    distmod.write_sweep_csv(os.path.join(sweep_dir, "speed_distribution.csv"), common[0]["edges"], names,
                            [c["percent"] for c in common])
    dist_png = plots.distribution_plot(list(zip(names, common)), os.path.join(sweep_dir, "speed_distribution.png"),
                                       measured=measured,
                                       title=f"speed distributions, {o.bins} common bins (dotted: modes, triangles: maxima)")
    cases = [{"rate": r["rate"], "porosity": r["porosity"], "max": r["compared"]["max"],
              "mode": r["compared"]["mode"], "name": r["name"]} for r in done]
    columns = [r for r in done if r["paper_column"][0]]
    maxima_png = plots.maxima_plot(cases, PAPER_FIG10 + PAPER_FIG12 if columns else [],
                                   os.path.join(sweep_dir, "speed_maxima.png"))

    summary = {"cases": [], "skipped": [{"case": n, "reason": why} for n, why in skipped],
               "common_bins": {"bins": o.bins, "upper_m_per_s": upper}}
    for r, c in zip(done, common):
        cmp_ = (r["channel"].get("comparison") or {})
        summary["cases"].append({
            "case": r["name"], "rate_ml_per_s": r["rate"], "porosity": r["porosity"],
            "max_speed_m_per_s": r["dist"]["max"], "mode_speed_m_per_s": r["dist"]["mode"],
            "mode_speed_common_bins_m_per_s": c["mode"], "mean_speed_m_per_s": r["dist"]["mean"],
            "region_compared_with_the_paper": "bed" if r.get("bed") is not None else "whole fluid",
            "bed": None if r.get("bed") is None else {
                "band_m": list(r["bed"]["band"][:2]), "max_speed_m_per_s": r["bed"]["max"],
                "mode_speed_m_per_s": r["bed"]["mode"], "mean_speed_m_per_s": r["bed"]["mean"]},
            "zones": {k: v["fraction"] for k, v in r["zones"].items()},
            "channel_mean_distance_m": cmp_.get("mean_distance_m"), "channel_hausdorff_m": cmp_.get("hausdorff_m"),
            "paper_column": r["paper_column"][0], "paper_column_note": r["paper_column"][1],
            "paper": [dict(source=src, **row) for src, row in _paper_rows(r)],
        })
    # The cases' tracer tests (a [tracer] section, e.g. cases/column_tracer_sweep.toml).
    tracers = []
    for r, entry in zip(done, summary["cases"]):
        t = io.read_json(os.path.join(r["path"], "summary.json")).get("tracer")
        if t:
            tracers.append((r, t))
            entry["tracer"] = {k: t.get(k) for k in (
                "hydraulic_residence_time_s", "mean_residence_time_s", "mean_over_hydraulic",
                "recovered_fraction", "diffusivity_m2_per_s", "advection_dispersion_fit", "mobile_immobile_fit")}
    # The cases' leaches (a [leach] section, e.g. cases/column_leach_sweep.toml).
    leaches = []
    for r, entry in zip(done, summary["cases"]):
        block = io.read_json(os.path.join(r["path"], "summary.json")).get("leach")
        if block and os.path.isfile(os.path.join(r["path"], "recovery.csv")):
            leaches.append((r, block))
            entry["leach"] = dict(leachmod.curve_figures(r["path"]),
                                  permeability_m2=block.get("permeability_m2"),
                                  extraction=block.get("extraction"))
    _write_json(os.path.join(sweep_dir, "sweep_summary.json"), summary)

    L = [f"# Report of the sweep `{os.path.basename(os.path.normpath(sweep_dir))}`\n",
         f"Folder `{os.path.abspath(sweep_dir)}`, {len(done)} case(s) reported"
         + (f", {len(skipped)} skipped" if skipped else "") + ". Speeds in cm/s; the paper's numbers are "
         "those of its case with the same irrigation rate and porosity (sections 5.3 and 5.4). lbdem's max, mode "
         "and mean are over the bed (from the bottom to the top of the highest particle, or --band), the region "
         "compared with the paper; the whole fluid's (with the clear layer above the bed) are in the last "
         "columns.\n",
         "| case | Q [mL/s] | n | max (lbdem, bed) | max (paper) | mode (lbdem, bed) | peak (paper) "
         "| mean (lbdem, bed) | max / mode (whole fluid) "
         "| stagnant / transition / flow | channel distance mean / Hausdorff [mm] |",
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in done:
        pc = _paper_rows(r)
        pmax = " / ".join(f"{row['max_cm']:.3g}" for _, row in pc) or "-"
        ppeak = " / ".join(f"{row['peak_cm']:.3g}" for _, row in pc) or "-"
        z = r["zones"]
        cmp_ = r["channel"].get("comparison") or {}
        n = "-" if r["porosity"] is None else f"{100 * r['porosity']:.0f} %"
        cd = r["compared"]
        L.append(f"| [{r['name']}]({r['name']}/report.md) | {_fmt(r['rate'])} | {n} | {_cm(cd['max'])} | {pmax} "
                 f"| {_cm(cd['mode'])} | {ppeak} | {_cm(cd['mean'])} "
                 f"| {_cm(r['dist']['max'])} / {_cm(r['dist']['mode'])} "
                 f"| {_pct(z['stagnant']['fraction'])} / {_pct(z['transition']['fraction'])} / {_pct(z['flow']['fraction'])} "
                 f"| {_mm(cmp_.get('mean_distance_m'))} / {_mm(cmp_.get('hausdorff_m'))} |")
    L.append("")
    if skipped:
        L.append("Skipped: " + "; ".join(f"`{n}` ({why})" for n, why in skipped) + ".\n")
    if not columns:
        L.append("The comparison with the paper does not apply: no case is the paper's column ("
                 f"{done[0]['name']}: {done[0]['paper_column'][1]}); the paper's columns are left empty, and "
                 "speed_maxima.png draws lbdem's cases alone.\n")
    elif len(columns) < len(done):
        L.append("Not the paper's column, so not compared with it: "
                 + "; ".join(f"`{r['name']}` ({r['paper_column'][1]})" for r in done if not r["paper_column"][0])
                 + ".\n")
    L.append("Where the paper gives two numbers for a case (Q = 0.5 mL/s at n = 35 % appears in Figs. 10 and 12) "
             "both are shown; a case without a porosity (no `packing.target_porosity`) is compared with Fig. 10's "
             "row of its rate (n = 35 %).\n")
    if tracers:
        L.append("## Tracer tests (residence time distributions)\n")
        L.append("Each case's pulse through its steady flow (the curve and the fits are in its report): the "
                 "hydraulic residence time is pore volume / flow rate, the mean that of E(t); mean / hydraulic "
                 "below 1 is liquid the tracer does not reach in that time. ADE: the advection-dispersion fit "
                 "(Peclet number, D_L); MIM: the mobile-immobile fit (mobile fraction beta, omega = alpha L / q, the "
                 "exchange rate alpha). "
                 "Residuals are RMS / peak of E(t).\n")
        L.append("| case | Q [mL/s] | n | D [m^2/s] | hydraulic [s] | mean [s] | mean / hydraulic | ADE Pe | "
                 "D_L [m^2/s] | ADE residual | MIM beta | MIM omega | MIM alpha [1/s] | MIM residual | recovered |")
        L.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for r, t in tracers:
            ade = t.get("advection_dispersion_fit") or {}
            mim = t.get("mobile_immobile_fit") or {}
            n = "-" if r["porosity"] is None else f"{100 * r['porosity']:.0f} %"
            L.append(f"| [{r['name']}]({r['name']}/report.md) | {_fmt(r['rate'])} | {n} "
                     f"| {_fmt(t.get('diffusivity_m2_per_s'))} | {_fmt(t.get('hydraulic_residence_time_s'), 4)} "
                     f"| {_fmt(t.get('mean_residence_time_s'), 4)} | {_fmt(t.get('mean_over_hydraulic'), 3)} "
                     f"| {_fmt(ade.get('peclet'))} | {_fmt(ade.get('dispersion_m2_per_s'))} | {_pct(ade.get('residual'))} "
                     f"| {_fmt(mim.get('mobile_fraction'))} | {_fmt(mim.get('omega'))} | {_fmt(mim.get('exchange_rate_per_s'), 3)} "
                     f"| {_pct(mim.get('residual'))} "
                     f"| {_fmt(t.get('recovered_fraction'), 4)} |")
        L.append("")
    L.extend(leachmod.sweep_section(leaches))
    L.append("## Overlaid distributions (Figs. 10 and 12)\n")
    L.append(f"All cases over their beds on the same {o.bins} bins from 0 to {_cm(upper)} cm/s (the largest maximum): "
             "[speed_distribution.csv](speed_distribution.csv), one percent column per case.\n")
    if measured is not None:
        L.append(f"Measured: `{measured['path']}` (peak {_cm(measured['peak'])} cm/s).\n")
    L.append(f"![distributions]({os.path.basename(dist_png)})\n")
    L.append("## Maximum and mode against the irrigation rate and the porosity\n")
    L.append(f"![maxima]({os.path.basename(maxima_png)})\n")
    L.append("## The paper's statements used here\n")
    for source, text in PAPER_QUOTES[:5]:
        L.append(f"- {source}: {text}.")
    L.append("")
    _write_text(os.path.join(sweep_dir, "report.md"), "\n".join(L))
    manifest.append(sweep_dir, manifest.written_since(start, sweep_dir))
    return summary
