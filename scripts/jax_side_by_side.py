#!/usr/bin/env python3
"""Explicit throughput of JAX-LDPM and of ldpm on the same mesostructure, one after the other.

JAX-LDPM (github.com/tianjuxue/jax-ldpm, Tianju Xue) is used as a library: this script only
reads our Workbench files, hands the arrays to its `split_tets`, `compute_mass`, `apply_bc` and
`leapfrog`, and times its jitted explicit step. Nothing of it is copied here.

    python3 scripts/jax_side_by_side.py --workbench target/run-throughput/workbench/ldpm
    python3 scripts/jax_side_by_side.py --generate --ldpm target/release/ldpm
    python3 scripts/jax_side_by_side.py --ours --repo .      # ours first, then JAX on its files

The load is the unconfined compression of `examples/run_throughput.rs`: the bottom face (z = 0)
is held, the top face (z = H) moves down at 50 mm/s after a 1e-5 s constant-acceleration ramp,
sliding platens (u_z, θx, θy prescribed on both faces; two bottom nodes also held in x, y, θz)
or bonded ones (`--platens bonded`, all six DOFs); physical mass (JAX-LDPM's lumped diagonal);
Δt = 1e-7 s; the benchmark-2026 parameters (tests/data/params/benchmark2026.jax.json, the same
values as our preset `benchmark-2026`). After a few warm-up steps (which compile), the step is
run to N2 steps and the clock is read (after `block_until_ready`) at N1 and N2:

    facet updates per second = facets × (N2 − N1) / (t(N2) − t(N1)).

Each precision (f64 with `jax_enable_x64`, then f32) runs in its own Python process. With
`--ours` the script first runs `cargo run --release --example run_throughput -- REPEATS` in
`--repo` (which generates the same 120 × 120 × 200 mesostructure itself, writes it as Workbench
files under target/run-throughput/workbench and prints our rates for 1 and 2 threads), then runs
JAX-LDPM on those files and prints the ratios.

Requirements: Python ≥ 3.9, `pip install "jax[cpu]" numpy`, and JAX-LDPM's source:
`git clone https://github.com/tianjuxue/jax-ldpm` and `export JAX_LDPM=/path/to/jax-ldpm`
(or `--jax-ldpm PATH`).
"""

import argparse
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO_DEFAULT = os.path.dirname(HERE)
PARAMS_REL = os.path.join("tests", "data", "params", "benchmark2026.jax.json")

# The facets of a tetrahedron in the Workbench files come in pairs, one pair per edge, edges in
# this order (local node indices). JAX-LDPM's `compute_info` assumes the same order; we check
# that every facet's normal N points along its edge before handing the data over.
EDGE_ORDER = [(0, 1), (0, 1), (0, 2), (0, 2), (0, 3), (0, 3),
              (1, 2), (1, 2), (1, 3), (1, 3), (2, 3), (2, 3)]

INSTALL_HELP = """\
To run JAX-LDPM side by side, install JAX (CPU) and NumPy and get JAX-LDPM's source:

    python3 -m pip install "jax[cpu]" numpy
    git clone https://github.com/tianjuxue/jax-ldpm /path/to/jax-ldpm
    export JAX_LDPM=/path/to/jax-ldpm        # or pass --jax-ldpm /path/to/jax-ldpm
"""


def fail(msg, code=2):
    sys.stderr.write(f"jax_side_by_side: {msg}\n")
    sys.exit(code)


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def loadavg():
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "n/a"


def find_jax_ldpm(arg):
    """The directory that holds the `jax_ldpm` package, or None."""
    for cand in (arg, os.environ.get("JAX_LDPM")):
        if cand:
            cand = os.path.abspath(os.path.expanduser(cand))
            if os.path.isfile(os.path.join(cand, "jax_ldpm", "core.py")):
                return cand
            if os.path.isfile(os.path.join(cand, "core.py")) and \
                    os.path.basename(cand) == "jax_ldpm":
                return os.path.dirname(cand)
            fail(f"{cand} does not contain jax_ldpm/core.py\n\n{INSTALL_HELP}")
    try:  # installed on sys.path some other way
        import importlib.util
        spec = importlib.util.find_spec("jax_ldpm")
        if spec is not None and spec.submodule_search_locations:
            return os.path.dirname(list(spec.submodule_search_locations)[0])
    except ImportError:
        pass
    return None


