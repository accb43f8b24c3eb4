#!/usr/bin/env python3
"""Compare a three-point-bending curve.csv (ldpm: columns time, displacement, force, ..., cmod)
with the seven-code TPB figures of the 2026 benchmark (peers.md §5.10; no TPB curves are in
shared/data/benchmarks, so the figures are the published points, not curves).

Usage: tpb_compare.py CURVE.csv [CURVE2.csv ...] [--svg OUT.svg]

--svg writes P against CMOD of every curve over the published seven-code figures (the peak
box: CMOD 0.0971-0.1305 mm, P 3627-3808 N; the 0.1 s box: CMOD 1.060-1.066 mm, P 189-415 N;
the FERIS point at 3 ms).

Prints per file: the peak P (N), its time (s), load-point displacement (mm) and CMOD (mm);
P and CMOD at 3 ms (FERIS point) and at the end of the record; then each figure against the
reference band. Standard library only; exit status 0 always (it measures, it does not judge).
"""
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


def write_svg(paths, out):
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
    colours = ["#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"]
    for k, path in enumerate(paths):
        with open(path) as f:
            rows = [{kk: float(v) for kk, v in rr.items()} for rr in csv.DictReader(f)]
        pts = " ".join(f"{X(min(rr['cmod'], xmax)):.1f},{Y(max(min(rr['force'], ymax), 0)):.1f}" for rr in rows)
        c = colours[k % len(colours)]
        o.append(f'<polyline points="{pts}" fill="none" stroke="{c}" stroke-width="1.2"/>')
        o.append(f'<text x="{w-r+10}" y="{t+20+18*k}" fill="{c}">{path.split("/")[-2] if "/" in path else path}</text>')
    o.append(f'<text x="{w-r+10}" y="{t+20+18*len(paths)+10}" fill="#d62728">seven codes</text>')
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
    if not args:
        print(__doc__)
        return
    if svg:
        write_svg(args, svg)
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


if __name__ == "__main__":
    main()
