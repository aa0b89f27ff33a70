#!/usr/bin/env python3
"""Run the impact deck (impact.in) in LAMMPS on a sample data file and report its
cost per bond-step; optionally compare it with shatter's SHATTER_BENCH line.

The stiffnesses, breaking limits and contact constants are derived here from
shatter's material parameters (defaults = crates/shatter-3d/src/impact_default.toml)
and the geometry of the sample (the mean bond length); README.md explains the
mapping. Standard library only; LAMMPS is launched as `mpirun -np N lmp`.

Prints one machine-readable line

    LAMMPS_BENCH ranks=2 steps=... particles=... bonds=... loop_s=... ns_per_bond_step=... ns_per_particle_step=...

and, with --shatter-output, the ratio to shatter's run on the same number of cores.
"""

import argparse
import math
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def fail(msg):
    print("run.py: error: " + msg, file=sys.stderr)
    sys.exit(1)


def read_sample(path):
    """Count atoms and bonds of a LAMMPS data file and measure its bonds.

    Returns a dict with particles, bonds, mean/max bond length, the plate
    height min(z - r) and the largest diameter.
    """
    try:
        f = open(path)
    except OSError as e:
        fail("cannot read the data file %s: %s" % (path, e))
    with f:
        lines = f.read().splitlines()
    n_atoms = n_bonds = None
    section = None
    pos, diam = {}, {}
    bond_pairs = []
    for line in lines[1:]:
        s = line.split("#", 1)[0].strip()
        if not s:
            continue
        words = s.split()
        if section is None:
            if len(words) == 2 and words[1] == "atoms":
                n_atoms = int(words[0])
                continue
            if len(words) == 2 and words[1] == "bonds":
                n_bonds = int(words[0])
                continue
        if words[0] in ("Atoms", "Velocities", "Bonds", "Masses", "Bond", "Pair"):
            section = words[0]
            continue
        if section == "Atoms":
            if len(words) < 8:
                fail("%s: Atoms line %r is not 'id mol type diameter density x y z'" % (path, line))
            i = int(words[0])
            diam[i] = float(words[3])
            pos[i] = (float(words[5]), float(words[6]), float(words[7]))
        elif section == "Bonds":
            bond_pairs.append((int(words[2]), int(words[3])))
    if n_atoms is None or n_bonds is None:
        fail("%s: no 'N atoms' / 'N bonds' header: not a LAMMPS data file of the bench" % path)
    if len(pos) != n_atoms or len(bond_pairs) != n_bonds:
        fail(
            "%s: header says %d atoms, %d bonds but the file holds %d, %d"
            % (path, n_atoms, n_bonds, len(pos), len(bond_pairs))
        )
    if n_bonds == 0:
        fail("%s: the sample has no bonds" % path)
    lengths = [math.dist(pos[i], pos[j]) for i, j in bond_pairs]
    return {
        "particles": n_atoms,
        "bonds": n_bonds,
        "mean_bond_length": sum(lengths) / len(lengths),
        "max_bond_length": max(lengths),
        "plate_z": min(pos[i][2] - 0.5 * diam[i] for i in pos),
        "max_diameter": max(diam.values()),
    }


def lammps_variables(a, sample):
    """The -var values of impact.in from shatter's parameters (README.md, 'Parameter mapping')."""
    d = a.beam_diameter
    area = math.pi * d**2 / 4.0
    inertia = math.pi * d**4 / 64.0
    polar = math.pi * d**4 / 32.0
    l = sample["mean_bond_length"]
    e, g = a.beam_youngs_modulus, a.beam_shear_modulus
    theta_th = math.radians(a.bend_threshold_deg)
    # Plate: shatter's wall contact has its own effective modulus E*_w
    # (plate.contact_modulus); LAMMPS's wall uses E_eff = E/(2(1-nu^2)) with the
    # E, nu given to the fix, so give it E = 2(1-nu_p^2) E*_w.
    e_star_wall = a.plate_contact_modulus
    ew = 2.0 * (1.0 - a.particle_poisson_ratio**2) * e_star_wall
    huge = 1.0e30
    v = {
        "data": os.path.abspath(a.data),
        "warmup": a.warmup,
        "steps": a.steps,
        "dt": a.dt,
        # normalize yes: LAMMPS uses kr/r0 and ks/r0 per bond.
        "kr": e * area,  # -> E A / l0 for every bond, exactly
        "ks": 12.0 * e * inertia / l**2,  # -> 12 E I / (l_mean^2 l0) ~ 12 E I / l^3
        "kt": g * polar / l,
        "kb": e * inertia / l,
        "fcr": e * area * a.strain_threshold,
        "fcs": 12.0 * e * inertia * theta_th / l**2,
        "tcb": 2.0 * e * inertia * theta_th / l,
        "tct": huge,  # shatter's rule has no torsion term
        "brk": "yes" if a.breaking else "no",
        "ep": a.particle_youngs_modulus,
        "nup": a.particle_poisson_ratio,
        "gn": a.normal_damping,
        "xgt": a.tangential_damping / a.normal_damping if a.normal_damping > 0 else 0.0,
        "mu": a.friction_coefficient,
        "ew": ew,
        "nuw": a.particle_poisson_ratio,
        "gnw": a.plate_normal_damping,
        "zwall": sample["plate_z"],
        "skin": a.skin,
        "commcut": 1.10 * sample["max_bond_length"] + a.skin,  # 10 % stretch allowed
        "thermo": a.warmup + a.steps,  # first and last step of each run only
    }
    if not a.breaking:
        # 'break no' makes LAMMPS stop with an error at B >= 1: no limit at all.
        for k in ("fcr", "fcs", "tcb", "tct"):
            v[k] = huge
    if a.breaking and (v["fcr"] <= 0 or v["fcs"] <= 0 or v["tcb"] <= 0):
        fail("breaking limits must be > 0 (strain_threshold, bend_threshold_deg)")
    return v