def check_requirements(args):
    missing = []
    for mod in ("numpy", "jax"):
        try:
            __import__(mod)
        except ImportError:
            missing.append(mod)
    if missing:
        fail(f"Python module(s) {', '.join(missing)} not found for {sys.executable}\n\n"
             f"{INSTALL_HELP}")
    path = find_jax_ldpm(args.jax_ldpm)
    if path is None:
        fail(f"JAX-LDPM not found (set JAX_LDPM or pass --jax-ldpm)\n\n{INSTALL_HELP}")
    return path


# ------------------------------------------------------------------------------------------
# Workbench files → the arrays JAX-LDPM's split_tets takes


def read_table(path, dtype=float):
    import numpy as onp
    if not os.path.isfile(path):
        fail(f"missing Workbench file {path}")
    # Our files start with `//` comment blocks; JAX-LDPM's own inputs have none.
    return onp.loadtxt(path, comments="//", dtype=dtype, ndmin=2)


def convert_workbench(prefix):
    """Reads `<prefix>-data-{nodes,tets,facets,facetsVertices}.dat` and returns
    points (n, 3), cells (t, 4), facet_data (t, 12, 19), facet_vertices (3f, 3)."""
    import numpy as onp
    points = read_table(f"{prefix}-data-nodes.dat")
    cells = read_table(f"{prefix}-data-tets.dat", dtype=onp.int64)
    facets = read_table(f"{prefix}-data-facets.dat")
    verts = read_table(f"{prefix}-data-facetsVertices.dat")
    nt, nf = len(cells), len(facets)
    if points.shape[1] != 3 or cells.shape[1] != 4:
        fail(f"{prefix}: nodes must have 3 columns and tets 4")
    if facets.shape[1] < 18 or nf != 12 * nt:
        fail(f"{prefix}: expected 12 facet rows of ≥ 18 columns per tet, got {nf} rows "
             f"× {facets.shape[1]} for {nt} tets")
    data = facets.reshape(nt, 12, -1)
    if not onp.array_equal(data[:, :, 0], onp.repeat(onp.arange(nt)[:, None], 12, axis=1)):
        fail(f"{prefix}: facet rows are not ordered tet by tet")
    vids = facets[:, 1:4].astype(onp.int64)
    if vids.min() < 0 or vids.max() >= len(verts):
        fail(f"{prefix}: facet vertex index out of range")
    ea = onp.array([e[0] for e in EDGE_ORDER])
    eb = onp.array([e[1] for e in EDGE_ORDER])
    edge = points[cells[:, eb]] - points[cells[:, ea]]
    edge /= onp.linalg.norm(edge, axis=-1, keepdims=True)
    cosn = onp.sum(edge * data[:, :, 9:12], axis=-1)
    if cosn.min() < 0.999:
        fail(f"{prefix}: facet normals do not follow the edge order JAX-LDPM assumes "
             f"(min cos = {cosn.min():.3f})")
    return points, cells, data[:, :, :19] if data.shape[2] >= 19 else data, verts


