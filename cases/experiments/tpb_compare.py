#!/usr/bin/env python3
"""Compare a three-point-bending curve.csv (ldpm: columns time, displacement, force, ..., cmod)
with the seven-code TPB figures of the 2026 benchmark (peers.md §5.10; no TPB curves are in
shared/data/benchmarks, so the figures are the published points, not curves).

Usage: tpb_compare.py CURVE.csv [CURVE2.csv ...] [--svg OUT.svg] [--xlsx 6-12_chrono_abaqus.xlsx]
                      [--smooth W[,W2...]]

--svg writes P against CMOD of every curve over the published seven-code figures (the peak
box: CMOD 0.0971-0.1305 mm, P 3627-3808 N; the 0.1 s box: CMOD 1.060-1.066 mm, P 189-415 N;
the FERIS point at 3 ms).

Prints per file: the peak P (N), its time (s), load-point displacement (mm) and CMOD (mm);
P and CMOD at 3 ms (FERIS point) and at the end of the record; then each figure against the
reference band. Standard library only; exit status 0 always (it measures, it does not judge).

--xlsx reads the study's full Chrono (HHT, dt 1e-5) and ABAQUS histories of the 6-12 mesh from
the workbook that jax-ldpm distributes (benchmarks/three_point_bending/input/xlsx/
6-12_chrono_abaqus.xlsx in github.com/tianjuxue/jax-ldpm; not copied into this repository, it
carries no licence): it prints P and CMOD of every curve beside Chrono's and ABAQUS's at common
times, the ratios P/u and CMOD/u over 3-5.5 ms (the elastic stage), and draws both histories in
the SVG.

--smooth W (seconds; several comma-separated) prints, for every curve (and the study's two with
--xlsx), the peak of P averaged over a centred window of width W: at physical mass the rig's
bending vibration (period about 3.5 ms) makes the raw P oscillate by +-20 %, so the time of the
raw maximum is a noisy measure of the time of the peak. The average is taken on a uniform grid
of W/100 (linear interpolation of the record), over the part of the record where the window
fits; it is printed with the time, load-point displacement and CMOD at the smoothed peak, and
the first and last times where the average is at least 95 % of that peak (the plateau: a
flat-topped curve's time of peak is ill-conditioned, the plateau is not).
"""
import math
import re
import zipfile
import xml.etree.ElementTree as ET
import csv
import sys

# peers.md §5.10 (ABAQUS, Chrono, Castem, JAX, MultiPhys, OAS; FERIS at 3 ms).
BANDS = {
    "peak P [N]": (3627.0, 3808.0),
    "time at peak [s]": (0.014, 0.0175),
    "displacement at peak [mm]": (0.195, 0.2475),
    "CMOD at peak [mm]": (0.0971, 0.1305),
    "P at 0.1 s [N]": (189.0, 415.0),
    "CMOD at 0.1 s [mm]": (1.060, 1.066),
    "P at 3 ms [N] (FERIS 877.37)": (877.37, 877.37),
    "CMOD at 3 ms [mm] (FERIS 0.0126163)": (0.0126163, 0.0126163),
}


def interp(rows, t, col):
    for a, b in zip(rows, rows[1:]):
        if a["time"] <= t <= b["time"]:
            w = (t - a["time"]) / (b["time"] - a["time"]) if b["time"] > a["time"] else 0.0
            return a[col] + w * (b[col] - a[col])
    return None


