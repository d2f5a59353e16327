#!/usr/bin/env python3
"""Turns the Google Benchmark JSON files of scripts/run-benchmarks.sh into benchmarks.csv (every
figure), report.md (tables, ratios measured in the same run, the floors of issue 5) and gnuplot
SVG plots (speed against error for the L*u*v* conversion and the ray caster, pipeline growth).

    python3 scripts/benchmark-report.py OUTDIR
"""
import csv
import json
import os
import re
import shutil
import subprocess
import sys


def load(folder, name):
    path = os.path.join(folder, name + ".json")
    if not os.path.exists(path):
        return [], {}
    with open(path) as f:
        data = json.load(f)
    rows = []
    for b in data.get("benchmarks", []):
        if b.get("error_occurred"):
            # Once per benchmark (each repetition reports it); the tables show it as skipped.
            if not any(r["name"] == b["name"] for r in rows):
                rows.append({"program": name, "name": b["name"], "error": b.get("error_message", ""),
                             "order": (b.get("family_index", 0), b.get("per_family_instance_index", 0))})
            continue
        # Medians of the repetitions where there are aggregates, else the single run.
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        row = {"program": name, "name": re.sub(r"_median$", "", b["name"])}
        for key, value in b.items():
            if isinstance(value, (int, float)) and key not in ("repetitions", "repetition_index", "threads",
                                                              "family_index", "per_family_instance_index"):
                row[key] = value
        row["time_unit"] = b.get("time_unit", "")
        # Registration order, whatever order the (randomly interleaved) repetitions ran in.
        row["order"] = (b.get("family_index", 0), b.get("per_family_instance_index", 0))
        rows.append(row)
    rows.sort(key=lambda r: r.pop("order", (0, 0)))
    return rows, data.get("context", {})


def ms(row):
    if "real_time" not in row:  # a skipped benchmark
        return None
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[row.get("time_unit", "ms")]
    return row["real_time"] * scale


def label(row):
    name = row["name"].replace("/real_time", "")
    return name + (" (skipped: %s)" % row["error"] if "error" in row else "")


def find(rows, pattern):
    rx = re.compile(pattern)
    return [r for r in rows if rx.search(r["name"]) and "error" not in r]


def one(rows, pattern):
    found = find(rows, pattern)
    return found[0] if found else None