def export_jax_layout(out_dir, points, cells, data, verts, name="LDPMgeo000"):
    """Writes the converted mesh in the layout of JAX-LDPM's benchmark inputs: comment-free
    `-data-facets.dat`, `-data-facetsVertices.dat` and a legacy VTK tetra mesh
    `-para-mesh.000.vtk` (what its examples read with genfromtxt and meshio)."""
    import numpy as onp
    os.makedirs(out_dir, exist_ok=True)
    f = data.reshape(-1, data.shape[2])
    onp.savetxt(os.path.join(out_dir, f"{name}-data-facets.dat"), f, fmt="%.17g")
    onp.savetxt(os.path.join(out_dir, f"{name}-data-facetsVertices.dat"), verts, fmt="%.17g")
    with open(os.path.join(out_dir, f"{name}-para-mesh.000.vtk"), "w") as fh:
        fh.write("# vtk DataFile Version 2.0\nldpm mesostructure\nASCII\n"
                 "DATASET UNSTRUCTURED_GRID\n")
        fh.write(f"POINTS {len(points)} double\n")
        onp.savetxt(fh, points, fmt="%.17g")
        fh.write(f"CELLS {len(cells)} {5 * len(cells)}\n")
        onp.savetxt(fh, onp.hstack((onp.full((len(cells), 1), 4), cells)), fmt="%d")
        fh.write(f"CELL_TYPES {len(cells)}\n")
        onp.savetxt(fh, onp.full(len(cells), 10), fmt="%d")


# ------------------------------------------------------------------------------------------
# One JAX-LDPM measurement (runs in a child process, one precision per process)


def platen_bcs(points, platens):
    """(node index, variable index) pairs of the prescribed variables and, for each, the
    factor of the top platen's motion (0 = held, 1 = follows -z(t) / -v(t)). Variables 0-5
    are u, θ; 6-11 their velocities."""
    import numpy as onp
    z = points[:, 2]
    h = z.max() - z.min()
    tol = 1e-6 * h
    bottom = onp.flatnonzero(z < z.min() + tol)
    top = onp.flatnonzero(z > z.max() - tol)
    rows = []  # (node, var, moves)

    def hold(nodes, dofs, moves_dof=None):
        for d in dofs:
            m = 1.0 if d == moves_dof else 0.0
            for n in nodes:
                rows.append((n, d, m))
                rows.append((n, d + 6, m))

    if platens == "bonded":
        hold(bottom, range(6))
        hold(top, range(6), moves_dof=2)
    else:  # sliding: u_z, θx, θy on both faces; two bottom nodes also in x, y, θz
        hold(bottom, (2, 3, 4))
        hold(top, (2, 3, 4), moves_dof=2)
        xy = points[bottom, :2]
        a = bottom[onp.argmin(xy.sum(axis=1))]
        b = bottom[onp.argmax(xy.sum(axis=1))]
        hold([a, b], (0, 1, 5))
    r = onp.array(rows)
    return (r[:, 0].astype(onp.int32), r[:, 1].astype(onp.int32), r[:, 2],
            (r[:, 1] >= 6), bottom, top)


