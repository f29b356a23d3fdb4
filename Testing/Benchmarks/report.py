"""Write the benchmark report (Markdown tables and matplotlib plots) from results.json."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

NAMES = {"octreeraycast": "OctreeRayCast", "fixedpoint": "VTK FixedPoint", "gpu": "VTK GPU (llvmpipe)"}


def ms(t):
    return f"{1000 * t['median']:.0f} ({1000 * t['min']:.0f}–{1000 * t['max']:.0f})"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def plot_speed_error(results, out):
    rows = results["speed_error"]
    cases = sorted({(r["volume"], r["tf"]) for r in rows})
    fig, axes = plt.subplots(1, len(cases), figsize=(4.2 * len(cases), 3.8), squeeze=False)
    for ax, (volume, tf) in zip(axes[0], cases):
        for renderer, marker in (("octreeraycast", "o"), ("fixedpoint", "s"), ("gpu", "^")):
            pts = sorted((r["time"]["median"], r["psnr"], r["step_voxels"]) for r in rows
                         if r["volume"] == volume and r["tf"] == tf and r["renderer"] == renderer)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, label=NAMES[renderer])
            for t, psnr, step in pts:
                ax.annotate(f"{step:g}", (t, psnr), fontsize=6, xytext=(2, 2), textcoords="offset points")
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("render time, s (median)")
        ax.set_ylabel("PSNR against float64 reference, dB")
        ax.set_title(f"{volume}, {tf}", fontsize=9)
        ax.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "speed_error.png"), dpi=110)
    plt.close(fig)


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
        md.append(f"Re-run on {rerun['date']} at OctreeRayCast {rerun['git']}: {', '.join(rerun['studies'])} "
                  "(the other sections are from the run above).\n")

    md.append("## 1. Speed against error\n")
    md.append("Same volume, camera, transfer function, image size, thread count and sample distance for all "
              "three; errors on the 0–255 scale of the RGB image over black, against a float64 renderer at "
              "1/32 voxel (`Testing/Benchmarks/reference_renderer.py`, numpy/scipy, no shared code). "
              "Step in voxels of the smallest spacing.\n")
    md.append("![speed against error](speed_error.png)\n")
    rows = []
    for r in results["speed_error"]:
        rows.append([r["volume"], r["tf"], r["step_voxels"], NAMES[r["renderer"]], ms(r["time"]),
                     f"{r['psnr']:.1f}", f"{r['rmse']:.2f}", f"{r['max']:.0f}", f"{100 * r['over1']:.2f}",
                     f"{100 * r['over2']:.2f}"])
    md.append(table(["volume", "tf", "step", "renderer", "ms", "PSNR dB", "RMSE", "max", "% >1", "% >2"], rows))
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
    md.append("Ranks run with 1 thread each, cache 20 %, on this 2-core machine: 1 and 2 ranks are real "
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
              f"early termination), 1 thread, step 0.5 voxel: OctreeRayCast {w['ours_samples']:,} samples in "
              f"{ms(w['ours_seconds'])} ms = **{w['ours_samples_per_second'] / 1e6:.1f} M samples/s**; VTK "
              f"FixedPoint {ms(w['fixedpoint_seconds'])} ms for about {w['fixedpoint_estimated_samples']:,.0f} "
              f"samples (one per step along each chord) = **{w['fixedpoint_samples_per_second'] / 1e6:.1f} M "
              f"samples/s**.\n")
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
