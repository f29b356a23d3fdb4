# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""Write the benchmark report (Markdown tables and matplotlib plots) from results.json."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

NAMES = {"octreeraycast": "OctreeRayCast", "octreeraycast-preintegrated": "OctreeRayCast, preintegrated",
         "fixedpoint": "VTK FixedPoint", "gpu": "VTK GPU (llvmpipe)"}


def ms(t):
    return f"{1000 * t['median']:.0f} ({1000 * t['min']:.0f}–{1000 * t['max']:.0f})"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


import math


def ok(passed):
    return "**pass**" if passed else "fail"


def skipped(md, section):
    """Say why a section was skipped (its study could not run here); True if it was."""
    if "skipped" in section:
        md.append(f"Skipped: {section['skipped']}.\n")
        return True
    return False


def time_to_reach(points, psnr):
    """Time our own curve needs to reach `psnr`: points (time, psnr) ordered by step, coarse first;
    linear in PSNR against log time between the two points around it; None if it never does."""
    for i, (t, p) in enumerate(points):
        if p >= psnr:
            if i == 0:
                return t
            t0, p0 = points[i - 1]
            w = (psnr - p0) / (p - p0)
            return math.exp(math.log(t0) + w * (math.log(t) - math.log(t0)))
    return None


def target_tables(results):
    """The speed issue's targets, each with pass/fail, from this run's rows."""
    rows = results["speed_error"]
    md = ["## 0. Targets (the speed issue), from this run\n",
          "Every figure below is from the tables further down, measured in this run.\n"]
    get = {(r["volume"], r["tf"], r["step_voxels"], r["renderer"]): r for r in rows}
    cases = sorted({(r["volume"], r["tf"]) for r in rows})
    steps = sorted({r["step_voxels"] for r in rows if 0.25 <= r["step_voxels"] <= 2.0}, reverse=True)
    same_step = []
    for v, tf in cases:
        for st in steps:
            o, f, g = (get.get((v, tf, st, k)) for k in ("octreeraycast", "fixedpoint", "gpu"))
            if not (o and f and g):
                continue
            rf, rg = f["time"]["median"] / o["time"]["median"], g["time"]["median"] / o["time"]["median"]
            same_step.append([v, tf, st, f"{rf:.2f}", ok(rf >= 3), f"{rg:.1f}", ok(rg >= 10)])
    md.append("**Same step** (2 threads): FixedPoint / ours at least 3, GPU (llvmpipe) / ours at least 10.\n\n")
    md.append(table(["volume", "tf", "step", "FixedPoint / ours", "≥ 3", "GPU / ours", "≥ 10"], same_step))
    same_error = []
    for v, tf in cases:
        ours = sorted(((r["step_voxels"], r["time"]["median"], r["psnr"]) for r in rows
                       if r["volume"] == v and r["tf"] == tf and r["renderer"] == "octreeraycast"), reverse=True)
        curve = [(t, p) for _, t, p in ours]
        for r in sorted((r for r in rows if r["volume"] == v and r["tf"] == tf and r["renderer"] == "fixedpoint"),
                        key=lambda r: -r["step_voxels"]):
            t = time_to_reach(curve, r["psnr"])
            ratio = r["time"]["median"] / t if t else 0.0
            same_error.append([v, tf, r["step_voxels"], f"{r['psnr']:.1f}", f"{1000 * r['time']['median']:.0f}",
                               f"{1000 * t:.0f}" if t else "never", f"{ratio:.2f}", ok(ratio >= 3)])
    md.append("**Same error**: for each FixedPoint point, the time our own curve needs to reach at least its "
              "PSNR (linear in PSNR against log time between our two steps around it); FixedPoint's time over "
              "ours at least 3.\n\n")
    md.append(table(["volume", "tf", "FixedPoint step", "its PSNR dB", "its ms", "ours to reach it, ms",
                     "ratio", "≥ 3"], same_error))
    w = results.get("worst_case")
    if w and "ours_2_threads_samples_per_second" in w:
        scale = w["ours_2_threads_samples_per_second"] / w["ours_samples_per_second"]
        md.append("**Worst case** (uniform opacity, no early termination, CT head, step 0.5 voxel): one thread "
                  f"pinned with `{w['pinned']}` and checked to be one thread ({w['ours_threads']}), instruction "
                  f"set {w['instruction_set']}"
                  + (f"; one thread, two threads and FixedPoint (pinned) in turn, {w['rounds']} rounds over, "
                     "medians of all their frames" if w.get("rounds") else "") + ".\n\n")
        md.append(table(["measure", "value", "target", ""], [
            ["M samples/s, 1 thread", f"{w['ours_samples_per_second'] / 1e6:.1f}", "≥ 120",
             ok(w["ours_samples_per_second"] >= 120e6)],
            ["2 threads / 1 thread", f"{scale:.2f}", "≥ 1.8", ok(scale >= 1.8)],
            ["FixedPoint M samples/s, 1 thread (pinned)", f"{w['fixedpoint_samples_per_second'] / 1e6:.1f}", "", ""]]))
    setup = []
    for r in rows:
        if r["renderer"] != "octreeraycast" or "cold_seconds" not in r or r["step_voxels"] != 0.5:
            continue
        warm = r["time"]["median"]
        cold = r.get("cold_time")
        spread = f" ({1000 * cold['min']:.0f}–{1000 * cold['max']:.0f})" if cold else ""
        setup.append([r["volume"], r["tf"], f"{1000 * r['cold_seconds']:.0f}{spread}", f"{1000 * warm:.0f}",
                      f"{r['cold_seconds'] / warm:.2f}", ok(r["cold_seconds"] <= 1.5 * warm),
                      f"{1000 * r['classification_seconds']:.1f}", f"{r['classification_seconds'] / warm:.3f}",
                      ok(r["classification_seconds"] <= 0.1 * warm)])
    md.append("**Set-up costs** (step 0.5 voxel): the first (cold) render, which builds the octree and "
              "classifies (median and range over the rounds, one cold render a round), against a warm one; classification (tabulating the transfer function and "
              "classifying every node, what a transfer-function change costs) against a warm frame. A camera "
              "change rebuilds nothing (tested: `OctreeEquivalence.ReusesTheOctreeWhenOnlyViewOrTransferFunctionChange`).\n\n")
    md.append(table(["volume", "tf", "cold ms", "warm ms", "cold / warm", "≤ 1.5", "classification ms",
                     "/ frame", "≤ 0.1"], setup))
    before = results.get("speed_error_before")
    if before:
        old = {(r["volume"], r["tf"], r["step_voxels"]): r["psnr"] for r in before["rows"]
               if r["renderer"] == "octreeraycast"}
        acc = []
        for r in rows:
            key = (r["volume"], r["tf"], r["step_voxels"])
            if r["renderer"] == "octreeraycast" and key in old:
                acc.append([*key, f"{old[key]:.2f}", f"{r['psnr']:.2f}", f"{r['psnr'] - old[key]:+.2f}",
                            ok(r["psnr"] >= old[key] - 0.5)])
        md.append(f"**Accuracy**: PSNR against the reference, this run and an earlier one (OctreeRayCast "
                  f"{before['git']}); at most 0.5 dB lower.\n\n")
        md.append(table(["volume", "tf", "step", "PSNR before", "PSNR now", "change", "≥ −0.5"], acc))
    return "\n".join(md)