def child(args):
    import numpy as onp
    import jax
    jax.config.update("jax_enable_x64", args.child == "f64")
    sys.path.insert(0, args.jax_ldpm_path)
    import jax.numpy as jnp
    from jax_ldpm import core

    z = onp.load(args.npz)
    points, cells, data, verts = z["points"], z["cells"], z["data"], z["verts"]
    with open(args.params) as f:
        params = json.load(f)
    params["dt"] = args.dt
    params["points"] = points
    params["cells"] = cells
    dt, v, t0 = args.dt, args.velocity, args.ramp
    acc = v / t0

    t_setup = time.perf_counter()
    bundled, _, _ = core.split_tets(cells, points, data, verts, params)
    params["points"] = jnp.asarray(points)
    params["cells"] = jnp.asarray(cells)
    n_facets = int(bundled["stv"].shape[0])
    masses, _ = core.compute_mass(len(points), bundled, params)
    state = jnp.zeros((len(points), 12))
    inds_node, inds_var, moves, is_vel, _, top = platen_bcs(points, args.platens)
    inds_node, inds_var = jnp.asarray(inds_node), jnp.asarray(inds_var)
    moves, is_vel = jnp.asarray(moves), jnp.asarray(is_vel)

    @jax.jit
    def bc_values(step):
        t = step * dt
        disp = jnp.where(t < t0, 0.5 * acc * t * t, 0.5 * acc * t0 * t0 + v * (t - t0))
        vel = jnp.where(t < t0, acc * t, v)
        return -moves * jnp.where(is_vel, vel, disp)

    def step(state, bundled, i):
        state = core.apply_bc(state, inds_node, inds_var, bc_values(i))
        return core.leapfrog(state, core.rhs_func, bundled, masses, params)

    i = 0
    warm = []
    for _ in range(args.warmup):  # the first two compile
        w = time.perf_counter()
        i += 1
        state, bundled = step(state, bundled, i)
        state.block_until_ready()
        warm.append(time.perf_counter() - w)
    t_setup = time.perf_counter() - t_setup

    load0 = loadavg()
    w0, c0 = time.perf_counter(), time.process_time()
    marks = {}
    for k in range(1, args.n2 + 1):
        i += 1
        state, bundled = step(state, bundled, i)
        if k in (args.n1, args.n2):
            state.block_until_ready()
            marks[k] = (time.perf_counter() - w0, time.process_time() - c0)
    (w1, c1), (w2, c2) = marks[args.n1], marks[args.n2]
    reactions = core.compute_node_reactions(state, bundled, params)
    force = float(-jnp.sum(reactions[jnp.asarray(top), 2]))
    res = {
        "precision": args.child,
        "facets": n_facets,
        "nodes": int(len(points)),
        "n1": args.n1, "n2": args.n2, "t1": w1, "t2": w2,
        "rate": n_facets * (args.n2 - args.n1) / (w2 - w1),
        "rate_per_cpu_s": n_facets * (args.n2 - args.n1) / max(c2 - c1, 1e-9),
        "cpu_s": c2 - c1,
        "setup_and_warmup_s": t_setup,
        "warmup_step_s": warm,
        "top_force_N": force,
        "dtype": str(state.dtype),
        "load_before": load0, "load_after": loadavg(),
        "devices": [str(d) for d in jax.devices()],
    }
    print("RESULT " + json.dumps(res), flush=True)


# ------------------------------------------------------------------------------------------
# Our side: examples/run_throughput.rs


OURS_RATE = re.compile(r"^\s*(\d+) thread\(s\):\s*([0-9.eE+-]+) / ([0-9.eE+-]+) / ([0-9.eE+-]+)")
OURS_MESO = re.compile(r"^mesostructure .*?(\d+) nodes, (\d+) tets, (\d+) facets")


def parse_ours(text):
    """{threads: (min, median, max)} and the facet count from run_throughput's output."""
    rates, facets = {}, None
    for line in text.splitlines():
        m = OURS_RATE.match(line)
        if m:
            rates[int(m.group(1))] = tuple(float(m.group(g)) for g in (2, 3, 4))
        m = OURS_MESO.match(line)
        if m:
            facets = int(m.group(3))
    return rates, facets


def run_ours(repo, repeats):
    if shutil.which("cargo") is None:
        fail("--ours needs cargo on PATH")
    cmd = ["cargo", "run", "--release", "--example", "run_throughput", "--", str(repeats)]
    print(f"\n== ours: {' '.join(cmd)}  (in {repo})", flush=True)
    proc = subprocess.Popen(cmd, cwd=repo, stdout=subprocess.PIPE, text=True)
    out = []
    for line in proc.stdout:
        sys.stdout.write(line)
        out.append(line)
    if proc.wait() != 0:
        fail(f"run_throughput failed (exit {proc.returncode})")
    rates, facets = parse_ours("".join(out))
    if not rates:
        fail("could not read the rates from run_throughput's output")
    return rates, facets


# ------------------------------------------------------------------------------------------