def fmt(value, digits=3):
    if value is None:
        return "n/a"
    if isinstance(value, str):
        return value
    if value == 0:
        return "0"
    if abs(value) >= 1000 or abs(value) < 1e-3:
        return "%.*g" % (digits, value)
    return "%.*g" % (digits, value)


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(fmt(c) for c in r) + " |")
    return "\n".join(lines) + "\n"


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "out/benchmarks"
    programs = ["luv", "opacity", "render", "growth", "scale", "bricks", "stack"]
    everything, contexts = [], {}
    loaded = {}
    for p in programs:
        rows, context = load(folder, p)
        loaded[p] = rows
        everything += rows
        contexts[p] = context
    if not everything:
        sys.exit("benchmark-report: no JSON in " + folder)

    keys = ["program", "name", "real_time", "cpu_time", "time_unit", "iterations"]
    for r in everything:
        for k in r:
            if k not in keys:
                keys.append(k)
    with open(os.path.join(folder, "benchmarks.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in everything:
            w.writerow(r)

    md = ["# ColorVol benchmarks\n"]
    ctx = contexts.get("luv") or next(iter(c for c in contexts.values() if c), {})
    md.append("Machine: %s CPUs at %s MHz; medians of %s repetitions. Ratios are between figures of the "
              "same program's run.\n" % (ctx.get("num_cpus", "?"), ctx.get("mhz_per_cpu", "?"),
                                          os.environ.get("COLORVOL_BENCHMARK_REPETITIONS", "5")))
    md.append("Runs: " + ", ".join("%s %s" % (p, contexts[p].get("date", "?")) for p in programs if contexts[p]) +
              ".\n")
    floors = []

    # Bandwidth.
    luv = loaded["luv"]
    bw = [(p, r) for p in programs for r in loaded[p] if r["name"].startswith("BM_Bandwidth")]
    if bw:
        md.append("## Memory bandwidth (STREAM, 256 MB arrays)\n")
        md.append("Measured by each program on its own (median of its repetitions). The fractions of the bound "
                  "in the tables below do not use these figures: each benchmark measures the bound again right "
                  "after its own timing (column bound GB/s), so that a fraction compares two figures of the "
                  "same moment on this VM, whose bandwidth drifts by 20-30 % between phases of a run.\n")
        md.append(table(["program", "threads", "copy GB/s", "triad GB/s", "bound GB/s"],
                        [[p, r["name"].split("threads:")[1].split("/")[0], r.get("copy_GBps"), r.get("triad_GBps"),
                          r.get("bound_GBps")] for p, r in bw]))

    # L*u*v*.
    if luv:
        md.append("## RGB -> L\\*u\\*v\\* (256 x 256 x 128 random colors)\n")
        body = []
        for r in luv:
            if r["name"].startswith(("BM_RGBToLuv", "BM_OpenCV")):
                body.append([label(r), ms(r), r.get("Mvoxps"), r.get("bound_GBps"),
                             r.get("bound_fraction"), r.get("maxDeltaE"), r.get("meanDeltaE")])
        md.append(table(["benchmark", "ms", "Mvoxel/s", "bound GB/s", "fraction of bound", "max dE*uv", "mean dE*uv"],
                        body))
        for t in (1, 2):
            ours = one(luv, r"RGBToLuvImageFilter<RGB8, LuvF>/threads:%d/" % t)
            cv = one(luv, r"OpenCV_RGB2Luv_8bitToFloat/threads:%d/" % t)
            if ours and cv:
                ratio = cv["real_time"] / ours["real_time"]
                md.append("- %d thread(s): u8 -> float L\\*u\\*v\\* is %.2fx OpenCV's convertTo + cvtColor.\n" % (t, ratio))
                floors.append(("u8 -> float Luv vs OpenCV float path (%d thread)" % t, ">= 3x", ratio, ratio >= 3))
            if ours:
                floors.append(("u8 -> float Luv, fraction of the bandwidth bound (%d thread)" % t, ">= 0.6",
                               ours.get("bound_fraction"), ours.get("bound_fraction", 0) >= 0.6))
        ours = one(luv, r"RGBToLuvImageFilter<RGB8, LuvF>/threads:1/")
        if ours:
            floors.append(("u8 -> float Luv max dE*uv", "<= 2e-4", ours.get("maxDeltaE"), ours.get("maxDeltaE", 1) <= 2e-4))
        if not find(luv, "OpenCV"):
            md.append("- OpenCV was not found: no peer in this run.\n")

    # Opacity stages.
    op = loaded["opacity"]
    if op:
        md.append("## Opacity stages (256 x 256 x 128 phantom, float L\\*u\\*v\\*)\n")
        body = [[label(r), ms(r), r.get("Mvoxps"), r.get("bound_GBps"), r.get("bound_fraction"),
                 r.get("peak_MB")] for r in op if not r["name"].startswith(("BM_Bandwidth", "SpeedUp/", "FusedOverSeparate/"))]
        md.append(table(["benchmark", "ms", "Mvoxel/s", "bound GB/s", "fraction of bound", "peak MB"], body))
        for t in (1, 2):
            g = one(op, r"^ColorDistanceGradient/threads:%d/" % t)
            nonpc = one(op, r"^VectorGradientMagnitude_NonPC/threads:%d/" % t)
            pc = one(op, r"^VectorGradientMagnitude_PC/threads:%d/" % t)
            if g and nonpc:
                ratio = nonpc["real_time"] / g["real_time"]
                md.append("- %d thread(s): the color distance gradient is %.1fx ITK's VectorGradientMagnitude "
                          "(non-PC) and %.1fx (PC, the default).\n" % (t, ratio, pc["real_time"] / g["real_time"] if pc else 0))
                floors.append(("gradient vs VGM non-PC (%d thread)" % t, ">= 15x", ratio, ratio >= 15))
            if g:
                floors.append(("gradient, fraction of the bandwidth bound (%d thread)" % t, ">= 0.6",
                               g.get("bound_fraction"), g.get("bound_fraction", 0) >= 0.6))
        for mode in ("AngularDifference", "WeightedAngularDifference", "WeightedAlignment"):
            d = one(op, r"^GradientDot_%s/threads:1/" % mode)
            if d:
                floors.append(("gradient dot (%s), 1 thread" % mode, ">= 200 Mvoxel/s", d.get("Mvoxps"),
                               d.get("Mvoxps", 0) >= 200))
        d = one(op, r"^PhotographicPhantom/threads:2/")
        if d:
            floors.append(("phantom source, 2 threads (issue 20)", ">= 200 Mvoxel/s", d.get("Mvoxps"),
                           d.get("Mvoxps", 0) >= 200))
        # Issue 20: eq. 18 opacity in one pass, against the separate filters in the same run.
        d = one(op, r"^PhotographicOpacity_LuvDot18/threads:1/")
        if d:
            floors.append(("eq. 18 opacity from 8-bit RGB, 1 thread (issue 20)", ">= 250 Mvoxel/s", d.get("Mvoxps"),
                           d.get("Mvoxps", 0) >= 250))
        pairs = [r for r in op if r["name"].startswith("FusedOverSeparate/")]
        if pairs:
            names = {0: "256x256x128 phantom", 1: "2048x1216x16 phantom", 2: "vhp-head stack"}
            body = []
            for r in pairs:
                m = re.search(r"input:(\d+)/threads:(\d+)", r["name"])
                if m and "separate_over_fused" in r:
                    body.append([names.get(int(m.group(1)), m.group(1)), m.group(2), r.get("fused_Mvoxps"),
                                 r.get("separate_Mvoxps"), r["separate_over_fused"]])
                    floors.append(("eq. 18 one pass not slower than the separate filters, %s, %s thread(s)"
                                   % (names.get(int(m.group(1)), m.group(1)), m.group(2)), ">= 1",
                                   r["separate_over_fused"], r["separate_over_fused"] >= 1.0))
            md.append("- eq. 18 opacity, one pass against the separate filters in sequence (paired, update by update):\n")
            md.append(table(["input", "threads", "one pass Mvoxel/s", "separate Mvoxel/s", "separate / one pass"], body))
        for name in ("ColorDistanceGradient", "GradientDot_WeightedAlignment", "PhotographicOpacity_LuvDot18"):
            a, b = one(op, r"^%s/threads:1/" % name), one(op, r"^%s/threads:2/" % name)
            paired = one(op, r"^SpeedUp/%s/" % name)
            if paired or (a and b):
                # Paired (1 and 2 threads in turn, median over repetitions) where the run has it.
                s = paired["speedup"] if paired else a["real_time"] / b["real_time"]
                if paired and a and b:
                    md.append("- 2-thread speed-up of %s: %.2f frame by frame (the two benchmarks' medians give "
                              "%.2f).\n" % (name, s, a["real_time"] / b["real_time"]))
                floors.append(("2-thread speed-up, %s" % name, ">= 1.8", s, s >= 1.8))

    # Ray caster.
    rc = loaded["render"]
    if rc:
        md.append("## Ray caster: ms/frame against image error (reference: 64 samples per voxel, 16 with shadows, no early termination)\n")
        body = []
        tissue = [r for r in rc if r["name"].startswith("RealTissueVsVTK/")]
        for r in rc:
            if r in tissue:
                continue
            if "error" in r:
                body.append([r["name"], "skipped: " + r["error"], None, None, None, None])
                continue
            body.append([label(r), ms(r), r.get("rmse_x255"), r.get("max_error"),
                         r.get("first_update_ms"), r.get("samples_per_voxel")])
        md.append(table(["benchmark", "ms/frame", "RMSE x 255 (worst channel)", "max error", "first update ms",
                         "samples/voxel"], body))
        for shade in (0, 1):
            for t in (1, 2):
                ours = one(rc, r"^RayCast/phantom512x512x64/spv:1/ert:0.99/skip:1/shade:%d/shadows:0/threads:%d/" % (shade, t))
                vtk = one(rc, r"^VTKFixedPointRayCast/phantom512x512x64/spv:1/shade:%d/threads:%d/" % (shade, t))
                if ours and vtk:
                    # The paired ratio (our frame right after each of VTK's, median over repetitions)
                    # where the run has it; the ratio of the two benchmarks' medians otherwise.
                    separate = ms(ours) / ms(vtk)
                    ratio = vtk.get("ours_over_vtk") or separate
                    md.append("- shading %s, %d thread(s): ours %.2fx VTK's time, frame by frame (%.0f ms vs VTK %.0f "
                              "ms; the two benchmarks' medians give %.2f); RMSE x 255 against the reference: ours %s, "
                              "VTK's %s.\n"
                              % ("on" if shade else "off", t, ratio, vtk.get("ours_ms", ms(ours)), ms(vtk), separate,
                                 fmt(ours.get("rmse_x255")),
                                 fmt(vtk.get("rmse_x255")) if "rmse_x255" in vtk
                                 else "not scored (its own lighting model)"))
                    floors.append(("ray caster / VTK, shading %s, %d thread" % ("on" if shade else "off", t), "<= 0.5",
                                   ratio, ratio <= 0.5))
                if ours and t == 1:
                    floors.append(("ray caster RMSE x 255 at 1 sample/voxel, shading %s" % ("on" if shade else "off"),
                                   "<= 1", ours.get("rmse_x255"), ours.get("rmse_x255", 99) <= 1.0))
        if tissue:
            md.append("- Real tissue (vhp-head's 512 x 304 slices resampled linearly to 1.32 x 1.32 x 1.25 mm, eq. 18 "
                      "opacity, 512^2 along each index axis, our frame after each of VTK's; ms are means over the "
                      "frames of the median repetition):\n")
            body = []
            for r in tissue:
                if "error" in r:
                    body.append([r["name"], "skipped: " + r["error"], None, None, None, None])
                    continue
                body.append([label(r), r.get("ours_ms"), r.get("vtk_ms"), r.get("ours_over_vtk"),
                             r.get("nonzero_opacity"), r.get("mvoxels")])
                floors.append(("ray caster / VTK on real tissue, " + label(r).replace("RealTissueVsVTK/head1.25mm/", ""),
                               "<= 0.5", r.get("ours_over_vtk"), r.get("ours_over_vtk", 99) <= 0.5))
            md.append(table(["benchmark", "ours ms", "VTK ms", "ours / VTK", "non-zero opacity", "Mvoxel"], body))
        if not find(rc, "VTK") and not [r for r in rc if "VTK" in r["name"]]:
            md.append("- VTK was not found at configure time: no peer in this run.\n")

    # Growth.
    gr = loaded["growth"]
    if gr:
        md.append("## Pipeline growth (phantom -> Luv -> gradient -> eq. 18 -> transfer, in memory)\n")
        body = [[r["name"].replace("BM_PipelineGrowth/", "").split("/iterations")[0], ms(r), r.get("Mvoxps"),
                 r.get("peak_MB"), r.get("peak_bytes_per_voxel")] for r in gr]
        md.append(table(["size", "ms", "Mvoxel/s", "peak MB", "peak bytes/voxel"], body))

    sc = loaded["scale"]
    if sc:
        md.append("## Streamed Visible-Male-size run\n")
        body = [[r["name"].split("/iterations")[0], ms(r) / 1e3, r.get("Mvoxps"), r.get("peak_rss_MB"),
                 r.get("written_GB"), r.get("rgb_GB")] for r in sc]
        md.append(table(["run", "wall s", "Mvoxel/s", "peak RSS MB", "written GB", "RGB GB"], body))
        for r in sc:
            floors.append(("streamed VHM-size peak RSS", "<= 3 GB", r.get("peak_rss_MB", 0) / 1024.0,
                           r.get("peak_rss_MB", 1e9) <= 3072))

    br = loaded["bricks"]
    if br:
        md.append("## Slices to picture in bricks (phantom, eq. 18, shading, 2 GiB budget, 2 threads)\n")
        body = []
        for r in br:
            args = dict(kv.split(":") for kv in r["name"].split("/")[1:] if ":" in kv and not kv.startswith(("iter", "real")))
            what = "%sx%sx%s, %s, %s^2%s" % (args.get("x"), args.get("y"), args.get("z"),
                                            "left" if args.get("view") == "0" else "superior", args.get("pixels"),
                                            ", crop 1/%s per axis" % args["crop"] if args.get("crop", "1") != "1" else "")
            body.append([what, ms(r) / 1e3, r.get("Mvoxps"), r.get("peak_rss_MB"), "%d of %d" % (
                r.get("bricks_built", 0), r.get("bricks", 0)), r.get("records_bytes_per_voxel"),
                r.get("rss_bytes_per_voxel")])
        md.append(table(["run", "wall s", "Mvoxel/s", "peak RSS MB", "bricks built", "records bytes/voxel",
                         "RSS bytes/voxel"], body))
    st = loaded["stack"]
    if st:
        md.append("## A 2048 x 1216 x 64 JPEG stack, 512^2 from the top (2 threads)\n")
        body = [[r["name"].split("/iterations")[0].replace("BM_", ""), ms(r), r.get("bricks_built"),
                 r.get("slice_decodes"), r.get("peak_rss_MB")] for r in st]
        md.append(table(["run", "ms per frame", "bricks built per frame", "slice decodes", "peak RSS MB"], body))

    if floors:
        md.append("## Floors (issue 5)\n")
        md.append(table(["floor", "required", "measured", "met"],
                        [[n, req, val, "PASS" if ok else "FAIL"] for n, req, val, ok in floors]))

    # Plots.
    gnuplot = shutil.which("gnuplot")
    if gnuplot:
        plots = []
        # L*u*v* speed against error.
        pts = [(r.get("maxDeltaE"), r.get("Mvoxps"), r["name"].replace("/real_time", "").replace("BM_", ""))
               for r in luv if r["name"].startswith(("BM_RGBToLuv", "BM_OpenCV")) and r.get("maxDeltaE")]
        if pts:
            with open(os.path.join(folder, "luv_speed_error.dat"), "w") as f:
                for e, v, n in pts:
                    short = (n.replace("RGBToLuvImageFilter<RGB8, LuvF>", "ours u8->f32")
                             .replace("RGBToLuvImageFilter<RGB8, LuvD>", "ours u8->f64")
                             .replace("RGBToLuvImageFilter<RGBF, LuvF>", "ours f32->f32")
                             .replace("RGBToLuvImageFilter<RGBF, LuvD>", "ours f32->f64")
                             .replace("OpenCV_RGB2Luv_", "OpenCV ").replace("/threads:", " t").replace("_", " "))
                    f.write('%g %g "%s"\n' % (e, v, short))
            plots.append(("luv_speed_error.svg", """
set logscale x; set xlabel 'max dE*uv against exact (log)'; set ylabel 'Mvoxel/s'; set key off; set grid
set title 'RGB -> L*u*v*: speed against error (higher and further left is better)'
plot '%s' using 1:2 with points pt 7 ps 1.2, '' using 1:2:3 with labels offset 0,1 font ',7'
""" % os.path.join(folder, "luv_speed_error.dat")))
        # Ray caster speed against error: the sample-distance sweeps.
        series = []
        for scene in ("phantom512x512x64", "vhp-head"):
            for shade in (1, 0):
                rows = [r for r in find(rc, r"^RayCast/%s/spv:[0-9.]+/ert:0.99/skip:1/shade:%d/shadows:0/threads:1/" % (scene, shade))]
                rows.sort(key=lambda r: r.get("samples_per_voxel", 0))
                if rows:
                    dat = os.path.join(folder, "raycast_%s_shade%d.dat" % (scene, shade))
                    with open(dat, "w") as f:
                        for r in rows:
                            f.write('%g %g "%g spv"\n' % (max(r.get("rmse_x255", 0), 1e-3), ms(r), r.get("samples_per_voxel")))
                    series.append("'%s' using 1:2 with linespoints title '%s, shading %s', '' using 1:2:3 with labels "
                                  "offset 1,0.5 font ',7' notitle" % (dat, scene, "on" if shade else "off"))
        # Every other view at one sample per voxel: a point each, named by its view (and with the
        # parts cut at the faces of cells, CellFacePieces, another point each).
        for scene in ("phantom512x512x64", "vhp-head"):
            for shade in (1, 0):
                for pieces, suffix, label in (("", "", "other views (1 spv; from inside in pieces by default)"),
                                              ("pieces:1/", "_pieces", "other views, cell-face pieces (1 spv)"),
                                              ("pieces:0/", "_whole", "from inside, whole parts (1 spv)")):
                    rows = find(rc, r"^RayCast/%s/spv:1/ert:0.99/skip:1/shade:%d/shadows:0/view:[a-z]+/%sthreads:1/"
                                % (scene, shade, pieces))
                    if rows:
                        dat = os.path.join(folder, "raycast_%s_shade%d_views%s.dat" % (scene, shade, suffix))
                        with open(dat, "w") as f:
                            for r in rows:
                                view = re.search(r"/view:([a-z]+)/", r["name"]).group(1)
                                f.write('%g %g "%s"\n' % (max(r.get("rmse_x255", 0), 1e-3), ms(r), view + {"": "", "pieces:1/": " +p", "pieces:0/": " -p"}[pieces]))
                        series.append("'%s' using 1:2 with points pt %d ps 1.2 title '%s, shading %s, %s', "
                                      "'' using 1:2:3 with labels offset 1,-0.5 font ',7' notitle"
                                      % (dat, (5 if shade else 4) + {"": 0, "pieces:1/": 2, "pieces:0/": 4}[pieces], scene, "on" if shade else "off", label))
        vtk = find(rc, r"^VTKFixedPointRayCast/.*threads:1/")
        extra = ""
        for v in vtk:
            if "rmse_x255" in v:
                # Scored (no shading: the same model): a point on the curve's axes.
                dat = os.path.join(folder, "raycast_vtk_shade%d.dat" % (1 if v.get("shading") else 0))
                with open(dat, "w") as f:
                    f.write('%g %g "VTK, 1 spv"\n' % (max(v["rmse_x255"], 1e-3), ms(v)))
                series.append("'%s' using 1:2 with points pt 9 ps 1.5 title 'VTK fixed point, shading off', "
                              "'' using 1:2:3 with labels offset 1,-0.7 font ',7' notitle" % dat)
                continue
            extra += "set arrow from graph 0, first %g to graph 1, first %g nohead dt 2; " % (ms(v), ms(v))
            extra += "set label 'VTK fixed point, 1 thread, shading %s (error not scored)' at graph 0.02, first %g font ',7'; " % (
                "on" if v.get("shading") else "off", ms(v) * 1.05)
        if series:
            plots.append(("raycast_speed_error.svg", """
set logscale xy; set xlabel 'image RMSE x 255, worst channel, against the 1/64-voxel reference (log)'
set ylabel 'ms/frame, 1 thread (log)'; set grid; set key top right font ',8'
set title 'Ray caster: speed against error (lines: sample distance along an axis; points: other views at 1 spv; VTK: points where scored, dashed where not)' font ',9'
%s
plot %s
""" % (extra, ", ".join(series))))
        # Growth.
        if gr:
            for t in (1, 2):
                dat = os.path.join(folder, "growth_t%d.dat" % t)
                with open(dat, "w") as f:
                    for r in gr:
                        if r["name"].find("threads:%d/" % t) >= 0:
                            f.write("%g %g %g\n" % (r.get("Mvoxels"), ms(r), r.get("peak_MB")))
            plots.append(("growth.svg", """
set logscale xy; set xlabel 'Mvoxel'; set ylabel 'ms'; set y2label 'peak MB'; set y2tics; set logscale y2
set grid; set key top left; set title 'Pipeline growth: time and peak memory against volume size'
plot '%s/growth_t1.dat' using 1:2 with linespoints title 'time, 1 thread', '%s/growth_t2.dat' using 1:2 with linespoints title 'time, 2 threads', '%s/growth_t1.dat' using 1:3 axes x1y2 with linespoints dt 2 title 'peak MB'
""" % (folder, folder, folder)))
        for name, script in plots:
            # SVG for the web, PNG (same plot) for viewers without SVG.
            for terminal, filename in (("svg size 900,560 dynamic font 'sans,10'", name),
                                       ("pngcairo size 900,560 font 'sans,10'", name.replace(".svg", ".png"))):
                full = "set terminal %s; set output '%s';\n%s" % (terminal, os.path.join(folder, filename), script)
                subprocess.run([gnuplot], input=full.encode(), check=False)
            md.append("![%s](%s)\n" % (name, name.replace(".svg", ".png")))
    else:
        md.append("gnuplot not found (gnuplot-nox): no plots.\n")

    with open(os.path.join(folder, "report.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