def plot_speed_error(results, out):
    rows = results["speed_error"]
    cases = sorted({(r["volume"], r["tf"]) for r in rows})
    fig, axes = plt.subplots(1, len(cases), figsize=(4.2 * len(cases), 3.8), squeeze=False)
    for ax, (volume, tf) in zip(axes[0], cases):
        for renderer, marker in (("octreeraycast", "o"), ("octreeraycast-preintegrated", "D"),
                                 ("fixedpoint", "s"), ("gpu", "^")):
            pts = sorted((r["time"]["median"], r["psnr"], r["step_voxels"]) for r in rows
                         if r["volume"] == volume and r["tf"] == tf and r["renderer"] == renderer)
            if not pts:
                continue  # a run from before the preintegrated renderer
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, label=NAMES[renderer])
            for t, psnr, step in pts:
                ax.annotate(f"{step:g}", (t, psnr), fontsize=6, xytext=(2, 2), textcoords="offset points")
        bounded = sorted((r["time"]["median"], r["psnr"], r["value"]) for r in results.get("error_bound", [])
                         if r["volume"] == volume and r["tf"] == tf and r["kind"] == "max_error")
        if bounded:
            ax.plot([p[0] for p in bounded], [p[1] for p in bounded], marker="*", linestyle="--",
                    label="OctreeRayCast, --max-error E")
            for t, psnr, e in bounded:
                ax.annotate(f"E={e:g}", (t, psnr), fontsize=6, xytext=(2, -7), textcoords="offset points")
        time_axes(ax, "PSNR against float64 reference, dB", f"{volume}, {tf}")
    save_panels(fig, axes, os.path.join(out, "speed_error.png"))


def time_axes(ax, ylabel, title):
    """One panel of a speed plot: median render time on a log axis, against `ylabel`."""
    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("render time, s (median)")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)


def save_panels(fig, axes, path):
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def largest_step(uniform, p999, largest):
    """The largest uniform step whose 99.9th percentile and maximum error are at most these."""
    reaching = [u for u in uniform if u["p999"] <= p999 and u["max"] <= largest]
    return max(reaching, key=lambda u: u["value"]) if reaching else None