def figures(path):
    with open(path) as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    peak = max(rows, key=lambda r: r["force"])
    end = rows[-1]
    out = {
        "peak P [N]": peak["force"],
        "time at peak [s]": peak["time"],
        "displacement at peak [mm]": peak["displacement"],
        "CMOD at peak [mm]": peak["cmod"],
        "P at 3 ms [N] (FERIS 877.37)": interp(rows, 0.003, "force"),
        "CMOD at 3 ms [mm] (FERIS 0.0126163)": interp(rows, 0.003, "cmod"),
    }
    if end["time"] >= 0.1 * (1 - 1e-6):
        out["P at 0.1 s [N]"] = interp(rows, min(0.1, end["time"]), "force")
        out["CMOD at 0.1 s [mm]"] = interp(rows, min(0.1, end["time"]), "cmod")
    out["end time [s]"] = end["time"]
    out["P at end [N]"] = end["force"]
    out["CMOD at end [mm]"] = end["cmod"]
    out["max |energy error|"] = max(abs(r["energy_error"]) for r in rows)
    return out


def read_xlsx(path):
    """{'Chrono': rows, 'ABAQUS': rows} from the study's workbook; rows have time, displacement
    (load point, mm, positive down), force (N, positive), cmod (mm). Sheet 1 is Chrono's
    (named dt0.00001), sheet 3 ABAQUS's; columns A time, B u, C CMOD, D F (signed down)."""
    ns = "{http://schemas.openxmlformats.org/spreadsheetml/2006/main}"
    z = zipfile.ZipFile(path)
    strings = [
        "".join(t.text or "" for t in si.iter(ns + "t"))
        for si in ET.fromstring(z.read("xl/sharedStrings.xml")).findall(ns + "si")
    ]
    out = {}
    for name, sheet in (("Chrono", 1), ("ABAQUS", 3)):
        root = ET.fromstring(z.read(f"xl/worksheets/sheet{sheet}.xml"))
        rows = []
        for r in root.iter(ns + "row"):
            cells = {}
            for c in r.findall(ns + "c"):
                v = c.find(ns + "v")
                if v is None:
                    continue
                val = strings[int(v.text)] if c.get("t") == "s" else v.text
                cells[re.match(r"[A-Z]+", c.get("r")).group()] = val
            try:
                t, u, cmod, f = (float(cells[k]) for k in "ABCD")
            except (KeyError, ValueError):
                continue  # the header row
            rows.append({"time": t, "displacement": -u, "force": -f, "cmod": cmod})
        out[name] = rows
    return out


def smoothed_peak(rows, width):
    """(peak of the centred moving average of P over `width` s, its time, u and CMOD there)."""
    t0, t1 = rows[0]["time"], rows[-1]["time"]
    h = width / 100.0
    n = int((t1 - t0) / h)
    if n < 101:
        return None
    grid = [t0 + h * k for k in range(n + 1)]
    # Linear interpolation of P on the grid in one pass (both sorted by time).
    p, j = [], 0
    for t in grid:
        while j + 2 < len(rows) and rows[j + 1]["time"] < t:
            j += 1
        a, b = rows[j], rows[j + 1]
        w = (t - a["time"]) / (b["time"] - a["time"]) if b["time"] > a["time"] else 0.0
        p.append(a["force"] + min(max(w, 0.0), 1.0) * (b["force"] - a["force"]))
    half = 50
    best, best_k, acc = None, None, sum(p[0 : 2 * half + 1])
    for k in range(half, n - half):
        if k > half:
            acc += p[k + half] - p[k - half - 1]
        mean = acc / (2 * half + 1)
        if best is None or mean > best:
            best, best_k = mean, k
    t = grid[best_k]
    # The plateau: the first and last grid times where the average is >= 95 % of its peak.
    means = []
    acc = sum(p[0 : 2 * half + 1])
    for k in range(half, n - half):
        if k > half:
            acc += p[k + half] - p[k - half - 1]
        means.append((grid[k], acc / (2 * half + 1)))
    above = [tt for tt, m in means if m >= 0.95 * best]
    return best, t, interp(rows, t, "displacement"), interp(rows, t, "cmod"), above[0], above[-1]


