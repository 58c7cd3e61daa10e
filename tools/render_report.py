#!/usr/bin/python3
"""The HTML page of a radreg calibration report (radreg calibrate --html, radreg render).

usage: render_report.py FIGURES.json OUT.html

FIGURES.json is written by radreg (src/report/html_report.cc): the report
(SPEC §5.4) under "report" and every number a figure shows, computed there
with radreg's measurement model (residuals before and after correction,
fused target positions, the map's ENU coordinates, the correlation matrix).
This script only draws and lays out: no model formula is evaluated here.
The page is self-contained (PNG figures as data: URLs, no script) and a
Content-Security-Policy forbids every fetch.
"""
import base64
import html
import io
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

BEFORE = "#e6550d"
AFTER = "#3182bd"
COORDS = [("range", "range residual / σr"), ("azimuth", "azimuth residual / σθ"),
          ("elevation", "elevation residual / σε")]
AXES = [("range_km", "range (km)"), ("azimuth_deg", "azimuth (deg)"), ("time_s", "time (s)")]


def esc(x):
    return html.escape(str(x))


def num(x, fmt="%.6g"):
    if x is None:
        return "—"
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return esc(x)
    if isinstance(x, float) and not math.isfinite(x):
        return esc(x)
    return fmt % x


def azimuth_for_display(az):
    """Azimuths (deg, [0, 360)) on the smallest arc that holds them: a radar looking through north is drawn
    in [-180, 180) instead of split at both ends of the axis."""
    if not az:
        return az
    a = sorted(az)
    gaps = [(a[i + 1] - a[i], i) for i in range(len(a) - 1)] + [(360.0 - a[-1] + a[0], len(a) - 1)]
    gap, i = max(gaps)
    if i == len(a) - 1:
        return az
    cut = a[i] + gap / 2
    return [x - 360.0 if x > cut else x for x in az]


def figure_html(fig, alt):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return '<img alt="%s" src="data:image/png;base64,%s">' % (esc(alt), data)


