#!/usr/bin/env python3
"""Compare a three-point-bending curve.csv (ldpm: columns time, displacement, force, ..., cmod)
with the seven-code TPB figures of the 2026 benchmark (peers.md §5.10; no TPB curves are in
shared/data/benchmarks, so the figures are the published points, not curves).

Usage: tpb_compare.py CURVE.csv [CURVE2.csv ...]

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


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return
    for path in sys.argv[1:]:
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