def smoothed_table(curves, widths):
    """The smoothed peak of every curve for every window width."""
    for width in widths:
        print(f"== peak of P averaged over a centred {width * 1e3:g} ms window")
        for name, rows in curves.items():
            r = smoothed_peak(rows, width)
            if r is None:
                print(f"  {name:30s} (record shorter than the window)")
                continue
            p, t, u, c, a, b = r
            print(f"  {name:30s} {p:8.1f} N at {t:.5f} s, u {u:.4f} mm, CMOD {c:.4f} mm; "
                  f">= 95 % of it over {a:.5f}-{b:.5f} s")


def history_table(curves):
    """P and CMOD of every curve at common times; P/u and CMOD/u averaged over 3-5.5 ms."""
    times = [0.001, 0.002, 0.003, 0.004, 0.005, 0.006, 0.0075, 0.01, 0.0125, 0.015, 0.0175,
             0.02, 0.025, 0.03, 0.05, 0.1]
    names = list(curves)
    print("== histories: P [N] / CMOD [mm] at t")
    print("  t [s]   " + "".join(f"{n[:22]:>24s}" for n in names))
    for t in times:
        cells = []
        for n in names:
            p, c = interp(curves[n], t, "force"), interp(curves[n], t, "cmod")
            cells.append(f"{p:9.1f} / {c:.5f}" if p is not None else "-")
        print(f"  {t:<8g}" + "".join(f"{c:>24s}" for c in cells))
    print("== elastic stage, mean over t = 3..5.5 ms (every 0.5 ms)")
    for n in names:
        ts = [0.003 + 0.0005 * k for k in range(6)]
        vals = [(interp(curves[n], t, "force"), interp(curves[n], t, "cmod"),
                 interp(curves[n], t, "displacement")) for t in ts]
        if any(v[0] is None for v in vals):
            print(f"  {n}: not in the record")
            continue
        pu = sum(p / u for p, c, u in vals) / len(vals)
        cu = sum(c / u for p, c, u in vals) / len(vals)
        pc = sum(p / c for p, c, u in vals) / len(vals)
        print(f"  {n:30s} P/u {pu:8.0f} N/mm   CMOD/u {cu:.4f}   P/CMOD {pc:8.0f} N/mm")