def table(header, rows, cls=""):
    out = ['<table class="%s"><tr>' % cls + "".join("<th>%s</th>" % h for h in header) + "</tr>"]
    for r in rows:
        out.append("<tr>" + "".join("<td>%s</td>" % c for c in r) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def as_dict(x):
    return x if isinstance(x, dict) else {}


def as_list(x):
    return x if isinstance(x, list) else []


# ----------------------------------------------------------------- sections

def section_summary(fd, rep):
    conv = rep.get("converged")
    fit = as_dict(rep.get("goodness_of_fit"))
    items = [
        ("report", esc(fd["report_source"])),
        ("plots", esc(fd["plots_source"])),
        ("sensors", esc(fd["sensors_source"])),
        ("measurement model", esc(rep.get("model"))),
        ("formulation", esc(rep.get("formulation", "not stated")) +
         ("<br><small>%s</small>" % esc(rep["formulation_reason"]) if rep.get("formulation_reason") else "")),
        ("solver", ("converged" if conv else "<b class=bad>DID NOT CONVERGE</b>") if conv is not None
         else "not stated"),
        ("plots used", "%s of %s" % (num(rep.get("plots_used")), num(rep.get("plots_total")))
         if "plots_used" in rep else "not stated"),
        ("fit (2·cost/dof)", num(fit.get("normalised"), "%.4g") if fit else "not stated"),
    ]
    return ('<section id="summary"><h2>Summary</h2>' + table(["", ""], items, "kv").replace("<tr><th></th><th></th></tr>", "") +
            "<p>radreg estimated each radar's measurement biases (range offset and gain, azimuth and "
            "elevation offsets, the platform's yaw, pitch and roll) from plots of the same targets seen by "
            "several radars. The table below gives each estimate with its standard deviation σ and what "
            "determined it; the residual figures show what the plots look like before the correction and "
            "after it: a correct calibration leaves only noise.</p></section>")


def section_estimates(fd, rep):
    est = as_dict(rep.get("estimates"))
    der = as_dict(rep.get("derived"))
    limits = as_dict(rep.get("limits"))
    has_truth = any(isinstance(v, dict) and "truth" in v for v in list(est.values()) + list(der.values()))
    header = ["quantity", "estimate", "σ", "determined by"]
    if has_truth:
        header += ["truth", "error / σ"]
    if limits:
        header += ["limit", "verdict"]
    rows = []

    def row(name, e, derived):
        e = as_dict(e)
        v, s = e.get("value"), e.get("std")
        det = e.get("determined_by", "derived" if derived else "—")
        if derived and "at_range_m" in e:
            det = "derived, at r̄ = %s m" % num(e["at_range_m"], "%.0f")
        r = ["<code>%s</code>" % esc(name), num(v), "not determined" if s is None and "std" in e else num(s),
             esc(det)]
        if has_truth:
            t = e.get("truth")
            es = e.get("error_sigma")
            if es is None and isinstance(t, (int, float)) and isinstance(v, (int, float)) and \
                    isinstance(s, (int, float)) and s > 0:
                es = (v - t) / s
            cls = "bad" if isinstance(es, (int, float)) and abs(es) > 3 else ""
            r += [num(t), '<span class="%s">%s</span>' % (cls, num(es, "%+.2f"))]
        if limits:
            lim = as_dict(limits.get(name))
            verdict = lim.get("verdict", "")
            cls = {"pass": "good", "fail": "bad", "cannot tell": "warn"}.get(verdict, "")
            r += [num(lim.get("limit")) if lim else "", '<span class="%s">%s</span>' % (cls, esc(verdict))]
        rows.append(r)

    for k, v in est.items():
        row(k, v, False)
    for k, v in der.items():
        row(k, v, True)
    held = fd.get("held_at_prior_mean") or []
    note = ""
    if held:
        note = ("<p class=warn>Not in the report, held at the sensors file's prior mean for the residuals: %s</p>"
                % esc(", ".join(held)))
    return ('<section id="estimates"><h2>Estimates</h2>'
            "<p>Units: metres, degrees; the gain is unitless. <i>determined by</i>: <b>data</b> — the plots "
            "alone fix it; <b>prior</b> — the plots say (almost) nothing and the prior of the sensors file "
            "sets it; <b>data+prior</b> — both; <b>nothing</b> — undetermined (σ not determined); "
            "<b>fixed</b> — held. Only combinations may be determined when single biases are not (e.g. "
            "azimuth − yaw, see Observability)." +
            (" <i>error / σ</i> is (estimate − truth)/σ: within ±3 for a consistent estimate." if has_truth else "") +
            (" <i>verdict</i>: pass when the 95 % interval lies inside ±limit, fail when outside, "
             "cannot tell when it straddles the limit." if limits else "") +
            "</p>" + table(header, rows) + note + "</section>")


def section_residuals(fd, rep):
    groups = fd["residual_groups"]
    parts = ['<section id="residuals"><h2>Residuals before and after correction</h2>',
             "<p>For every instant at which two or more radars saw a target, radreg places the target where "
             "the plots agree best (the maximum-likelihood position under the given biases) and shows how far "
             "each plot is from it, in units of that radar's noise σ: range, azimuth and elevation against "
             "the plot's range, azimuth and time. <b style='color:%s'>Before</b>: at the prior mean of the "
             "sensors file (no calibration). <b style='color:%s'>After</b>: at the report's estimates. "
             "Biases show as patterns before — an offset as a shift, a range gain as a slope against range, "
             "a tilted platform as a sinusoid against azimuth — and should be gone after, leaving noise "
             "scattered about 0 with a spread of at most 1.</p>" % (BEFORE, AFTER),
             "<p>%d instants with two or more radars shown; %d instants seen by one radar only (a single plot "
             "fits its own position exactly: not shown)%s%s.</p>" % (
                 groups["multi_radar"], groups["single_radar"],
                 "; %d plots above the ABCM's elevation limit left out" % groups["plots_excluded_abcm_near_zenith"]
                 if groups["plots_excluded_abcm_near_zenith"] else "",
                 "; <b class=bad>%d instants whose fused position did not converge</b>" %
                 groups["fused_not_converged"] if groups["fused_not_converged"] else "")]
    offsets = [k for k in as_dict(rep.get("estimates")) if k.endswith(".time_offset_s")]
    if offsets:
        parts.append("<p class=warn>The report estimates clock offsets (%s); these residuals compare plots "
                     "stamped at the same time and do not apply them.</p>" % esc(", ".join(offsets)))
    for r in fd["radars"]:
        res = r["residuals"]
        parts.append("<h3>Radar %s</h3>" % esc(r["id"]))
        if res["plots"] == 0:
            parts.append("<p>No plot of this radar is in an instant seen by another radar.</p>")
            continue
        res = dict(res, azimuth_deg=azimuth_for_display(res["azimuth_deg"]))
        fig, axs = plt.subplots(3, 3, figsize=(13, 8.5), sharey="row")
        for i, (c, ylabel) in enumerate(COORDS):
            for k, (xkey, xlabel) in enumerate(AXES):
                ax = axs[i][k]
                ax.scatter(res[xkey], res["before"][c], s=5, color=BEFORE, alpha=0.6, label="before", lw=0)
                ax.scatter(res[xkey], res["after"][c], s=5, color=AFTER, alpha=0.6, label="after", lw=0)
                ax.axhline(0, color="k", lw=0.7)
                ax.grid(alpha=0.3)
                if k == 0:
                    ax.set_ylabel(ylabel)
                if i == 2:
                    ax.set_xlabel(xlabel)
        axs[0][0].legend(loc="best", markerscale=3)
        fig.suptitle("%s: residuals in units of σ (σr = %s m, σθ = %s°, σε = %s°)%s" % (
            r["id"], num(r["sigma"][0], "%.4g"), num(r["sigma"][1], "%.4g"), num(r["sigma"][2], "%.4g"),
            "; every %d-th plot shown" % res["shown_every"] if res["shown_every"] > 1 else ""))
        parts.append(figure_html(fig, "residuals of %s" % r["id"]))
        rows = []
        for c, _ in COORDS:
            b, a = res["stats_before"][c], res["stats_after"][c]
            bound = 3 * a["std"] / math.sqrt(a["n"]) if a["n"] > 0 else float("nan")
            ok = abs(a["mean"]) <= bound
            rows.append([c, "%+.3f ± %.3f" % (b["mean"], b["std"]), "%+.3f ± %.3f" % (a["mean"], a["std"]),
                         str(a["n"]), "%.3f" % bound,
                         '<span class="%s">%s</span>' % ("good" if ok else "bad", "yes" if ok else "no")])
        parts.append(table(["coordinate", "before: mean ± spread (σ)", "after: mean ± spread (σ)", "plots",
                            "3·spread/√n", "after's mean within it"], rows))
    parts.append("</section>")
    return "\n".join(parts)


def section_geometry(fd, rep):
    fig, ax = plt.subplots(figsize=(10, 8))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, r in enumerate(fd["radars"]):
        col = colors[i % len(colors)]
        e, n = r["track"]["east_km"], r["track"]["north_km"]
        ax.plot(e, n, color=col, lw=2.5, label="%s ship track" % r["id"])
        ax.plot(e[:1], n[:1], "o", color=col)
        cx, cy = r["mean_position_km"]
        rad = r["ground_range_max_km"]
        ax.add_patch(plt.Circle((cx, cy), rad, color=col, alpha=0.06))
        ax.add_patch(plt.Circle((cx, cy), rad, color=col, fill=False, ls="--", lw=1,
                                label="%s coverage (farthest plot, %.0f km)" % (r["id"], rad)))
    for t in fd["targets"]:
        ax.scatter(t["before"]["east_km"], t["before"]["north_km"], s=4, color="0.7", lw=0)
        ax.scatter(t["after"]["east_km"], t["after"]["north_km"], s=6, lw=0, label="target %s, fused after "
                   "correction" % t["id"])
    if fd["targets"]:
        ax.scatter([], [], s=4, color="0.7", label="fused before correction")
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("East (km)")
    ax.set_ylabel("North (km)")
    o = fd["map_origin"]
    ax.set_title("Geometry, local East-North at %.4f°, %.4f° (the first radar's first position)"
                 % (o["lat_deg"], o["lon_deg"]))
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return ('<section id="geometry"><h2>Geometry</h2><p>The ships\' tracks (from the plot log), the targets '
            "as the corrected radars see them together (one point per instant seen by two or more radars; grey: "
            "the same before correction), and each radar's coverage (the ground range of its farthest plot). "
            "Which biases the data can separate depends on this geometry: see Observability.</p>" +
            figure_html(fig, "geometry map") + "</section>")


def direction_figure(d, title):
    comb = as_dict(d.get("combination"))
    items = sorted(comb.items(), key=lambda kv: -abs(kv[1]))[:12][::-1]
    fig, ax = plt.subplots(figsize=(7, 0.32 * len(items) + 1.0))
    ax.barh([k for k, _ in items], [v for _, v in items],
            color=[AFTER if v >= 0 else BEFORE for _, v in items])
    ax.axvline(0, color="k", lw=0.7)
    ax.set_xlim(-1.05, 1.05)
    ax.set_xlabel("component (unit vector, scaled parameters)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3, axis="x")
    return figure_html(fig, title)


def section_observability(fd, rep):
    ob = as_dict(rep.get("observability"))
    parts = ['<section id="observability"><h2>Observability</h2>',
             "<p>What the plots alone can determine. Each singular value measures how strongly the data fix "
             "one combination of biases (after scaling every parameter to unit information); a value at 0 "
             "(beyond the rank cut) is a combination the data cannot see at all, a small one is seen weakly. "
             "These combinations are drawn below with what causes them; the prior (if any) then decides "
             "them.</p>"]
    sv = [x for x in as_list(ob.get("singular_values")) if isinstance(x, (int, float))]
    if sv:
        rank = ob.get("rank", len(sv))
        smax = max(sv) if max(sv) > 0 else 1.0
        floor = smax * 1e-7
        fig, ax = plt.subplots(figsize=(8, 3.5))
        ax.bar(range(1, len(sv) + 1), [max(s, floor) for s in sv], bottom=0,
               color=[AFTER if i < rank else BEFORE for i in range(len(sv))])
        ax.set_yscale("log")
        ax.set_ylim(floor / 2, smax * 3)
        if isinstance(rank, int) and rank < len(sv):
            ax.axvline(rank + 0.5, color="k", ls="--")
            ax.text(rank + 0.6, smax, "rank cut: rank %d of %d" % (rank, len(sv)), va="top")
        ax.set_xlabel("index")
        ax.set_ylabel("singular value (scaled)")
        ax.set_title("Singular values of the data information (bars at the floor are 0)")
        ax.grid(alpha=0.3, axis="y")
        parts.append(figure_html(fig, "singular values"))
        if ob.get("scaling"):
            parts.append("<p><small>%s</small></p>" % esc(ob["scaling"]))
    else:
        parts.append("<p>The report has no singular values.</p>")
    dirs = [("not determined", d) for d in as_list(ob.get("null_space"))] + \
           [("weakly determined", d) for d in as_list(ob.get("weak"))]
    if not dirs:
        parts.append("<p>No null or weak direction in the report: every free bias is determined by the "
                     "data.</p>" if ob else "<p>The report has no observability part.</p>")
    for kind, d in dirs:
        d = as_dict(d)
        sval = d.get("singular_value")
        title = "%s (singular value %s%s)" % (kind, num(sval, "%.3g"),
                                             ", σ/σmax = %s" % num(d["relative"], "%.2g")
                                             if "relative" in d else "")
        parts.append('<div class="dir">' + direction_figure(d, title) +
                     "<p>%s</p></div>" % esc(d.get("explanation", "")))
    corr = fd.get("correlation")
    if corr:
        names = corr["parameters"]
        m = np.array([[np.nan if v is None else v for v in row] for row in corr["matrix"]], dtype=float)
        n = len(names)
        fig, ax = plt.subplots(figsize=(max(6, 0.45 * n + 2), max(5, 0.45 * n + 1.5)))
        cmap = plt.get_cmap("RdBu_r").copy()
        cmap.set_bad("0.85")
        im = ax.imshow(np.ma.masked_invalid(m), cmap=cmap, vmin=-1, vmax=1)
        ax.set_xticks(range(n))
        ax.set_yticks(range(n))
        ax.set_xticklabels(names, rotation=90, fontsize=8)
        ax.set_yticklabels(names, fontsize=8)
        if n <= 20:
            for i in range(n):
                for k in range(n):
                    if math.isfinite(m[i, k]):
                        ax.text(k, i, "%.2f" % m[i, k], ha="center", va="center", fontsize=6,
                                color="w" if abs(m[i, k]) > 0.6 else "k")
        fig.colorbar(im, ax=ax, shrink=0.8, label="correlation")
        ax.set_title("Correlation of the estimates (grey: not determined or fixed)")
        parts.append("<h3>Correlation of the estimates</h3><p>From the report's posterior covariance: "
                     "near ±1, two estimates move together and only their combination is well known.</p>" +
                     figure_html(fig, "correlation matrix"))
    else:
        parts.append("<p>The report has no covariance matrix: no correlation figure.</p>")
    parts.append("</section>")
    return "\n".join(parts)


def section_fit(fd, rep):
    parts = ['<section id="fit"><h2>Goodness of fit, down-weighted plots, data checks, warnings</h2>']
    fit = as_dict(rep.get("goodness_of_fit"))
    if fit:
        interval = fit.get("interval")
        parts.append("<p>2·cost / degrees of freedom = <b>%s</b> over %s degrees of freedom (cost %s). About 1 "
                     "when the residuals are as large as the noise the sensors file states; well above 1: "
                     "the noise is larger than stated, or the model misses an error.%s</p>" % (
                         num(fit.get("normalised"), "%.4g"), num(fit.get("dof")), num(fit.get("cost"), "%.6g"),
                         (" A fit with the stated noise lies in [%s, %s]: %s." % (
                             num(interval[0], "%.4g"), num(interval[1], "%.4g"),
                             "<span class=good>it does</span>" if fit.get("fits") else
                             "<span class=bad>it does not</span>"))
                         if isinstance(interval, list) and len(interval) == 2 else ""))
    else:
        parts.append("<p>The report has no goodness of fit.</p>")
    dw = as_list(rep.get("down_weighted"))
    parts.append("<h3>Down-weighted groups</h3>")
    if dw:
        rows = []
        for d in dw[:50]:
            d = as_dict(d)
            rows.append([esc(d.get("target", "")), num(d.get("time_s")), esc(", ".join(map(str, as_list(d.get(
                "radars"))))), esc(" ".join(map(str, as_list(d.get("lines"))))), num(d.get("weight"), "%.3g"),
                num(d.get("residual"), "%.3g")])
        parts.append("<p>%d (target, instant) groups were down-weighted by the robust loss (outliers)%s.</p>" % (
            len(dw), "; the worst 50 listed" if len(dw) > 50 else "") +
            table(["target", "time (s)", "radars", "plot log lines", "weight", "residual (σ)"], rows))
    else:
        parts.append("<p>None%s.</p>" % ("" if "down_weighted" in rep else " listed in the report"))
    checks = rep.get("data_checks")
    parts.append("<h3>Data checks</h3>")
    if isinstance(checks, dict):
        rows = [[esc(k), esc(json.dumps(v, ensure_ascii=False))] for k, v in checks.items() if k != "messages"]
        parts.append(table(["check", "value"], rows, "kv"))
        msgs = as_list(checks.get("messages"))
        if msgs:
            parts.append("<ul>" + "".join("<li>%s</li>" % esc(m) for m in msgs) + "</ul>")
    else:
        parts.append("<p>The report has no data checks.</p>")
    warnings = as_list(rep.get("warnings"))
    parts.append("<h3>Warnings</h3>")
    parts.append("<ul>" + "".join("<li class=warn>%s</li>" % esc(w) for w in warnings) + "</ul>"
                 if warnings else "<p>None%s.</p>" % ("" if "warnings" in rep else " listed in the report"))
    parts.append("</section>")
    return "\n".join(parts)


def section_stability(fd, rep):
    st = rep.get("stability")
    head = '<section id="stability"><h2>Bias stability over the sortie</h2>'
    if not isinstance(st, dict):
        return head + ("<p>Not computed: <code>radreg calibrate --window_s W</code> re-estimates the biases on "
                       "windows of W seconds and tests whether each is constant.</p></section>")
    windows = [as_dict(w) for w in as_list(st.get("windows"))]
    tests = as_dict(st.get("tests"))
    whole = dict(as_dict(rep.get("estimates")))
    whole.update(as_dict(rep.get("derived")))
    names = list(tests.keys())
    parts = [head, "<p>The biases re-estimated on consecutive windows of %s s (each a full calibration with its "
             "own σ; bars ±2σ), against the whole sortie's estimate (line, band ±2σ). χ² tests the hypothesis "
             "“constant over the sortie”; p below 0.01 (red) says the data reject it: the bias drifted or "
             "stepped.</p>" % num(st.get("window_s"))]
    if names:
        cols = 3
        rows_n = (len(names) + cols - 1) // cols
        fig, axs = plt.subplots(rows_n, cols, figsize=(13, 3.0 * rows_n), squeeze=False)
        for i, name in enumerate(names):
            ax = axs[i // cols][i % cols]
            t, v, s = [], [], []
            for w in windows:
                e = as_dict(as_dict(w.get("estimates")).get(name))
                if isinstance(e.get("value"), (int, float)) and isinstance(e.get("std"), (int, float)):
                    t.append(0.5 * (w.get("start_s", 0) + w.get("end_s", 0)))
                    v.append(e["value"])
                    s.append(2 * e["std"])
            ax.errorbar(t, v, yerr=s, fmt="o", color=AFTER, capsize=3)
            w0 = as_dict(whole.get(name))
            if isinstance(w0.get("value"), (int, float)):
                ax.axhline(w0["value"], color="k", lw=1)
                if isinstance(w0.get("std"), (int, float)):
                    ax.axhspan(w0["value"] - 2 * w0["std"], w0["value"] + 2 * w0["std"], color="0.8", alpha=0.5)
            tt = as_dict(tests.get(name))
            p = tt.get("p_value")
            ax.set_title("%s\nχ² = %s / %s dof, p = %s" % (name, num(tt.get("chi2"), "%.3g"), num(tt.get("dof")),
                                                         num(p, "%.3g")), fontsize=9,
                         color="red" if isinstance(p, (int, float)) and p < 0.01 else "black")
            ax.grid(alpha=0.3)
            ax.set_xlabel("time (s)", fontsize=8)
        for i in range(len(names), rows_n * cols):
            axs[i // cols][i % cols].axis("off")
        fig.tight_layout()
        parts.append(figure_html(fig, "stability windows"))
    else:
        parts.append("<p>No quantity was determined by the data in two or more windows: nothing to test.</p>")
    rows = [[esc(w.get("start_s")), esc(w.get("end_s")), num(w.get("plots_used"))] for w in windows]
    parts.append(table(["window start (s)", "end (s)", "plots used"], rows))
    parts.append("</section>")
    return "\n".join(parts)


CSS = """
body { font-family: sans-serif; max-width: 1250px; margin: 1em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; }
th { background: #f0f0f0; }
.kv td:first-child { font-weight: bold; }
.good { color: #1a7f37; } .bad { color: #c62828; font-weight: bold; } .warn { color: #b26a00; }
img { max-width: 100%; } section { border-top: 2px solid #ddd; margin-top: 1.5em; }
nav a { margin-right: 1em; } .dir { display: inline-block; vertical-align: top; width: 48%; margin: 0.5%; }
"""

SECTIONS = [("estimates", "Estimates", section_estimates), ("residuals", "Residuals", section_residuals),
            ("geometry", "Geometry", section_geometry), ("observability", "Observability", section_observability),
            ("fit", "Fit and checks", section_fit), ("stability", "Stability", section_stability)]


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: render_report.py FIGURES.json OUT.html")
    with open(sys.argv[1], encoding="utf-8") as f:
        fd = json.load(f)
    rep = fd["report"]
    body = [section_summary(fd, rep)]
    for sid, title, fn in SECTIONS:
        try:
            body.append(fn(fd, rep))
        except Exception as e:  # a malformed optional part of a hand-written report: say so on the page
            plt.close("all")
            body.append('<section id="%s"><h2>%s</h2><p class=bad>This part could not be drawn from the report '
                        '(%s: %s).</p></section>' % (sid, esc(title), esc(type(e).__name__), esc(e)))
            print("render_report.py: section %s: %s: %s" % (sid, type(e).__name__, e), file=sys.stderr)
    nav = "<nav>" + "".join('<a href="#%s">%s</a>' % (s, esc(t)) for s, t, _ in SECTIONS) + "</nav>"
    page = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
            "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; "
            "style-src 'unsafe-inline'\">\n"
            "<title>radreg calibration report: %s</title><style>%s</style></head><body>\n"
            "<h1>radreg calibration report</h1>\n%s\n%s\n</body></html>\n" % (
                esc(fd["report_source"]), CSS, nav, "\n".join(body)))
    with open(sys.argv[2], "w", encoding="utf-8") as f:
        f.write(page)


if __name__ == "__main__":
    main()
