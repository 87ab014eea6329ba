#!/usr/bin/env python3
"""Validation of the spiking model against the rate model (docs/model.md §4, V1–V6) from one file.

    compare.py VALIDATE.h5 -o compare.png

Expected layout (also in analysis/VALIDATION_LAYOUT.md; float64 unless stated):

/task                                   optional; attrs arena_cm, goal_x_cm, goal_y_cm,
                                        goal_radius_cm as in a run file (the model's defaults if absent)
/validation                             attrs (scalars, all required):
    v1_corr_mean, v1_corr_p5            V1: per-step corr(spiking tag c, rate trace p): mean, 5th pct
    v2_angle_mean_deg, v2_angle_p95_deg V2: |angle(spiking PV, rate PV)| over the map grid: mean, 95th pct
    v3_width_ratio, v3_centre_err_deg   V3: fitted bump width / σ_AC; |fitted centre − aˣ| (deg)
    v4_trials_to_criterion_rate         V4: mean trials to criterion (NaN if never)
    v4_trials_to_criterion_spiking
    v5_map_err_rate_deg                 V5: navigation-map error after N trials
    v5_map_err_spiking_deg
                                        optional attrs: v5_after_trial (int N), v4_criterion (str)
/validation/v1/corr                     (steps,)  V1 correlation per step
/validation/v1/trial                    (steps,)  optional, integer trial of each step
/validation/v2/angle_deg                (points,) V2 angle per grid point (NaN = undefined)
/validation/v4/latency_rate             (seeds, trials) escape latencies, rate model
/validation/v4/latency_spiking          (seeds, trials) escape latencies, spiking model
/validation/v4/optimal_latency          optional, (seeds, trials) or (trials,)
/validation/v5/map_rate/{x_cm,y_cm,angle_rad}     (points,) each, navigation map, rate model
/validation/v5/map_spiking/{x_cm,y_cm,angle_rad}  (points,) each, spiking model

Optional (drawn when present; `spikenav validate` writes them):
/validation/v1/credit_ratio             (steps,)  V1 η_s·ΣΔc / η·ΣΔp per step
/validation/v1/profile_{offset_deg,tag,trace}  (n_ac,) V1 increments summed over place cells, aligned on aˣ
/validation/v3/{offset_deg,rate_hz}     (n_ac,)  V3 mean bump aligned on aˣ
/validation/v3/{cue_width_deg,cue_sigma_deg}  (k,) V3 fitted σ at each cue width
(with the attributes /validation@sigma_ac_deg or the model text's σ_AC for ²r)

Draws: (a) V4 latency curves with 95 % bands, (b, c) V5 maps side by side, (d) V1's distribution
over steps per trial (median, 25–75 %, 5–95 %),
(e) V2 histogram, (f) table of the headline numbers (incl. V3); (g) V4's paired difference,
(h, i) V6; (j) V1's credit ratio, (k) V1's increment profile against ²r, (l) V3's bump against
²r with the fitted σ per cue width.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import h5py
import numpy as np

from spikenav import io as sio  # noqa: E402  (the package: scripts/ensure-venv.sh installs it)

ATTRS = [
    ("v1_corr_mean", "V1 corr(c, p), mean", "{:.3f}"),
    ("v1_corr_p5", "V1 corr(c, p), 5th pct", "{:.3f}"),
    ("v2_angle_mean_deg", "V2 read-out angle, mean", "{:.1f}°"),
    ("v2_angle_p95_deg", "V2 read-out angle, 95th pct", "{:.1f}°"),
    ("v3_width_ratio", "V3 bump width / σ_AC", "{:.2f}"),
    ("v3_centre_err_deg", "V3 bump centre error", "{:.1f}°"),
    ("v4_trials_to_criterion_rate", "V4 trials to criterion, rate", "{:.1f}"),
    ("v4_trials_to_criterion_spiking", "V4 trials to criterion, spiking", "{:.1f}"),
    ("v5_map_err_rate_deg", "V5 map error, rate", "{:.1f}°"),
    ("v5_map_err_spiking_deg", "V5 map error, spiking", "{:.1f}°"),
]
DATASETS = ["v1/corr", "v2/angle_deg", "v4/latency_rate", "v4/latency_spiking"]
MAPS = ["v5/map_rate", "v5/map_spiking"]
V4_DIFF = ["v4_ttc_difference", "v4_ttc_difference_ci_lo", "v4_ttc_difference_ci_hi"]
V6 = ["block_first_trial", "undefined_rate", "undefined_spiking", "at_baseline", "floor_or_ceiling"]
DEFAULT_TASK = dict(arena_cm=80.0, goal_x_cm=60.0, goal_y_cm=60.0, goal_radius_cm=8.0)


def load(path: Path) -> dict:
    with sio.open_h5(path) as f:
        missing = []
        if "validation" not in f:
            raise sio.LayoutError(f"{path}: no /validation group (see analysis/VALIDATION_LAYOUT.md)")
        v = f["validation"]
        for name, _, _ in ATTRS:
            if name not in v.attrs:
                missing.append(f"attribute /validation@{name}")
        for name in DATASETS:
            if name not in v:
                missing.append(f"dataset /validation/{name}")
        for g in MAPS:
            for k in ("x_cm", "y_cm", "angle_rad"):
                if f"{g}/{k}" not in v:
                    missing.append(f"dataset /validation/{g}/{k}")
        if missing:
            raise sio.LayoutError(f"{path}: missing " + "; ".join(missing) +
                                  " (see analysis/VALIDATION_LAYOUT.md)")
        d = {"attrs": {n: float(v.attrs[n]) for n, _, _ in ATTRS}}
        d["after"] = int(v.attrs["v5_after_trial"]) if "v5_after_trial" in v.attrs else None
        d["criterion"] = sio.attr_str(v.attrs["v4_criterion"]) if "v4_criterion" in v.attrs else None
        for name in DATASETS:
            d[name] = np.asarray(v[name][()], dtype=float)
        for name in ("v4/latency_rate", "v4/latency_spiking"):
            if d[name].ndim == 1:
                d[name] = d[name][None, :]
            if d[name].ndim != 2:
                raise sio.LayoutError(f"{path}: /validation/{name} has shape {d[name].shape}, expected (seeds, trials)")
        d["trial"] = v["v1/trial"][()] if "v1/trial" in v else None
        d["optimal"] = np.asarray(v["v4/optimal_latency"][()], float) if "v4/optimal_latency" in v else None
        for g in MAPS:
            d[g] = sio.read_map(v[g])
        d["v4_diff"] = None
        if "v4/ttc_difference" in v and all(n in v.attrs for n in V4_DIFF):
            d["v4_diff"] = (np.asarray(v["v4/ttc_difference"][()], float), *(float(v.attrs[n]) for n in V4_DIFF))
        d["v6"] = None
        if all(f"v6/{n}" in v for n in V6):
            d["v6"] = {n: np.asarray(v[f"v6/{n}"][()], float) for n in V6}
            if len({x.shape for x in d["v6"].values()}) != 1:
                raise sio.LayoutError(f"{path}: /validation/v6/* differ in length")
        d["shape"] = None
        shape = ["v1/credit_ratio", "v1/profile_offset_deg", "v1/profile_tag", "v1/profile_trace",
                 "v3/offset_deg", "v3/rate_hz", "v3/cue_width_deg", "v3/cue_sigma_deg"]
        if all(n in v for n in shape):
            d["shape"] = {n: np.asarray(v[n][()], float) for n in shape}
            d["shape"]["sigma_ac_deg"] = sigma_ac_deg(sio.attr_str(f.attrs["model"]) if "model" in f.attrs else "")
            d["shape"]["attrs"] = {k: float(v.attrs[k]) for k in v.attrs if k.startswith(("v1_", "v3_"))}
        if "task" in f:
            d["task"] = {k: float(f["task"].attrs.get(k, DEFAULT_TASK[k])) for k in DEFAULT_TASK}
        else:
            print(f"note: {path} has no /task; drawing the default arena and goal of docs/model.md §1", file=sys.stderr)
            d["task"] = dict(DEFAULT_TASK)
    return d


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("validation", type=Path)
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--logy", action="store_true",
                    help="logarithmic latency axis (curves: geometric mean, band on log latency)")
    a = ap.parse_args(argv)
    try:
        d = load(a.validation)
    except (sio.LayoutError, OSError) as e:
        sio.die(str(e))

    sio.paper_style()
    import matplotlib.pyplot as plt

    extra_row = d["v4_diff"] is not None or d["v6"] is not None or d["shape"] is not None
    shape_row = d["shape"] is not None
    rows = 2 + int(extra_row) + int(shape_row)
    fig, axs = plt.subplots(rows, 3, figsize=(11.5, 3.55 * rows), layout="constrained")
    after = f" after trial {d['after']}" if d["after"] is not None else ""

    # (a) V4 latency curves
    ax = axs[0, 0]
    curves = [(kind, d[f"v4/latency_{kind}"], 0) for kind in ("rate", "spiking")]
    limit = max(float(np.nanmax(c[1])) for c in curves)
    opt = None
    if d["optimal"] is not None and np.isfinite(d["optimal"]).any():
        opt = float(np.nanmean(d["optimal"]))
    sio.draw_latency_curves(ax, curves, opt, limit, log=a.logy)
    ax.set_title("V4 learning: escape latency")
    sio.panel_label(ax, "a")

    # (b, c) V5 maps
    for j, kind in enumerate(("rate", "spiking")):
        ax = axs[0, 1 + j]
        err = d["attrs"][f"v5_map_err_{kind}_deg"]
        sio.draw_map(ax, d[f"v5/map_{kind}"], d["task"], colour=sio.kind_colour(kind),
                     title=f"V5 map, {sio.kind_label(kind)}{after}\n(error {err:.1f}°)")
        sio.panel_label(ax, "bc"[j])

    # (d) V1 as a distribution: per trial of the shadow runs, the median correlation over the
    # steps of that trial (all runs pooled) with its 25–75 % and 5–95 % ranges. Tens of
    # thousands of concatenated steps drawn as a line are a black band; this shows both the
    # spread and whether it changes as the agents learn. Without /validation/v1/trial, a
    # histogram of all steps.
    ax = axs[1, 0]
    corr = d["v1/corr"]
    ok = np.isfinite(corr)
    if d["trial"] is not None and len(d["trial"]) == corr.size:
        trial = np.asarray(d["trial"]).astype(np.int64)
        ks = np.unique(trial[ok])
        q = np.array([np.quantile(corr[ok & (trial == k)], [0.05, 0.25, 0.5, 0.75, 0.95]) for k in ks])
        n_steps = np.array([int((ok & (trial == k)).sum()) for k in ks])
        ax.fill_between(ks, q[:, 0], q[:, 4], color="#2a8a3e", alpha=0.18, lw=0, label="5–95 % of steps")
        ax.fill_between(ks, q[:, 1], q[:, 3], color="#2a8a3e", alpha=0.35, lw=0, label="25–75 %")
        ax.plot(ks, q[:, 2], color="#1d5e2b", lw=1.3, label="median")
        ax.set_xlabel(f"trial of the shadow runs ({ok.sum()} steps, {n_steps.min()}–{n_steps.max()} per trial)")
        ax.set_xlim(ks.min(), max(ks.max(), ks.min() + 1))
    else:
        ax.hist(corr[ok], bins=40, color="#2a8a3e", alpha=0.8, ec="white", lw=0.5)
        ax.set_xlabel("corr(spiking tag c, rate trace p) per step")
    ax.axhline(d["attrs"]["v1_corr_mean"], color="k", lw=1.0, ls="--",
               label=f"mean {d['attrs']['v1_corr_mean']:.3f}")
    ax.axhline(d["attrs"]["v1_corr_p5"], color="k", lw=1.0, ls=":",
               label=f"5th percentile {d['attrs']['v1_corr_p5']:.3f}")
    if d["trial"] is not None and len(d["trial"]) == corr.size:
        ax.set_ylabel("corr(spiking tag c, rate trace p)")
        lo = float(np.nanmin(q[:, 0])) if len(ks) else 0.0
        ax.set_ylim(max(-1.0, lo - 0.05), 1.0)
    ax.set_title("V1 tags vs traces, per step")
    ax.legend(frameon=False, loc="lower right", fontsize=7.5)
    sio.panel_label(ax, "d")

    # (e) V2 histogram
    ax = axs[1, 1]
    ang = d["v2/angle_deg"]
    ok = np.isfinite(ang)
    top = max(10.0, float(np.nanmax(ang)) if ok.any() else 10.0)
    ax.hist(ang[ok], bins=np.linspace(0, min(180.0, math.ceil(top / 5) * 5), 25), color="#7b3fa0",
            alpha=0.8, ec="white", lw=0.5)
    ax.axvline(d["attrs"]["v2_angle_mean_deg"], color="k", ls="--", lw=1.0,
               label=f"mean {d['attrs']['v2_angle_mean_deg']:.1f}°")
    ax.axvline(d["attrs"]["v2_angle_p95_deg"], color="k", ls=":", lw=1.0,
               label=f"95th percentile {d['attrs']['v2_angle_p95_deg']:.1f}°")
    ax.set_xlabel("angle between spiking and rate population vectors (°)")
    ax.set_ylabel("grid points")
    extra = f"; {int((~ok).sum())} undefined" if (~ok).any() else ""
    ax.set_title(f"V2 read-out ({int(ok.sum())} points{extra})")
    ax.legend(frameon=True, facecolor="white", edgecolor="none", framealpha=0.9)
    sio.panel_label(ax, "e")

    # (f) table
    ax = axs[1, 2]
    ax.axis("off")
    rows = [[label, fmt.format(d["attrs"][n]) if math.isfinite(d["attrs"][n]) else "never / n.a."]
            for n, label, fmt in ATTRS]
    t = ax.table(cellText=rows, colLabels=["check", "value"], cellLoc="left", colLoc="left",
                 colWidths=[0.72, 0.28], bbox=[0.0, 0.14, 1.0, 0.86])
    t.auto_set_font_size(False)
    t.set_fontsize(8)
    for (r, _), cell in t.get_celld().items():
        cell.set_linewidth(0.3)
        if r == 0:
            cell.set_text_props(fontweight="bold")
    if d["criterion"]:
        import textwrap

        ax.text(0.0, 0.0, "V4 criterion: " + textwrap.fill(d["criterion"], 60), transform=ax.transAxes,
                fontsize=7.5, va="bottom")
    ax.set_title("Summary (V1–V5)")
    sio.panel_label(ax, "f")

    if extra_row:
        draw_v4_difference(axs[2, 0], d["v4_diff"])
        draw_v6(axs[2, 1], axs[2, 2], d["v6"])
    if shape_row:
        draw_shape(axs[3], d["shape"])

    fig.suptitle(f"Spiking vs rate model: validation ({a.validation.name})", fontsize=11)
    fig.savefig(a.out)
    print(f"wrote {a.out}")
    return 0


def draw_v4_difference(ax, diff) -> None:
    """(g) Spiking − rate trials to criterion per paired seed, with the mean and its interval."""
    sio.panel_label(ax, "g")
    if diff is None:
        ax.axis("off")
        return
    per_seed, mean, lo, hi = diff
    ok = np.isfinite(per_seed)
    vals = per_seed[ok]
    span = max(5.0, float(np.max(np.abs(vals))) if vals.size else 5.0)
    width = 1.0 if span <= 15 else 3.0
    edges = np.arange(-math.ceil(span) - width / 2, math.ceil(span) + 1.5 * width, width)
    ax.hist(vals, bins=edges, color="0.6", ec="white", lw=0.5, label=f"{vals.size} paired seeds")
    ax.axvline(0.0, color="k", lw=0.8)
    ax.axvline(mean, color="#c0392b", lw=1.4, label=f"mean {mean:+.2f}")
    ax.axvspan(lo, hi, color="#c0392b", alpha=0.18, lw=0, label=f"95 % interval [{lo:+.2f}, {hi:+.2f}]")
    ax.set_xlabel("spiking − rate trials to criterion (per seed)")
    ax.set_ylabel("seeds")
    ax.set_title("V4 paired difference")
    ax.legend(frameon=True, facecolor="white", edgecolor="none", framealpha=0.9, fontsize=7.5, loc="upper left")


def draw_v6(ax_dir, ax_cells, v6) -> None:
    """(h) Evaluations without a greedy direction per block; (i) action-cell counts at the
    baseline and at the floor or ceiling per block (spiking model)."""
    sio.panel_label(ax_dir, "h")
    sio.panel_label(ax_cells, "i")
    if v6 is None:
        ax_dir.axis("off")
        ax_cells.axis("off")
        return
    x = v6["block_first_trial"]
    for kind in ("rate", "spiking"):
        ax_dir.plot(x, 100 * v6[f"undefined_{kind}"], "o-", ms=3, lw=1.2, color=sio.kind_colour(kind),
                    label=sio.kind_label(kind))
    ax_dir.set_xlabel("first trial of the block")
    ax_dir.set_ylabel("evaluations with aᵒ undefined (%)")
    ax_dir.set_ylim(bottom=0)
    ax_dir.set_title("V6 undefined greedy direction")
    ax_dir.legend(frameon=False)
    ax_cells.plot(x, 100 * v6["at_baseline"], "o-", ms=3, lw=1.2, color=sio.kind_colour("spiking"),
                  label="count = baseline (Q̂_i = 0)")
    ax_cells.plot(x, 100 * v6["floor_or_ceiling"], "s--", ms=3, lw=1.2, color="0.35",
                  label="count at floor or ceiling")
    ax_cells.set_xlabel("first trial of the block")
    ax_cells.set_ylabel("action cells (%)")
    ax_cells.set_ylim(0, 100)
    ax_cells.set_title("V6 spiking read-out")
    ax_cells.legend(frameon=False)


def sigma_ac_deg(model_text: str) -> float:
    """σ_AC (deg) from the model text stored with the file (30° if it cannot be read)."""
    import tomllib

    try:
        return float(tomllib.loads(model_text)["action_cells"]["sigma_ac_deg"])
    except (tomllib.TOMLDecodeError, KeyError, TypeError, ValueError):
        return 30.0


def draw_shape(axs, sh) -> None:
    """(j) V1 credit ratio per step; (k) V1 increment profile vs ²r; (l) V3 bump vs ²r, σ per cue."""
    for ax, label in zip(axs, "jkl"):
        sio.panel_label(ax, label)
    at = sh["attrs"]
    ax = axs[0]
    r = sh["v1/credit_ratio"]
    r = r[np.isfinite(r)]
    ax.hist(r, bins=40, color="#2a8a3e", alpha=0.8, ec="white", lw=0.5)
    ax.axvline(1.0, color="k", lw=0.8, label="calibrated (1)")
    if "v1_credit_ratio_mean" in at:
        ax.axvline(at["v1_credit_ratio_mean"], color="#c0392b", lw=1.4,
                   label=f"mean {at['v1_credit_ratio_mean']:.3f}, s.d. {at.get('v1_credit_ratio_sd', float('nan')):.3f}")
    ax.set_xlabel("credit per step, spiking / rate (η_s·ΣΔc / η·ΣΔp)")
    ax.set_ylabel("steps")
    ax.set_title("V1 credit ratio")
    ax.legend(frameon=False, fontsize=7.5)

    sig = sh["sigma_ac_deg"]
    for ax, (x, y, ylab, title, key) in zip(axs[1:], [
        (sh["v1/profile_offset_deg"], sh["v1/profile_tag"], "increment (peak = 1)", "V1 credit on the ring",
         "v1_profile_width_ratio"),
        (sh["v3/offset_deg"], sh["v3/rate_hz"], "rate (peak = 1)", "V3 bump shape", "v3_sd_ratio"),
    ]):
        order = np.argsort(x)
        x, y = x[order], y[order]
        peak = np.max(y) if np.max(y) > 0 else 1.0
        ax.plot(x, y / peak, "o-", ms=2.5, lw=1.2, color=sio.kind_colour("spiking"), label="spiking")
        fine = np.linspace(-180, 180, 721)
        ax.plot(fine, np.exp(-fine ** 2 / (2 * sig ** 2)), color=sio.kind_colour("rate"), lw=1.2,
                label=f"²r (σ_AC = {sig:g}°)")
        if key in at:
            ax.text(0.02, 0.95, f"s.d. ratio {at[key]:.3f}", transform=ax.transAxes, fontsize=7.5, va="top")
        ax.set_xlim(-120, 120)
        ax.set_xlabel("offset from aˣ (°)")
        ax.set_ylabel(ylab)
        ax.set_title(title)
        ax.legend(frameon=False, fontsize=7.5, loc="upper right")
    ax = axs[2]
    ins = ax.inset_axes([0.1, 0.45, 0.22, 0.3])
    ins.plot(sh["v3/cue_width_deg"], sh["v3/cue_sigma_deg"], "o-", ms=3, color="0.3")
    ins.axhline(sig, color=sio.kind_colour("rate"), lw=0.8)
    ins.set_xlabel("cue width (°)", fontsize=6.5)
    ins.set_ylabel("fitted σ (°)", fontsize=6.5)
    ins.tick_params(labelsize=6)
    if "v3_cue_width_spread" in at:
        ins.set_title(f"spread {at['v3_cue_width_spread']:.2f}", fontsize=6.5)


if __name__ == "__main__":
    raise SystemExit(main())