def main():
    ap = argparse.ArgumentParser(
        description="JAX-LDPM's explicit step vs ldpm's on the same Workbench mesostructure.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--workbench", metavar="PREFIX",
                    help="Workbench file prefix: reads PREFIX-data-{nodes,tets,facets,"
                         "facetsVertices}.dat (e.g. /tmp/wb/ldpm)")
    ap.add_argument("--generate", action="store_true",
                    help="generate the 120×120×200 benchmark prism (seed 1) with `ldpm generate` "
                         "into a temporary directory")
    ap.add_argument("--ldpm", help="the ldpm binary for --generate "
                                   "(default REPO/target/release/ldpm, then ldpm on PATH)")
    ap.add_argument("--size", default="120,120,200", help="prism size for --generate, mm")
    ap.add_argument("--jax-ldpm", help="JAX-LDPM checkout (default $JAX_LDPM)")
    ap.add_argument("--params", help="JAX-LDPM parameter JSON "
                                     f"(default REPO/{PARAMS_REL}, benchmark-2026)")
    ap.add_argument("--n1", type=int, default=200)
    ap.add_argument("--n2", type=int, default=2000)
    ap.add_argument("--warmup", type=int, default=3,
                    help="untimed steps first, at least 2: the first call compiles the step, and "
                         "the second compiles it again (the first adds the force and strain "
                         "arrays to JAX-LDPM's facet pytree)")
    ap.add_argument("--precision", default="f64,f32", help="comma list of f64, f32")
    ap.add_argument("--dt", type=float, default=1e-7, help="time step, s")
    ap.add_argument("--velocity", type=float, default=50.0, help="top platen speed, mm/s")
    ap.add_argument("--ramp", type=float, default=1e-5, help="acceleration ramp time, s")
    ap.add_argument("--platens", choices=("sliding", "bonded"), default="sliding")
    ap.add_argument("--export", metavar="DIR",
                    help="also write the converted mesh in JAX-LDPM's input layout to DIR")
    ap.add_argument("--ours", action="store_true",
                    help="first run `cargo run --release --example run_throughput` in --repo")
    ap.add_argument("--repo", default=REPO_DEFAULT, help="ldpm repository root for --ours")
    ap.add_argument("--repeats", type=int, default=1, help="run_throughput's REPEATS")
    ap.add_argument("--json", metavar="FILE", help="write all results to FILE")
    ap.add_argument("--child", choices=("f64", "f32"), help=argparse.SUPPRESS)
    ap.add_argument("--npz", help=argparse.SUPPRESS)
    ap.add_argument("--jax-ldpm-path", help=argparse.SUPPRESS)
    args = ap.parse_args()

    if args.child:
        child(args)
        return
    if not 0 < args.n1 < args.n2:
        fail("need 0 < N1 < N2")
    if args.warmup < 2:
        fail("--warmup must be at least 2 (the second step compiles again)")
    precisions = [p.strip() for p in args.precision.split(",") if p.strip()]
    if not precisions or any(p not in ("f64", "f32") for p in precisions):
        fail("--precision takes f64, f32 or f64,f32")
    jax_ldpm_path = check_requirements(args)
    params = args.params or os.path.join(args.repo, PARAMS_REL)
    if not os.path.isfile(params):
        fail(f"parameter file {params} not found (pass --params)")
    repo = os.path.abspath(args.repo)

    import numpy
    import jax
    print(f"CPU: {cpu_model()} ({os.cpu_count()} logical CPUs); load average {loadavg()}")
    print(f"Python {platform.python_version()}, jax {jax.__version__}, "
          f"jaxlib {getattr(__import__('jaxlib'), '__version__', '?')}, numpy {numpy.__version__}")
    rev = subprocess.run(["git", "-C", jax_ldpm_path, "rev-parse", "--short", "HEAD"],
                         capture_output=True, text=True).stdout.strip()
    print(f"JAX-LDPM: {jax_ldpm_path} (commit {rev or 'unknown'}); XLA_FLAGS="
          f"{os.environ.get('XLA_FLAGS', '(unset)')}")

    ours, ours_facets = None, None
    tmp = tempfile.mkdtemp(prefix="jax-side-by-side-")
    try:
        if args.ours:
            ours, ours_facets = run_ours(repo, args.repeats)
        prefix = args.workbench
        if prefix is None and args.ours:
            prefix = os.path.join(repo, "target", "run-throughput", "workbench", "ldpm")
        if prefix is None and args.generate:
            exe = args.ldpm or os.path.join(repo, "target", "release", "ldpm")
            if not os.path.isfile(exe):
                exe = shutil.which("ldpm")
            if not exe:
                fail("--generate: no ldpm binary (pass --ldpm)")
            cmd = [exe, "generate", "--shape", "prism", "--size", args.size, "--d0", "6",
                   "--da", "12", "--fuller", "0.5", "--cement", "375", "--wc", "0.4",
                   "--air", "0.03", "--seed", "1", "--out", os.path.join(tmp, "wb")]
            print("$ " + " ".join(cmd), flush=True)
            subprocess.run(cmd, check=True)
            prefix = os.path.join(tmp, "wb", "ldpm")
        if prefix is None:
            fail("say which mesostructure: --workbench PREFIX, --generate, or --ours")

        t = time.perf_counter()
        points, cells, data, verts = convert_workbench(prefix)
        print(f"mesostructure {prefix}: {len(points)} nodes, {len(cells)} tets, "
              f"{12 * len(cells)} facets (read in {time.perf_counter() - t:.1f} s)")
        if args.export:
            export_jax_layout(args.export, points, cells, data, verts)
            print(f"wrote JAX-LDPM input layout to {args.export}")
        npz = os.path.join(tmp, "mesh.npz")
        numpy.savez(npz, points=points, cells=cells, data=data, verts=verts)

        results = []
        for prec in precisions:
            cmd = [sys.executable, os.path.abspath(__file__), "--child", prec, "--npz", npz,
                   "--jax-ldpm-path", jax_ldpm_path, "--params", params,
                   "--n1", str(args.n1), "--n2", str(args.n2), "--warmup", str(args.warmup),
                   "--dt", repr(args.dt), "--velocity", repr(args.velocity),
                   "--ramp", repr(args.ramp), "--platens", args.platens]
            print(f"\n== JAX-LDPM {prec}: {args.warmup} warm-up steps, then N1 = {args.n1}, "
                  f"N2 = {args.n2} ({args.platens} platens, dt = {args.dt:g} s)", flush=True)
            proc = subprocess.run(cmd, stdout=subprocess.PIPE, text=True)
            res = None
            for line in proc.stdout.splitlines():
                if line.startswith("RESULT "):
                    res = json.loads(line[7:])
            if proc.returncode != 0 or res is None:
                sys.stdout.write(proc.stdout)
                fail(f"JAX-LDPM {prec} run failed (exit {proc.returncode})")
            warm = ", ".join(f"{w:.2f}" for w in res["warmup_step_s"])
            print(f"  {res['facets']} facets, dtype {res['dtype']}, set-up + warm-up "
                  f"{res['setup_and_warmup_s']:.1f} s (warm-up steps {warm} s); "
                  f"t({args.n1}) = {res['t1']:.2f} s, "
                  f"t({args.n2}) = {res['t2']:.2f} s")
            print(f"  → {res['rate']:.3e} facet updates/s wall "
                  f"({res['rate_per_cpu_s']:.3e} per CPU-second; load {res['load_before']} → "
                  f"{res['load_after']}); top platen force after {args.warmup + args.n2} steps "
                  f"{res['top_force_N']:.4g} N", flush=True)
            results.append(res)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    print("\nsummary (facet updates per second, wall):")
    for r in results:
        print(f"  JAX-LDPM {r['precision']}: {r['rate']:.3e}")
    if ours:
        if ours_facets is not None and results and ours_facets != results[0]["facets"]:
            print(f"  warning: ours ran {ours_facets} facets, JAX-LDPM {results[0]['facets']}")
        for th, (lo, med, hi) in sorted(ours.items()):
            print(f"  ldpm, {th} thread(s): {med:.3e} (median; {lo:.3e} – {hi:.3e})")
        for th, (_, med, _) in sorted(ours.items()):
            for r in results:
                print(f"  ratio ldpm {th} thread(s) / JAX-LDPM {r['precision']}: "
                      f"{med / r['rate']:.1f}×")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"cpu": cpu_model(), "jax": jax.__version__, "jax_ldpm": jax_ldpm_path,
                       "results": results, "ours": ours}, f, indent=2)


if __name__ == "__main__":
    main()
