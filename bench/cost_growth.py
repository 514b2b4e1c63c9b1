#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
#
# cost_growth.py — frame time against triangle count (procedural sphere, 1k..10M at
# 1920x1080) and against resolution (960x540..3840x2160, a fixed ~1M-triangle sphere) for
# Tessera, llvmpipe and the Embree reference, with the memory-bandwidth floor. Drives
# build-*/bin/peer_compare; writes bench/results/cost_growth.{json,md,png}. Benches never
# assert: a failed point is reported and left out, the exit status stays 0 unless nothing ran.
"""Cost-growth sweep over peer_compare. Run with Debian's /usr/bin/python3 (matplotlib)."""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)

FULL_TRIANGLES = [1_000, 10_000, 100_000, 1_000_000, 10_000_000]
FULL_RESOLUTIONS = [(960, 540), (1280, 720), (1920, 1080), (2560, 1440), (3840, 2160)]
FULL_TRIANGLE_SIZE = (1920, 1080)
FULL_RESOLUTION_SCENE = "builtin:sphere:1000000"
# Quick mode: CI-sized, a few seconds per point.
QUICK_TRIANGLES = [1_000, 10_000, 100_000]
QUICK_RESOLUTIONS = [(480, 270), (960, 540)]
QUICK_TRIANGLE_SIZE = (960, 540)
QUICK_RESOLUTION_SCENE = "builtin:sphere:100000"
SANITIZER_TRIANGLE_CAP = 1_000_000  # never the 10M point under sanitizers

README_BEGIN = "<!-- cost-growth:begin -->"
README_END = "<!-- cost-growth:end -->"


def find_executable(explicit):
    if explicit:
        return explicit
    # The most recently built of the usual trees: a stale build-peer/ beside a fresh build/
    # would otherwise measure old code without a word.
    found = [os.path.join(REPO, build, "bin", "peer_compare") for build in ("build-peer", "build", "build-release")]
    found = [exe for exe in found if os.access(exe, os.X_OK)]
    if not found:
        sys.exit("cost_growth.py: no peer_compare found; build it (see bench/README.md) or pass --exe")
    exe = max(found, key=os.path.getmtime)
    print(f"cost_growth.py: using {os.path.relpath(exe, REPO)}", file=sys.stderr)
    return exe


def sanitized_build(exe):
    """True when the CMake cache next to the executable names sanitizers."""
    cache = os.path.join(os.path.dirname(os.path.dirname(exe)), "CMakeCache.txt")
    try:
        with open(cache, encoding="utf-8") as f:
            m = re.search(r"^TESSERA_SANITIZE:\w+=(.*)$", f.read(), re.M)
            return bool(m and m.group(1).strip())
    except OSError:
        return False


def run_peer_compare(exe, scenes, width, height, args):
    """One peer_compare run over `scenes` at one size; returns its JSON or None."""
    with tempfile.TemporaryDirectory(prefix="tessera-cost-") as tmp:
        out = os.path.join(tmp, "run.json")
        cmd = [exe, *scenes, "--width", str(width), "--height", str(height),
               "--frames", str(args.frames), "--json", out]
        if args.threads:
            cmd += ["--threads", str(args.threads)]
        if not args.check:
            cmd.append("--no-check")
        print("$ " + " ".join(cmd), flush=True)
        t0 = time.time()
        proc = subprocess.run(cmd, check=False)
        print(f"  ({time.time() - t0:.0f} s)", flush=True)
        if proc.returncode != 0 or not os.path.exists(out):
            print(f"cost_growth.py: peer_compare failed (exit {proc.returncode}); point left out",
                  file=sys.stderr)
            return None
        with open(out, encoding="utf-8") as f:
            return json.load(f)


def point(run, scene):
    """Flattens one scene of a peer_compare JSON into the sweep's row."""
    def ms(peer):
        p = scene.get(peer)
        return p["frame_ms_median"] if p else None
    return {
        "scene": scene["scene"],
        "triangles": scene["triangles"],
        "width": scene["width"],
        "height": scene["height"],
        "pixels": scene["width"] * scene["height"],
        "threads": run["threads"],
        "lp_num_threads": run["lp_num_threads"],
        "tessera_ms": ms("tessera"),
        "llvmpipe_ms": ms("llvmpipe"),
        "embree_ms": ms("embree"),
        "embree_build_ms": scene["embree"]["build_ms"] if scene.get("embree") else None,
        "floor_ms": run["bandwidth_floor"]["ms"],
        "load_average": run.get("load_average_at_start"),
    }


