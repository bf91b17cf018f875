#!/usr/bin/env python3
"""Checks of a finished run file (issue 7, numerical stress tests), standard library only.

    benchmarks/stress/check_run.py RUN.h5 [--edmd PATH]
    benchmarks/stress/check_run.py --self-test

Reads the file with h5dump (text for attributes, raw little-endian binary for the final
positions) and `edmd summary`, and prints one line per check:
  nan      no NaN/Inf anywhere in the file (the full h5dump text is scanned)
  overlap  smallest pair distance in the final configuration, minimum image with the
           Lees-Edwards offset of /particles/all/box (attribute lees_edwards_offset);
           fails if a pair is closer than 1 - 1e-9 sigma
  balance  energy_balance = S*gammadot - Gamma against its error (fails beyond 3 errors)
  rate     collisions, wall seconds and collisions/s from /diagnostics
Exit code 0 if every check passed, 1 otherwise.

The pair search bins the particles in columns along x (cells in y and z only, >= 1 sigma
wide), so a Lees-Edwards shift in x never moves a partner out of the scanned cells; every
candidate pair then takes its minimum image explicitly. Independent of the engine's code.
"""
import array
import math
import os
import re
import subprocess
import sys
import tempfile

TOL = 1e-9  # allowed overlap depth, sigma


def h5dump_text(args):
    return subprocess.run(["h5dump"] + args, check=True, capture_output=True, text=True).stdout


def attribute(path, name, fmt="%.17g"):
    txt = h5dump_text(["-m", fmt, "-a", name, path])
    m = re.search(r"DATA \{(.*?)\}", txt, flags=re.S)
    if not m:
        raise RuntimeError(f"attribute {name} not found in {path}")
    vals = re.findall(r"\(\d+\):\s*([^,\n]*)", m.group(1))
    return [v.strip().strip('"') for v in vals]


def positions(path):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "pos.bin")
        subprocess.run(["h5dump", "-d", "/particles/all/position/value", "-b", "LE", "-o", out, path],
                       check=True, capture_output=True)
        a = array.array("d")
        with open(out, "rb") as f:
            a.frombytes(f.read())
    if sys.byteorder != "little":
        a.byteswap()
    n = len(a) // 3
    return [(a[3 * i], a[3 * i + 1], a[3 * i + 2]) for i in range(n)]


def min_image(L, delta, dx, dy, dz):
    """r_i - r_j; the image above (z + Lz) is displaced by +delta in x."""
    if dz > 0.5 * L[2]:
        dz -= L[2]
        dx -= delta
    elif dz < -0.5 * L[2]:
        dz += L[2]
        dx += delta
    dx -= L[0] * round(dx / L[0])
    dy -= L[1] * round(dy / L[1])
    return dx, dy, dz


def closest_pairs(pos, L, origin, delta):
    """Smallest pair distance and the list of pairs closer than 1 - TOL."""
    ny, nz = int(L[1]), int(L[2])  # cells >= 1 sigma wide
    cells = {}
    for i, (x, y, z) in enumerate(pos):
        cy = int((y - origin[1]) / L[1] * ny) % ny
        cz = int((z - origin[2]) / L[2] * nz) % nz
        cells.setdefault((cy, cz), []).append(i)
    dmin2, bad = float("inf"), []
    for (cy, cz), members in cells.items():
        for oy in (-1, 0, 1):
            for oz in (-1, 0, 1):
                other = cells.get(((cy + oy) % ny, (cz + oz) % nz))
                if not other:
                    continue
                for i in members:
                    xi, yi, zi = pos[i]
                    for j in other:
                        if j <= i:
                            continue
                        xj, yj, zj = pos[j]
                        dx, dy, dz = min_image(L, delta, xi - xj, yi - yj, zi - zj)
                        d2 = dx * dx + dy * dy + dz * dz
                        if d2 < dmin2:
                            dmin2 = d2
                        if d2 < (1.0 - TOL) ** 2:
                            bad.append((i, j, math.sqrt(d2)))
    # A pair of neighbouring cells is visited from both cells; keep each pair once.
    return math.sqrt(dmin2), sorted(set(bad))