def find_launcher(a):
    venv_bin = os.path.join(os.path.dirname(HERE), ".venv", "bin")
    mpirun = a.mpirun or shutil.which("mpirun", path=venv_bin) or shutil.which("mpirun")
    lmp = a.lmp or shutil.which("lmp", path=venv_bin) or shutil.which("lmp")
    if not mpirun:
        fail("no mpirun found (looked in bench/.venv/bin and PATH); run bench/run_impact_bench.sh once to create the venv")
    if not lmp:
        fail("no lmp executable found (looked in bench/.venv/bin and PATH); pip install 'lammps[mpi]==2025.7.22.4.0'")
    return mpirun, lmp


def parse_log(path):
    try:
        text = open(path).read()
    except OSError as e:
        fail("LAMMPS wrote no log %s: %s" % (path, e))
    # The last run of the deck is the timed one (the first may be the warm-up).
    loops = list(re.finditer(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text))
    m = loops[-1] if loops else None
    if not m:
        fail("no 'Loop time of ...' line in %s: did the run finish?" % path)
    # Last thermo row before the loop time: step atoms ke bond_ends (impact.in).
    rows = [l.split() for l in text[: m.start()].splitlines()]
    rows = [r for r in rows if len(r) == 4 and r[0].isdigit()]
    intact = int(float(rows[-1][3]) / 2) if rows else -1
    after = text[m.start() :]
    nb = re.search(r"Neighbor list builds = (\d+)", after)
    cpu = re.search(r"([0-9.]+)% CPU use with", after)
    return {
        "loop_s": float(m.group(1)),
        "procs": int(m.group(2)),
        "steps": int(m.group(3)),
        "atoms": int(m.group(4)),
        "intact_bonds": intact,
        "neighbor_builds": int(nb.group(1)) if nb else -1,
        "cpu_use_pct": float(cpu.group(1)) if cpu else -1.0,
    }