def sweep(args, exe):
    quick = args.quick
    triangles = QUICK_TRIANGLES if quick else FULL_TRIANGLES
    if sanitized_build(exe):
        print("cost_growth.py: sanitizer build: no point above "
              f"{SANITIZER_TRIANGLE_CAP} triangles", file=sys.stderr)
        triangles = [n for n in triangles if n <= SANITIZER_TRIANGLE_CAP]
    tw, th = QUICK_TRIANGLE_SIZE if quick else FULL_TRIANGLE_SIZE
    resolutions = QUICK_RESOLUTIONS if quick else FULL_RESOLUTIONS
    res_scene = QUICK_RESOLUTION_SCENE if quick else FULL_RESOLUTION_SCENE

    result = {"quick": quick, "cpu": None, "gl_renderer": None, "triangles": [], "resolution": []}
    # Triangle sweep: one run per count (a failure then costs one point, not the sweep).
    for n in triangles:
        run = run_peer_compare(exe, [f"builtin:sphere:{n}"], tw, th, args)
        if run:
            result["cpu"], result["gl_renderer"] = run["cpu"], run["gl_renderer"] or result["gl_renderer"]
            result["triangles"].extend(point(run, s) for s in run["scenes"])
    for w, h in resolutions:
        run = run_peer_compare(exe, [res_scene], w, h, args)
        if run:
            result["cpu"], result["gl_renderer"] = run["cpu"], run["gl_renderer"] or result["gl_renderer"]
            result["resolution"].extend(point(run, s) for s in run["scenes"])
    return result


def fmt(v, digits=2):
    return "-" if v is None else f"{v:.{digits}f}"


def ratio(a, b):
    return "-" if a is None or not b else f"{a / b:.2f}"


def markdown(result):
    rows = []
    threads = next((p["threads"] for p in result["triangles"] + result["resolution"]), "?")
    lp = next((p["lp_num_threads"] for p in result["triangles"] + result["resolution"]), "?")
    rows.append(f"CPU: {result['cpu']}; {threads} thread(s) (oneTBB cap; llvmpipe LP_NUM_THREADS={lp}); "
                f"llvmpipe: {result['gl_renderer']}; median frame ms"
                + (" (quick mode)" if result["quick"] else "") + ".")
    loads = [p["load_average"] for p in result["triangles"] + result["resolution"] if p.get("load_average") is not None]
    if loads:
        rows.append(f"Load average at the start of the runs: {min(loads):.1f} to {max(loads):.1f} "
                    "(a shared machine: see the fairness caveats).")
    rows.append("")
    head = ("| {} | Tessera | llvmpipe | Embree | Embree build | floor | T/llvmpipe | T/Embree |\n"
            "|---:|---:|---:|---:|---:|---:|---:|---:|")
    if result["triangles"]:
        p0 = result["triangles"][0]
        rows.append(f"Against triangle count (procedural sphere, {p0['width']}x{p0['height']}):")
        rows.append("")
        rows.append(head.format("triangles"))
        for p in result["triangles"]:
            rows.append(f"| {p['triangles']:,} | {fmt(p['tessera_ms'])} | {fmt(p['llvmpipe_ms'])} | "
                        f"{fmt(p['embree_ms'])} | {fmt(p['embree_build_ms'], 1)} | {fmt(p['floor_ms'])} | "
                        f"{ratio(p['tessera_ms'], p['llvmpipe_ms'])} | {ratio(p['tessera_ms'], p['embree_ms'])} |")
        rows.append("")
    if result["resolution"]:
        p0 = result["resolution"][0]
        rows.append(f"Against resolution ({p0['scene']}, {p0['triangles']:,} triangles):")
        rows.append("")
        rows.append(head.format("resolution"))
        for p in result["resolution"]:
            rows.append(f"| {p['width']}x{p['height']} | {fmt(p['tessera_ms'])} | {fmt(p['llvmpipe_ms'])} | "
                        f"{fmt(p['embree_ms'])} | {fmt(p['embree_build_ms'], 1)} | {fmt(p['floor_ms'])} | "
                        f"{ratio(p['tessera_ms'], p['llvmpipe_ms'])} | {ratio(p['tessera_ms'], p['embree_ms'])} |")
        rows.append("")
    rows.append("floor: time to write the 28 B/px frame targets once (memset or streaming stores, "
                "the faster). Embree: trace + shade; its BVH build is a separate column.")
    return "\n".join(rows) + "\n"