def check(path, edmd):
    ok = True
    # 1. NaN / Inf anywhere.
    txt = h5dump_text(["-m", "%.17g", path])
    hits = re.findall(r"(?<![A-Za-z_])-?(nan|inf)(?![A-Za-z_])", txt, flags=re.IGNORECASE)
    print(f"nan      {'PASS' if not hits else 'FAIL'}  NaN/Inf tokens in the h5dump text: {len(hits)}"
          f" ({len(txt)} characters scanned)")
    ok &= not hits
    # 2. Overlaps in the final configuration.
    L = [float(v) for v in attribute(path, "/particles/all/box/edges")]
    origin = [float(v) for v in attribute(path, "/particles/all/box/origin")]
    delta = float(attribute(path, "/particles/all/box/lees_edwards_offset")[0])
    pos = positions(path)
    for p in pos:
        if not all(math.isfinite(c) for c in p):
            ok = False
    dmin, bad = closest_pairs(pos, L, origin, delta)
    status = "PASS" if not bad else "FAIL"
    print(f"overlap  {status}  N = {len(pos)}, Lees-Edwards offset {delta:.17g}, smallest pair distance"
          f" {dmin:.15f} (1 - d = {1 - dmin:.3e}), pairs closer than 1 - 1e-9: {len(bad)}")
    for i, j, d in bad[:10]:
        print(f"         pair {i} {j} distance {d:.15f}")
    ok &= not bad
    # 3. Energy balance.
    summ = subprocess.run([edmd, "summary", path], check=True, capture_output=True, text=True).stdout
    res = {ln.split()[0]: (float(ln.split()[1]), float(ln.split()[2])) for ln in summ.splitlines() if ln.strip()}
    eb, ebe = res["energy_balance"]
    gam = res["dissipation_rate"][0]
    nerr = abs(eb) / ebe if ebe > 0 else float("inf")
    status = "PASS" if nerr <= 3 else "FAIL"
    print(f"balance  {status}  S*gammadot - Gamma = {eb:.6g} +- {ebe:.3g} ({nerr:.2f} errors;"
          f" {eb / gam:+.2e} of Gamma = {gam:.6g})")
    ok &= nerr <= 3
    for k in ("temperature", "shear_stress", "normal_stress", "stress_ratio", "dissipation_rate",
              "collision_frequency", "stationary", "uniform"):
        if k in res:
            print(f"result   {k} {res[k][0]:.9g} +- {res[k][1]:.3g}")
    # 4. Counters and rate.
    def diag(name):
        try:
            return attribute(path, "/diagnostics/" + name)[0]
        except (RuntimeError, subprocess.CalledProcessError):
            return "?"
    print(f"rate     production collisions {diag('production/collisions')}, production wall"
          f" {diag('production_wall_seconds')} s, total wall {diag('total_wall_seconds')} s,"
          f" {diag('collisions_per_second')} collisions/s, stopped on {diag('production_stopped_on')}")
    print(f"verdict  {'ALL PASS' if ok else 'FAILED'}")
    return ok


def self_test():
    """The overlap search finds a planted overlap across the sheared boundary (and only it)."""
    L, origin, delta = [20.0, 10.0, 40.0], [0.0, 0.0, -20.0], 7.3
    # A simple cubic lattice of spacing 1.25 (no contacts) ...
    pos = [(0.1 + 1.25 * a, 0.1 + 1.25 * b, -19.9 + 1.25 * c) for a in range(16) for b in range(8)
           for c in range(32)]
    dmin, bad = closest_pairs(pos, L, origin, delta)
    assert not bad and abs(dmin - 1.25) < 1e-12, (dmin, bad)
    # ... plus one particle just below the top, whose image partner near the bottom sits at
    # x + delta - Lx... : place j at (x_i - delta + 0.3, y_i, z_i - Lz + 0.95).
    xi, yi, zi = 5.0, 5.6, 19.95
    xj = (xi - delta + 0.3) % L[0]
    zj = zi - L[2] + 0.95 - 1e-3  # distance sqrt(0.3^2 + 0.949^2) = 0.9953 < 1
    pos2 = [(xi, yi, zi), (xj, yi, zj), (15.0, 2.0, 0.0)]
    dmin, bad = closest_pairs(pos2, L, origin, delta)
    expect = math.hypot(0.3, 0.949)
    assert len(bad) == 1 and abs(dmin - expect) < 1e-12, (dmin, bad)
    # Without the offset the same pair is far apart: the offset is what the check relies on.
    dmin0, bad0 = closest_pairs(pos2, L, origin, 0.0)
    assert not bad0 and dmin0 > 1.5, (dmin0, bad0)
    print("self-test PASS: planted Lees-Edwards overlap found (d = %.6f), none on a lattice" % dmin)


if __name__ == "__main__":
    if len(sys.argv) >= 2 and sys.argv[1] == "--self-test":
        self_test()
        sys.exit(0)
    if len(sys.argv) < 2:
        print(__doc__)
        sys.exit(2)
    here = os.path.dirname(os.path.abspath(__file__))
    edmd = os.path.join(here, "..", "..", "build", "release", "engine", "edmd")
    if "--edmd" in sys.argv:
        edmd = sys.argv[sys.argv.index("--edmd") + 1]
    sys.exit(0 if check(sys.argv[1], os.environ.get("EDMD", edmd)) else 1)