def parse_shatter(path, threads):
    """The last SHATTER_BENCH line of shatter's output with the given thread
    count (with `--kernels A,B` shatter prints one per kernel: the last one's)."""
    try:
        text = open(path).read()
    except OSError as e:
        fail("cannot read shatter's output %s: %s" % (path, e))
    found = None
    for line in text.splitlines():
        if not line.startswith("SHATTER_BENCH"):
            continue
        fields = dict(w.split("=", 1) for w in line.split()[1:] if "=" in w)
        if fields.get("threads") == str(threads):
            found = fields
    if found is not None:
        return found
    fail("no 'SHATTER_BENCH threads=%d ...' line in %s" % (threads, path))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("data", help="LAMMPS data file of the sample (atom_style bpm/sphere)")
    ap.add_argument("--steps", type=int, default=2000, help="timed steps (default 2000, as shatter bench)")
    ap.add_argument(
        "--warmup", type=int, default=200, help="untimed steps before them, from the impact (default 200, as shatter bench)"
    )
    ap.add_argument("--ranks", type=int, default=2, help="MPI ranks (default 2)")
    ap.add_argument("--workdir", default=None, help="folder for log and screen output (default: next to the data file)")
    ap.add_argument("--mpirun", default=None, help="mpirun to use (default: bench/.venv/bin, then PATH)")
    ap.add_argument("--lmp", default=None, help="LAMMPS executable (default: bench/.venv/bin, then PATH)")
    ap.add_argument("--shatter-output", default=None, help="file with shatter's SHATTER_BENCH lines: print the ratio")
    ap.add_argument("--no-breaking", dest="breaking", action="store_false", help="bonds never break (bpm 'break no')")
    g = ap.add_argument_group("shatter parameters (defaults = impact_default.toml)")
    g.add_argument("--dt", type=float, default=1.0e-8)
    g.add_argument("--skin", type=float, default=0.05e-3)
    g.add_argument("--beam-youngs-modulus", type=float, default=6.0e9)
    g.add_argument("--beam-shear-modulus", type=float, default=6.0e9)
    g.add_argument("--beam-diameter", type=float, default=0.5e-3)
    g.add_argument("--strain-threshold", type=float, default=0.03)
    g.add_argument("--bend-threshold-deg", type=float, default=3.0)
    g.add_argument("--particle-youngs-modulus", type=float, default=3.0e9)
    g.add_argument("--particle-poisson-ratio", type=float, default=0.2)
    g.add_argument("--friction-coefficient", type=float, default=1.0)
    g.add_argument("--normal-damping", type=float, default=0.25)
    g.add_argument("--tangential-damping", type=float, default=0.05)
    g.add_argument("--plate-contact-modulus", type=float, default=2.0e11)
    g.add_argument("--plate-normal-damping", type=float, default=0.25)
    a = ap.parse_args()
    if a.steps < 1:
        fail("--steps must be >= 1, got %d" % a.steps)
    if a.warmup < 0:
        fail("--warmup must be >= 0, got %d" % a.warmup)
    if a.ranks < 1:
        fail("--ranks must be >= 1, got %d" % a.ranks)

    sample = read_sample(a.data)
    v = lammps_variables(a, sample)
    mpirun, lmp = find_launcher(a)
    workdir = os.path.abspath(a.workdir or os.path.dirname(os.path.abspath(a.data)))
    os.makedirs(workdir, exist_ok=True)
    log = os.path.join(workdir, "log.lammps")
    screen = os.path.join(workdir, "screen.lammps")
    cmd = [mpirun, "-np", str(a.ranks), lmp, "-in", os.path.join(HERE, "impact.in"), "-log", log, "-screen", screen]
    for k, val in v.items():
        cmd += ["-var", k, "%.17g" % val if isinstance(val, float) else str(val)]
    print(
        "LAMMPS: %d particles, %d bonds (mean length %.4g m, longest %.4g m), %d warm-up + %d timed steps on %d ranks"
        % (
            sample["particles"],
            sample["bonds"],
            sample["mean_bond_length"],
            sample["max_bond_length"],
            a.warmup,
            a.steps,
            a.ranks,
        ),
        file=sys.stderr,
    )
    print(
        "LAMMPS: bond_coeff kr=%.4g ks=%.4g kt=%.4g kb=%.4g fcr=%.4g fcs=%.4g tcb=%.4g; plate at z=%.6g m"
        % (v["kr"], v["ks"], v["kt"], v["kb"], v["fcr"], v["fcs"], v["tcb"], v["zwall"]),
        file=sys.stderr,
    )
    env = dict(os.environ, OMP_NUM_THREADS="1")
    # Open MPI refuses to start as root without these; MPICH ignores them.
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    rc = subprocess.call(cmd, env=env, cwd=workdir)
    if rc != 0:
        tail = ""
        for p in (screen, log):
            if os.path.exists(p):
                tail = "".join(open(p).readlines()[-15:])
                break
        fail("LAMMPS exited with status %d; last lines of its output:\n%s" % (rc, tail))

    r = parse_log(log)
    procs, steps, atoms = r["procs"], r["steps"], r["atoms"]
    ns_bond = r["loop_s"] / (steps * sample["bonds"]) * 1e9
    ns_part = r["loop_s"] / (steps * atoms) * 1e9
    print(
        "LAMMPS_BENCH ranks=%d steps=%d particles=%d bonds=%d loop_s=%.6g ns_per_bond_step=%.4g "
        "ns_per_particle_step=%.4g intact_bonds_at_end=%d neighbor_builds=%d cpu_use_pct=%.1f"
        % (
            procs,
            steps,
            atoms,
            sample["bonds"],
            r["loop_s"],
            ns_bond,
            ns_part,
            r["intact_bonds"],
            r["neighbor_builds"],
            r["cpu_use_pct"],
        )
    )
    if 0 <= r["cpu_use_pct"] < 90:
        print(
            "warning: LAMMPS had only %.0f%% of its %d cores: the machine was busy, the timing is noise"
            % (r["cpu_use_pct"], procs),
            file=sys.stderr,
        )
    if a.shatter_output:
        s = parse_shatter(a.shatter_output, a.ranks)
        try:
            s_ns = float(s["ns_per_beam_step"])
        except (KeyError, ValueError):
            fail("shatter's SHATTER_BENCH line has no numeric ns_per_beam_step: %r" % s)
        if s.get("steps") and int(s["steps"]) != steps:
            print("warning: shatter ran %s steps, LAMMPS %d" % (s["steps"], steps), file=sys.stderr)
        if s.get("beams") and int(s["beams"]) != sample["bonds"]:
            print("warning: shatter has %s beams, the data file %d bonds" % (s["beams"], sample["bonds"]), file=sys.stderr)
        ratio = ns_bond / s_ns
        verdict = "shatter is %.3gx faster" % ratio if ratio >= 1 else "LAMMPS is %.3gx faster" % (1 / ratio)
        print("SHATTER ns_per_beam_step = %.4g (threads=%d)" % (s_ns, a.ranks))
        print("LAMMPS  ns_per_bond_step = %.4g (ranks=%d)" % (ns_bond, procs))
        print("RATIO lammps_ns_per_bond_step / shatter_ns_per_bond_step = %.3g (%s)" % (ratio, verdict))


if __name__ == "__main__":
    main()