def plot(result, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("cost_growth.py: matplotlib missing (apt-get install python3-matplotlib); no PNG",
              file=sys.stderr)
        return False
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    series = [("tessera_ms", "Tessera", "o-"), ("llvmpipe_ms", "llvmpipe", "s-"),
              ("embree_ms", "Embree (trace + shade)", "^-"), ("floor_ms", "bandwidth floor (28 B/px once)", "k--")]
    for ax, key, xkey, xlabel in ((axes[0], "triangles", "triangles", "triangles"),
                                  (axes[1], "resolution", "pixels", "pixels (width x height)")):
        pts = result[key]
        if not pts:
            ax.set_visible(False)
            continue
        for field, label, style in series:
            xs = [p[xkey] for p in pts if p[field] is not None]
            ys = [p[field] for p in pts if p[field] is not None]
            if xs:
                ax.plot(xs, ys, style, label=label)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("frame time, ms (median)")
        ax.grid(True, which="both", alpha=0.3)
        p0 = pts[0]
        if key == "triangles":
            ax.set_title(f"vs triangle count, sphere at {p0['width']}x{p0['height']}")
        else:
            ax.set_title(f"vs resolution, {p0['triangles']:,} triangles")
            ax.set_xticks([p["pixels"] for p in pts])
            ax.set_xticklabels([f"{p['width']}x{p['height']}" for p in pts], rotation=20, fontsize=8)
            ax.minorticks_off()
        ax.legend(fontsize=8)
    threads = next((p["threads"] for p in result["triangles"] + result["resolution"]), "?")
    fig.suptitle(f"Cost growth, {threads} thread(s): {result['cpu']}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return True


def update_readme(table, png_rel):
    readme = os.path.join(HERE, "README.md")
    with open(readme, encoding="utf-8") as f:
        text = f.read()
    if README_BEGIN not in text or README_END not in text:
        print("cost_growth.py: README.md has no cost-growth markers; not updated", file=sys.stderr)
        return
    block = f"{README_BEGIN}\n![cost growth]({png_rel})\n\n{table}{README_END}"
    text = re.sub(re.escape(README_BEGIN) + ".*?" + re.escape(README_END), lambda _: block, text, flags=re.S)
    with open(readme, "w", encoding="utf-8") as f:
        f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--exe", help="peer_compare executable (default: build-peer/bin/peer_compare)")
    ap.add_argument("--quick", action="store_true", help="CI-sized sweep (small sizes, 2 frames)")
    ap.add_argument("--threads", type=int, default=0, help="thread count for every renderer (0 = all cores)")
    ap.add_argument("--frames", type=int, default=None, help="timed frames per point (default 5, quick 2)")
    ap.add_argument("--check", action="store_true", help="also cross-check the images (slower)")
    ap.add_argument("--out", default=os.path.join(HERE, "results"), help="output folder")
    ap.add_argument("--from-json", help="re-render the table and plot from an earlier JSON, no runs")
    ap.add_argument("--update-readme", action="store_true", help="put the table into bench/README.md")
    args = ap.parse_args()
    if args.frames is None:
        args.frames = 2 if args.quick else 5

    os.makedirs(args.out, exist_ok=True)
    stem = "cost_growth_quick" if args.quick else "cost_growth"
    if args.from_json:
        with open(args.from_json, encoding="utf-8") as f:
            result = json.load(f)
        stem = os.path.splitext(os.path.basename(args.from_json))[0]
    else:
        result = sweep(args, find_executable(args.exe))
        if not result["triangles"] and not result["resolution"]:
            sys.exit("cost_growth.py: no point ran")
        with open(os.path.join(args.out, stem + ".json"), "w", encoding="utf-8") as f:
            json.dump(result, f, indent=2)
    table = markdown(result)
    with open(os.path.join(args.out, stem + ".md"), "w", encoding="utf-8") as f:
        f.write(table)
    png = os.path.join(args.out, stem + ".png")
    plotted = plot(result, png)
    print(table)
    print(f"wrote {os.path.join(args.out, stem)}.{{json,md{',png' if plotted else ''}}}")
    if args.update_readme:
        update_readme(table, os.path.relpath(png, HERE))


if __name__ == "__main__":
    main()