def error_bound_section(results, out):
    """Section 1b: --max-error E against uniform steps, the bound and whether it pays."""
    rows = results["error_bound"]
    md = ["## 1b. Rendering to an error bound (`--max-error E`)\n",
          "Each octree leaf at its own step (`orc::NodeSteps`). Errors here are of the float RGBA result, "
          "every channel on the 0–1 scale, against the same float64 reference as section 1. The bound: "
          "99.9 % of the channels within E and none beyond 2E. It is compared with the uniform steps of "
          "this caster measured just before on the same scene: the largest step that meets the same bound "
          "(99.9th percentile at most E, maximum at most 2E: what a user asking for E needs, found here "
          "with the reference in hand), and the largest whose 99.9th percentile and maximum are no larger "
          "than those E reached. It pays if it is faster than the first.\n"]
    table_rows = []
    cases = sorted({(r["volume"], r["tf"]) for r in rows})
    for v, tf in cases:
        uniform = [r for r in rows if r["volume"] == v and r["tf"] == tf and r["kind"] == "step"]
        for r in sorted((r for r in rows if r["volume"] == v and r["tf"] == tf and r["kind"] == "max_error"),
                        key=lambda r: -r["value"]):
            holds = r["within"] >= 0.999 and r["beyond_2e"] == 0
            peer = largest_step(uniform, r["value"], 2 * r["value"])
            measured = largest_step(uniform, r["p999"], r["max"])
            pays = peer is not None and r["time"]["median"] < peer["time"]["median"]
            table_rows.append([v, tf, f"{r['value']:g}", ms(r["time"]), f"{r['samples']:,}",
                               f"{r['segments'] / max(r['rays'], 1):.2f}", f"{100 * r['within']:.3f}",
                               r["beyond_2e"], f"{r['p999']:.4f}", f"{r['max']:.4f}", ok(holds),
                               f"{peer['value']:g}" if peer else "none measured",
                               ms(peer["time"]) if peer else "", f"{peer['samples']:,}" if peer else "",
                               ok(pays), f"{measured['value']:g}" if measured else "none measured",
                               ms(measured["time"]) if measured else ""])
    md.append(table(["volume", "tf", "E", "ms", "samples", "segments / ray", "% within E", "beyond 2E",
                     "99.9th pct", "max", "bound holds", "same-bound step", "its ms", "its samples", "pays",
                     "same-error step", "its ms"], table_rows))
    uniform_rows = [[r["volume"], r["tf"], f"{r['value']:g}", ms(r["time"]), f"{r['samples']:,}",
                     f"{r['p999']:.4f}", f"{r['max']:.4f}"] for r in rows if r["kind"] == "step"]
    md.append("The uniform steps it is compared with (voxels):\n")
    md.append(table(["volume", "tf", "step", "ms", "samples", "99.9th pct", "max"], uniform_rows))
    fig, axes = plt.subplots(1, len(cases), figsize=(4.2 * len(cases), 3.6), squeeze=False)
    for ax, (v, tf) in zip(axes[0], cases):
        for kind, marker, label in (("step", "o", "uniform step (voxels)"), ("max_error", "*", "--max-error E")):
            pts = sorted((r["time"]["median"], r["max"], r["value"]) for r in rows
                         if r["volume"] == v and r["tf"] == tf and r["kind"] == kind)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, label=label)
            for t, e, value in pts:
                ax.annotate(f"{value:g}", (t, e), fontsize=6, xytext=(2, 2), textcoords="offset points")
        time_axes(ax, "largest channel error, 0–1", f"{v}, {tf}")
        ax.set_yscale("log")
    save_panels(fig, axes, os.path.join(out, "error_bound.png"))
    md.append("![error bound against uniform steps](error_bound.png)\n")
    return "\n".join(md)