def write_svg(paths, out, refs=None):
    """P (N) against CMOD (mm) of each curve, with the reference boxes and point."""
    w, h, l, r, t, b = 800, 520, 80, 170, 40, 60
    xmax, ymax = 1.2, 4500.0
    X = lambda x: l + (w - l - r) * x / xmax
    Y = lambda y: h - b - (h - t - b) * y / ymax
    o = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="13">',
         f'<rect width="{w}" height="{h}" fill="white"/>']
    for i in range(7):
        x = 0.2 * i
        o.append(f'<line x1="{X(x):.1f}" y1="{t}" x2="{X(x):.1f}" y2="{h-b}" stroke="#e0e0e0"/>'
                 f'<text x="{X(x):.1f}" y="{h-b+18}" text-anchor="middle">{x:.1f}</text>')
    for i in range(10):
        y = 500.0 * i
        o.append(f'<line x1="{l}" y1="{Y(y):.1f}" x2="{w-r}" y2="{Y(y):.1f}" stroke="#e0e0e0"/>'
                 f'<text x="{l-6}" y="{Y(y)+4:.1f}" text-anchor="end">{y:.0f}</text>')
    o.append(f'<text x="{(l+w-r)/2}" y="{h-15}" text-anchor="middle">CMOD [mm]</text>')
    o.append(f'<text x="20" y="{(t+h-b)/2}" transform="rotate(-90 20 {(t+h-b)/2})" text-anchor="middle">P [N]</text>')
    o.append(f'<text x="{(l+w-r)/2}" y="24" text-anchor="middle">three-point bending: ldpm against the seven codes</text>')
    for (x0, x1, y0, y1) in [(0.0971, 0.1305, 3627.0, 3808.0), (1.060, 1.066, 189.0, 415.0)]:
        o.append(f'<rect x="{X(x0):.1f}" y="{Y(y1):.1f}" width="{max(X(x1)-X(x0), 3):.1f}" height="{Y(y0)-Y(y1):.1f}" fill="#d62728" fill-opacity="0.35" stroke="#d62728"/>')
    o.append(f'<circle cx="{X(0.0126163):.1f}" cy="{Y(877.37):.1f}" r="4" fill="#d62728"/>')
    for (name, rows), c in zip((refs or {}).items(), ["#7f7f7f", "#bcbd22"]):
        pts = " ".join(f"{X(min(rr['cmod'], xmax)):.1f},{Y(max(min(rr['force'], ymax), 0)):.1f}" for rr in rows)
        o.append(f'<polyline points="{pts}" fill="none" stroke="{c}" stroke-width="1.5" stroke-dasharray="5,3"/>')
    colours = ["#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"]
    for k, path in enumerate(paths):
        with open(path) as f:
            rows = [{kk: float(v) for kk, v in rr.items()} for rr in csv.DictReader(f)]
        pts = " ".join(f"{X(min(rr['cmod'], xmax)):.1f},{Y(max(min(rr['force'], ymax), 0)):.1f}" for rr in rows)
        c = colours[k % len(colours)]
        o.append(f'<polyline points="{pts}" fill="none" stroke="{c}" stroke-width="1.2"/>')
        o.append(f'<text x="{w-r+10}" y="{t+20+18*k}" fill="{c}">{path.split("/")[-2] if "/" in path else path}</text>')
    o.append(f'<text x="{w-r+10}" y="{t+20+18*len(paths)+10}" fill="#d62728">seven codes</text>')
    for k, (name, c) in enumerate(zip(refs or {}, ["#7f7f7f", "#bcbd22"])):
        o.append(f'<text x="{w-r+10}" y="{t+20+18*len(paths)+30+18*k}" fill="{c}">{name} (study, dashed)</text>')
    o.append('</svg>')
    with open(out, "w") as f:
        f.write("\n".join(o) + "\n")


def main():
    args = sys.argv[1:]
    svg = None
    if "--svg" in args:
        i = args.index("--svg")
        svg = args[i + 1]
        del args[i : i + 2]
    xlsx = None
    if "--xlsx" in args:
        i = args.index("--xlsx")
        xlsx = args[i + 1]
        del args[i : i + 2]
    widths = []
    if "--smooth" in args:
        i = args.index("--smooth")
        widths = [float(w) for w in args[i + 1].split(",")]
        del args[i : i + 2]
    if not args:
        print(__doc__)
        return
    refs = read_xlsx(xlsx) if xlsx else None
    if svg:
        write_svg(args, svg, refs)
    for path in args:
        print(f"== {path}")
        for k, v in figures(path).items():
            if v is None:
                print(f"  {k:38s} (not in the record)")
                continue
            band = BANDS.get(k)
            if band is None:
                print(f"  {k:38s} {v:.6g}")
                continue
            lo, hi = band
            if v < lo:
                where = f"{100 * (v - lo) / lo:+.1f} % below"
            elif v > hi:
                where = f"{100 * (v - hi) / hi:+.1f} % above"
            else:
                where = "inside"
            ref = f"{lo:g}" if lo == hi else f"{lo:g}..{hi:g}"
            print(f"  {k:38s} {v:.6g}   ref {ref}: {where}")
    curves = dict(refs) if refs else {}
    for path in args:
        with open(path) as f:
            curves[path.split("/")[-2] if "/" in path else path] = [
                {k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    if widths:
        smoothed_table(curves, widths)
    if refs:
        for name, rows in refs.items():
            peak = max(rows, key=lambda r: r["force"])
            print(f"== {name} (study): peak {peak['force']:.1f} N at {peak['time']:g} s, "
                  f"u {peak['displacement']:.4f} mm, CMOD {peak['cmod']:.4f} mm")
        history_table(curves)


if __name__ == "__main__":
    main()