def plot_lines(path, xlabel, ylabel, series, logx=False):
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for label, xs, ys in series:
        ax.plot(xs, ys, marker="o", label=label)
    if logx:
        ax.set_xscale("log", base=2)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write(results, out):
    s = results["settings"]
    m = results["machine"]
    md = ["# Benchmarks\n",
          f"Measured {m['date']} on {m['cpu']} ({m['cores']} cores), kernel {m['kernel']}; "
          f"OctreeRayCast {m['git']} against Debian VTK {m['debian_vtk']}; peers from the PyPI `vtk` "
          f"wheel {m['peer_vtk']} with {m['opengl']}; {m['open_mpi']}. Image {s['image'][0]}×{s['image'][1]}, "
          f"{s['threads']} threads unless said, every time the median (min–max) of {s['repeats']} warm renders "
          f"in ms. Whole run {results['seconds'] / 60:.0f} min{' (quick mode: sizes and counts cut down, proves the harness only)' if s['quick'] else ''}.\n",
          "Regenerate with `scripts/benchmark.sh` (see the README). The machine is shared and noisy: compare "
          "ratios within one run, not times across runs.\n"]
    for rerun in results.get("rerun", []):
        cpu = f" on {rerun['cpu']}" if "cpu" in rerun else ""
        md.append(f"Re-run on {rerun['date']}{cpu} at OctreeRayCast {rerun['git']}: {', '.join(rerun['studies'])} "
                  "(the other sections are from the run above).\n")

    md.append(target_tables(results))
    md.append("## 1. Speed against error\n")
    md.append("Same volume, camera, transfer function, image size, thread count and sample distance for all "
              "three; errors on the 0–255 scale of the RGB image over black, against a float64 renderer at "
              "1/32 voxel (`Testing/Benchmarks/reference_renderer.py`, numpy/scipy, no shared code). "
              "Step in voxels of the smallest spacing. \"Preintegrated\" is OctreeRayCast with "
              "`--preintegrate` (each interval integrated from the scalars at its ends); the targets use "
              "point sampling.\n")
    rounds = max((r.get("rounds", 1) for r in results["speed_error"]), default=1)
    if rounds > 1:
        n = results["speed_error"][0]["time"]["n"]
        md.append(f"Each case's four renderers ran in turn, {rounds} times over with {n // rounds} warm renders "
                  f"each, so that their times sample the same minutes of this machine: a row's time is the "
                  f"median (min–max) of its {n}.\n")
    md.append("![speed against error](speed_error.png)\n")
    rows = []
    for r in results["speed_error"]:
        cold = f"{1000 * r['cold_seconds']:.0f}" if "cold_seconds" in r else ""
        rows.append([r["volume"], r["tf"], r["step_voxels"], NAMES[r["renderer"]], ms(r["time"]), cold,
                     f"{r['psnr']:.1f}", f"{r['rmse']:.2f}", f"{r['max']:.0f}", f"{100 * r['over1']:.2f}",
                     f"{100 * r['over2']:.2f}"])
    md.append(table(["volume", "tf", "step", "renderer", "warm ms", "cold ms", "PSNR dB", "RMSE", "max", "% >1",
                     "% >2"], rows))
    ratios = []
    for r in results["speed_error"]:
        if r["renderer"] != "octreeraycast":
            continue
        peers = {p["renderer"]: p for p in results["speed_error"] if p["volume"] == r["volume"]
                 and p["tf"] == r["tf"] and p["step_voxels"] == r["step_voxels"]}
        ratios.append([r["volume"], r["tf"], r["step_voxels"],
                       f"{peers['fixedpoint']['time']['median'] / r['time']['median']:.2f}",
                       f"{peers['gpu']['time']['median'] / r['time']['median']:.2f}"])
    md.append("Speed ratio (peer time / OctreeRayCast time, > 1: OctreeRayCast faster) at equal step:\n")
    md.append(table(["volume", "tf", "step", "FixedPoint / ours", "GPU / ours"], ratios))

    if results.get("error_bound"):
        md.append(error_bound_section(results, out))

    md.append("## 2. The paper's Table 1: octree leaf size\n")
    vols = sorted({r["volume"] for r in results["leaf_sizes"]})
    rows = []
    for r in results["leaf_sizes"]:
        rows.append([r["volume"], r["leaf"] or "off", ms(r["time"]), f"{r['samples']:,}", f"{r['skipped']:,}",
                     r["octree_nodes"], f"{1000 * r['octree_build_seconds']:.1f}"])
    md.append(table(["volume", "K", "ms", "samples", "transparent nodes skipped", "nodes", "build ms"], rows))
    plot_lines(os.path.join(out, "leaf_sizes.png"), "leaf size K (off plotted at 512)", "render time, ms",
               [(v, [r["leaf"] or 512 for r in results["leaf_sizes"] if r["volume"] == v],
                 [1000 * r["time"]["median"] for r in results["leaf_sizes"] if r["volume"] == v]) for v in vols],
               logx=True)
    md.append("![leaf sizes](leaf_sizes.png)\n")

    md.append("## 3. The paper's Tables 2 and 3: ranks\n")
    rounds = next(iter(results["ranks"].values()))[0].get("rounds")
    md.append("Ranks run with 1 thread each, cache 20 %, host sharing off (bricks move by message, as in the "
              "paper), on this 2-core machine" +
              (f", every rank count in turn, {rounds} rounds over (each count's row is its round of least CPU, "
               "the least disturbed, as this machine's slowdowns only add; its time the median of all its warm "
               "frames)" if rounds else "") + ": 1 and 2 ranks are real "
              "speed-ups; beyond 2 the ranks share the cores, so the wall time shows contention and the work "
              "counts are the result. **Derived** speed-up = busy(1) / max busy time of a rank, both from the "
              "first (cold) render (what N cores would give if only the work mattered; waits for bricks and "
              "steals not included).\n")
    for v, rows_ in results["ranks"].items():
        t1, b1 = rows_[0]["time"]["median"], rows_[0]["busy_max"]
        rows = []
        for r in rows_:
            rows.append([r["ranks"], ms(r["time"]), f"{t1 / r['time']['median']:.2f}", f"{b1 / r['busy_max']:.2f}",
                         f"{r['imbalance']:.2f}", " / ".join(f"{x / 1e6:.2f}" for x in r["samples_per_rank"]),
                         int(r["steals"]), f"{r['bytes_received'] / 1e6:.1f}", f"{1000 * r['idle_mean']:.0f}"])
        md.append(f"**{v}**\n\n")
        md.append(table(["ranks", "ms", "real speed-up", "derived speed-up", "imbalance (max/mean busy)",
                         "M samples per rank", "steals", "MB received", "mean idle ms"], rows))
    warm = all(r.get("cpu_warm") for rows_ in results["ranks"].values() for r in rows_[1:])
    md.append("**Work and balance** (the distributed issue's targets), from "
              f"{'the last warm frame of each run' if warm else 'the same cold renders'}: each rank's "
              "CPU time in its loop over the shared buffer (the process CPU clock: march, finding bricks, serving "
              "others, the rest waiting), summed over the ranks; one rank's is its march. Inflation = the sum / "
              "one rank's (target ≤ 1.10 at 2, 4 and 8 ranks), imbalance = max / mean over the ranks (≤ 1.05), "
              "efficiency = 1 / (inflation × imbalance) (≥ 0.85 at 8 ranks). Beyond 2 ranks the ranks share "
              "this machine's 2 cores, which inflates the waiting.\n\n")
    for v, rows_ in results["ranks"].items():
        if "cpu_sum" not in rows_[0]:
            continue
        one = rows_[0]["cpu_sum"]
        rows = []
        for r in rows_:
            inflation = r["cpu_sum"] / one
            efficiency = 1.0 / (inflation * r["cpu_imbalance"])
            target = r["ranks"] in (2, 4, 8)
            rows.append([r["ranks"], f"{1000 * r['cpu_sum']:.0f}",
                         " / ".join(f"{1000 * r[f'{part}_sum']:.0f}" for part in ("march", "planning", "serving",
                                                                                 "waiting")),
                         f"{inflation:.2f}", ok(inflation <= 1.10) if target else "",
                         f"{r['cpu_imbalance']:.2f}", ok(r["cpu_imbalance"] <= 1.05) if target else "",
                         f"{efficiency:.2f}", ok(efficiency >= 0.85) if r["ranks"] == 8 else ""])
        md.append(f"**{v}**\n\n")
        md.append(table(["ranks", "CPU ms, all ranks", "march / bricks / serving / waiting ms", "inflation",
                         "≤ 1.10", "imbalance", "≤ 1.05", "efficiency", "≥ 0.85 (8 ranks)"], rows))
    plot_lines(os.path.join(out, "ranks.png"), "ranks", "speed-up",
               [(f"{v} real", [r["ranks"] for r in rows_], [rows_[0]["time"]["median"] / r["time"]["median"] for r in rows_])
                for v, rows_ in results["ranks"].items()] +
               [(f"{v} derived", [r["ranks"] for r in rows_], [rows_[0]["busy_max"] / r["busy_max"] for r in rows_])
                for v, rows_ in results["ranks"].items()])
    md.append("![ranks](ranks.png)\n")

    md.append("## 4. The paper's Tables 4 and 5: cache size and leaf size against data moved\n")
    md.append("One cold render (the first: every cache starts empty), bricks of 16³ cells, 8 ranks "
              "(2 in quick mode). Time: that render's march.\n")
    rows = [[f"{100 * r['fraction']:.0f} %", f"{r['bytes_received'] / 1e6:.1f}", int(r["cache_misses"]),
             int(r["cache_hits"]), int(r["faulted_tasks"]), f"{1000 * r['march_seconds']:.0f}"]
            for r in results["cache"]]
    md.append("**Table 4 (CT head): cache size**\n\n")
    md.append(table(["cache / data", "MB moved", "misses", "hits", "tasks marched faulting", "ms"], rows))
    rows = [[r["leaf"] or "off", f"{r['bytes_received'] / 1e6:.1f}", int(r["cache_misses"]),
             f"{1000 * r['march_seconds']:.0f}"] for r in results["cache_leaf"]]
    md.append("**Table 5 (CT chest): leaf size at a 10 % cache**\n\n")
    md.append(table(["K", "MB moved", "misses", "ms"], rows))
    plot_lines(os.path.join(out, "cache.png"), "cache / data", "MB moved",
               [("CT head", [r["fraction"] for r in results["cache"]],
                 [r["bytes_received"] / 1e6 for r in results["cache"]])])
    md.append("![cache](cache.png)\n")

    md.append("## 5. Pixel order and schedules\n")
    rows = [[r["traversal"], f"{r['bytes_received'] / 1e6:.1f}", int(r["cache_misses"]), int(r["cache_hits"]),
             f"{1000 * r['march_seconds']:.0f}"] for r in results["traversal"]]
    md.append("**Hilbert against scan lines** (CT head, 10 % cache, cold render)\n\n")
    md.append(table(["order", "MB moved", "misses", "hits", "ms"], rows))
    rows = [[r["schedule"], ms(r["time"]), f"{r['imbalance']:.2f}", int(r["steals"]), int(r["tasks_stolen"]),
             f"{1000 * r['idle_mean']:.0f}"] for r in results["schedules"]]
    md.append("**Schedules** (CT head, 20 % cache)\n\n")
    md.append(table(["schedule", "ms", "imbalance", "steals", "tasks stolen", "mean idle ms"], rows))

    w = results["worst_case"]
    md.append("## 6. Worst case: nothing to skip\n")
    md.append(f"Uniform opacity {0.002} over the whole scalar range of the CT head (no transparent node, no "
              f"early termination), 1 thread pinned to one core (both, in turn over the rounds), step 0.5 voxel: OctreeRayCast {w['ours_samples']:,} samples in "
              f"{ms(w['ours_seconds'])} ms = **{w['ours_samples_per_second'] / 1e6:.1f} M samples/s**; VTK "
              f"FixedPoint {ms(w['fixedpoint_seconds'])} ms for about {w['fixedpoint_estimated_samples']:,.0f} "
              f"samples (one per step along each chord) = **{w['fixedpoint_samples_per_second'] / 1e6:.1f} M "
              f"samples/s**.\n")
    if results.get("shading"):
        md.append("## 6b. Shading\n")
        md.append("The bone transfer function lit with VTK's default coefficients (ambient 0.1, diffuse 0.7, "
                  "specular 0.2, power 10) under each renderer's headlight, against the same render flat; the "
                  "models differ in detail (this caster's is stated in `Filters/orcShading.h`), so only times "
                  "are compared. Target (the shading issue): ours shaded / ours flat at most 1.6.\n\n")
        rows = []
        for r in results["shading"]:
            cost = r["ours_shaded"]["median"] / r["ours_flat"]["median"]
            rows.append([r["volume"], r["tf"], r["step_voxels"], ms(r["ours_flat"]), ms(r["ours_shaded"]),
                         f"{cost:.2f}", ok(cost <= 1.6), ms(r["fixedpoint_shaded"]),
                         f"{r['fixedpoint_shaded']['median'] / r['ours_shaded']['median']:.2f}",
                         ms(r["gpu_shaded"]), f"{r['gpu_shaded']['median'] / r['ours_shaded']['median']:.2f}",
                         f"{r['fixedpoint_shaded']['median'] / r['fixedpoint_flat']['median']:.2f}",
                         f"{r['gpu_shaded']['median'] / r['gpu_flat']['median']:.2f}"])
        md.append(table(["volume", "tf", "step", "ours flat ms", "ours shaded ms", "shaded / flat", "≤ 1.6",
                         "FixedPoint shaded ms", "FixedPoint / ours", "GPU shaded ms", "GPU / ours",
                         "FixedPoint shaded / flat", "GPU shaded / flat"], rows))
        names = sorted({r["volume"] for r in results["shading"]})
        md.append("Shaded at step 0.5 voxel: ours, FixedPoint, GPU\n\n" + "\n\n".join(
            " ".join(f"![{k}](images/{v}-bone-shaded-{k}.png)" for k in ("ours", "fixedpoint", "gpu"))
            for v in names) + "\n")
    net = results.get("network")
    if net:
        md.append("## 6c. An emulated cluster network\n")
        if not skipped(md, net):
            alone = net["one_rank_two_threads"]
            md.append("2 ranks of one thread (`--bind-to core`) on the CT head, bone, step 0.5 voxel, over Open "
                      "MPI's TCP transport on a loopback limited by `tc tbf` (`scripts/emulated-cluster.sh`), "
                      "beside the same over shared memory; against 1 rank of 2 threads (`taskset -c 0,1`): "
                      f"{ms(alone)} ms warm" +
                      ((f", run in turn with each row, {net['rows'][0]['rounds']} rounds over (the order "
                        "flipped every other round), whose ratio is to those runs (the 1 × 2 column; the "
                        "times are the medians of all the rounds' warm frames, the first frame's the median "
                        "of the rounds')" if net["rows"][0].get("rounds")
                        else ", run again after each row, whose ratio is to that run (the 1 × 2 column)")
                       if all("one_rank_two_threads" in r for r in net["rows"]) else "") +
                      ". Warm frames reuse each rank's cache of remote bricks. Host sharing "
                      "is off (bricks move by message), but in the last row, where the two ranks of this host "
                      "read each other's bricks from their shared window. Target (the distributed issue): over "
                      "1 Gbit/s, warm frames within 1.5× of 1 × 2.\n\n")
            rows = []
            own = all("one_rank_two_threads" in r for r in net["rows"])
            for r in net["rows"]:
                reference = r["one_rank_two_threads"] if own else alone
                ratio = r["time"]["median"] / reference["median"]
                warm_share = r["warm_bytes_received"] / r["bytes_received"] if r["bytes_received"] else 0.0
                rows.append([r["link"], f"{r['cache']:.0%}", f"{1000 * r['first_render_seconds']:.0f}", ms(r["time"])] +
                            ([ms(reference)] if own else []) +
                            [f"{ratio:.2f}", ok(ratio <= 1.5) if r["link"] == "1gbit" else "",
                             f"{r['bytes_received'] / 1e6:.1f}", f"{r['warm_bytes_received'] / 1e6:.1f}",
                             f"{warm_share:.2f}", ok(warm_share <= 0.1),
                             f"{r['warm_cache_hits']:.0f} / {r['warm_cache_misses']:.0f}"])
            md.append(table(["link", "cache", "first render ms", "warm ms"] + (["1 × 2 ms"] if own else []) +
                            ["warm / (1 × 2)", "≤ 1.5 (1 Gbit/s)",
                             "MB received, first frame", "MB a warm frame", "warm / first", "≤ 0.1",
                             "warm cache hits / misses"], rows))
    tables = results.get("network_tables")
    if tables:
        md.append("## 6c′. The paper's Tables 2–4 over the emulated network\n")
        if not skipped(md, tables):
            volume_mb = tables["volume_bytes"] / 1e6
            md.append("The CT head, bone, step 0.5 voxel, one thread a rank, host sharing off, over Open MPI's TCP "
                      "transport on a loopback limited by `tc tbf` (`scripts/emulated-cluster.sh`; 1 rank runs "
                      "alone, with nothing to move); 2 cores in all, so beyond 2 ranks the times also show the "
                      "ranks sharing them, while the bytes do not depend on it. First frame: empty caches; "
                      f"warm: the 3 frames after it, median. The volume is {volume_mb:.1f} MB.\n\n")
            md.append("**Ranks over 1 Gbit/s, cache 20 % (Tables 2 and 3)**\n\n")
            base = tables["ranks"][0]
            rows = [[r["ranks"], f"{1000 * r['first_render_seconds']:.0f}", ms(r["time"]),
                     f"{base['time']['median'] / r['time']['median']:.2f}",
                     f"{r['bytes_received'] / 1e6:.1f}", f"{r['bytes_received'] / tables['volume_bytes']:.2f}",
                     f"{r['warm_bytes_received'] / 1e6:.1f}"] for r in tables["ranks"]]
            md.append(table(["ranks", "first frame ms", "warm ms", "warm speed-up", "MB received, first frame",
                             "first frame / volume", "MB a warm frame"], rows))
            md.append("**Cache size over 100 Mbit/s (Table 4)**\n\n")
            rows = [[f"{r['cache']:.0%}", r["ranks"], f"{1000 * r['first_render_seconds']:.0f}", ms(r["time"]),
                     f"{r['bytes_received'] / 1e6:.1f}", f"{r['warm_bytes_received'] / 1e6:.1f}"]
                    for r in tables["cache"]]
            md.append(table(["cache / volume", "ranks", "first frame ms", "warm ms", "MB received, first frame",
                             "MB a warm frame"], rows))
    path = results.get("camera_path")
    if path:
        md.append("## 6d. A camera path on 4 ranks\n")
        md.append(f"The CT head, bone, step 0.5 voxel, {path[0]['frames']} frames turning {path[0]['degrees']:.0f}° "
                  "about the view up (`orc-render --orbit`), 4 ranks of one thread on this machine's 2 cores "
                  "(so times show contention; bytes do not depend on it), host sharing off. The first frame "
                  "starts with empty "
                  "caches; the others keep them. Target (the distributed issue): a warm frame moves at most "
                  "10 % of the first frame's bytes.\n\n")
        rows = []
        for r in path:
            share = r["warm_bytes_median"] / r["first_bytes"] if r["first_bytes"] else 0.0
            rows.append([r["schedule"], f"{r['cache']:.0%}", f"{r['first_bytes'] / 1e6:.1f}",
                         f"{r['warm_bytes_median'] / 1e6:.2f}", f"{r['warm_bytes_max'] / 1e6:.2f}", f"{share:.2f}",
                         ok(share <= 0.1), f"{r['warm_hit_rate']:.2f}", f"{1000 * r['first_seconds']:.0f}", ms(r["warm"])])
        md.append(table(["schedule", "cache", "first frame MB", "warm frame MB (median)", "warm frame MB (max)",
                         "median / first", "≤ 0.1", "warm hit rate", "first frame ms", "warm frame ms"], rows))
    memory = results.get("memory")
    if memory:
        md.append("## 6e. Memory on 4 ranks\n")
        mb = memory["volume_bytes"] / 1e6
        dims = " × ".join(str(d) for d in memory["dimensions"])
        md.append(f"The {memory['volume']} ({dims} int16, {mb:.0f} MB; no package ships a volume this "
                  "large), bone, step 0.5 voxel, one thread per rank, `--repeat 2`; each rank's peak resident "
                  "memory (`peak_resident_bytes`, VmHWM) against its baseline (`baseline_resident_bytes`: "
                  "MPI started, nothing read). Target (the distributed issue): at 4 ranks with a "
                  f"{memory['cache_fraction']:.0%} cache, peak ≤ baseline + 1.5 × the rank's quarter "
                  f"({mb / 4:.1f} MB) + the cache + 24 MB. With host sharing on, the window's pages count in "
                  "the resident memory of every rank that reads them, so its peaks overstate what the host "
                  "holds; `proportional_resident_bytes` (Linux PSS, after the last frame: each shared page "
                  "split among the ranks that map it, the window's and the libraries' alike) adds up over the "
                  "ranks to what the host holds for them.\n\n")
        rows = []
        for r in memory["rows"]:
            for p in r["per_rank"]:
                grown = (p["peak_resident_bytes"] - p["baseline_resident_bytes"]) / 1e6
                limit = 1.5 * mb / memory["ranks"] + r["cache_budget_bytes"] / 1e6 + 24 if r["ranks"] > 1 else None
                pss = p.get("proportional_resident_bytes")
                rows.append([r["label"], str(p["rank"]), f"{p['baseline_resident_bytes'] / 1e6:.1f}",
                             f"{p['peak_resident_bytes'] / 1e6:.1f}", f"{pss / 1e6:.1f}" if pss else "",
                             f"{grown:.1f}",
                             f"{p['own_brick_bytes'] / 1e6:.1f}", f"{p['peak_cache_bytes'] / 1e6:.1f}",
                             f"{limit:.1f}" if limit else "", ok(grown <= limit) if limit else ""])
        md.append(table(["run", "rank", "baseline MB", "peak MB", "share after, MB (PSS)", "peak − baseline MB",
                         "own bricks MB",
                         "cache peak MB", "target MB", ""], rows))
    paraview = results.get("paraview")
    if paraview:
        md.append("## 6f. ParaView's own Volume representation as a peer\n")
        if not skipped(md, paraview):
            md.append(f"pvbatch (ParaView 5.11) on 1 and 2 ranks, 2 cores in all (1 rank of 2 threads, 2 ranks of 1, "
                      f"`--bind-to core`), under Xvfb; the {paraview['tf']} transfer function, the same camera, "
                      f"{paraview['frames']} frames, each turned {paraview['degrees']:.0f}° about the view up so that "
                      "each is rendered anew. ParaView's \"Volume\" is its smart volume mapper (here the GPU ray "
                      "caster on llvmpipe) and, on 2 ranks, each rank's piece composited sort-last by IceT; "
                      "\"Octree Ray Cast Volume\" is this plugin's representation; orc-render the command line "
                      "(`--orbit`). Each at its default sample distance. Warm: the frames after the first, "
                      "median (min–max).\n\n")
            rows = []
            base = {}
            for r in paraview["rows"]:
                if r["renderer"] == "pvbatch, Volume":
                    base[(r["volume"], r["ranks"])] = r["warm"]["median"]
            for r in paraview["rows"]:
                stock = base.get((r["volume"], r["ranks"]))
                rows.append([r["volume"], r["renderer"], f"{r['ranks']} × {r['threads']}",
                             f"{1000 * r['first_seconds']:.0f}", ms(r["warm"]),
                             f"{stock / r['warm']['median']:.2f}" if stock else ""])
            md.append(table(["volume", "renderer", "ranks × threads", "first frame ms", "warm frame ms",
                             "ParaView Volume / this"], rows))
    md.append("## Images (step 0.5 voxel)\n")
    for r in sorted({(r["volume"], r["tf"]) for r in results["speed_error"]}):
        name = f"{r[0]}-{r[1]}"
        md.append(f"{name}: ours, FixedPoint, GPU" + (", reference" if not s["quick"] else "") + "\n\n")
        md.append(" ".join(f"![{k}](images/{name}-{k}.png)" for k in
                           (["ours", "fixedpoint", "gpu"] + ([] if s["quick"] else ["reference"]))) + "\n")
    reading = os.path.join(out, "reading.md")  # written by hand from a full run; kept across runs
    md.append("## 7. Reading the results against the paper's\n")
    if os.path.exists(reading):
        with open(reading) as f:
            md.append(f.read())
    else:
        md.append("(No reading written for this run.)\n")
    plot_speed_error(results, out)
    with open(os.path.join(out, "README.md"), "w") as f:
        f.write("\n".join(md))
