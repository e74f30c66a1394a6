"""The Pinocchio oracle for the URDF import: reference values and Pinocchio's speed on models/urdf/*.urdf.

For each robot (panda, ur5, human) it loads models/urdf/<robot>.urdf with `pinocchio.buildModelFromUrdf` (fixed
base, gravity -9.81 along z), draws 20 states from a fixed seed and writes tests/reference/<robot>.txt with
M (crba, symmetrised), nle = h + g (nonLinearEffects), g (computeGeneralizedGravity) and
rnea = M qdd + h + g, all in the URDF's listing order of moving joints (the importer's coordinate order), which
is not Pinocchio's depth-first order. Then it times crba + nonLinearEffects per call in C++
(pinocchio_urdf.cpp, compiled against the wheel's headers as peers.py compiles pinocchio_chain.cpp), and ours,
`mass_matrix_bias_gravity` from `benchmarks ns` and `benchmarks ns --short`, in the same run: a table of the
ratios of the medians and of the fastest short batches (about 20 µs each, 2,000 of them on each side).

Run it through the peers' virtual environment: `benchmarks/peers/run urdf [--no-timing] [--repeats 7] [--rounds K]`
from the workspace root (README.md, "The URDF robots"). With `--rounds K` Pinocchio and ours are timed alternately
K times (each round printed); the result is the median of each side's medians and the fastest of its fastest
batches, every round kept in the JSON.

The reference file format (text, so that the Rust test needs no JSON dependency): '#' lines are comments;
every other line is a key followed by whitespace-separated values:
  robot NAME | nv N | urdf_joints NAMES (the importer's order) | pinocchio_joints NAMES (Pinocchio's v order)
  | pinocchio_index I... (for URDF joint k, its index in Pinocchio's v) | states K
then per state: state S | q ... | qd ... | qdd ... | M (N*N, row-major) | nle ... | g ... | rnea ...
Floats are Python reprs (shortest round-trip), so they parse back to the same f64.
"""

import argparse
import json
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402  (the compiler flags, the wheel's layout and the run helper)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ROBOTS = ["panda", "ur5", "human"]
STATES = 20
SEED = 11  # issue 11
MOVING = ("revolute", "prismatic", "continuous")


def urdf_joint_order(path):
    """The moving joints in the URDF's listing order, with their types."""
    tree = ET.parse(path)
    out = []
    for j in tree.getroot().iter("joint"):
        if j.get("type") in MOVING:
            if j.get("type") == "continuous":
                raise SystemExit(f"{path}: continuous joint {j.get('name')} has nq = 2 in Pinocchio; use revolute")
            out.append((j.get("name"), j.get("type")))
    return out


def chain_model(n):
    """The benchmark chain of pinocchio_chain.cpp (and models/chain_<n>.toml), built in Python: a check of the
    Rust test's harness against a generated module that exists today (tests/reference/chain_<n>.txt)."""
    model = pin.Model()
    parent, prev_l = 0, 0.0
    for i in range(1, n + 1):
        m, l = 1.0 + 0.1 * i, 0.2 + 0.01 * i
        inertia = np.diag([0.02 + 0.002 * i, 0.01 + 0.001 * i, 0.025 + 0.002 * i])
        placement = pin.SE3(np.eye(3), np.array([0.0, -2.0 * prev_l, 0.0]))
        joint = pin.JointModelRZ() if i % 2 == 1 else pin.JointModelRX()
        jid = model.addJoint(parent, joint, placement, f"q{i}")
        model.appendBodyToJoint(jid, pin.Inertia(m, np.array([0.0, -l, 0.0]), inertia), pin.SE3.Identity())
        parent, prev_l = jid, l
    model.gravity.linear = np.array([0.0, -9.81, 0.0])
    return model, [(f"q{i}", "revolute") for i in range(1, n + 1)]


def reference(robot):
    if robot.startswith("chain_"):
        path = "the benchmark chain of benchmarks/peers/pinocchio_chain.cpp (gravity -9.81 along y)"
        model, urdf = chain_model(int(robot.split("_")[1]))
    else:
        path = os.path.join(ROOT, "models", "urdf", robot + ".urdf")
        model = pin.buildModelFromUrdf(path)
        assert np.allclose(model.gravity.linear, [0, 0, -9.81]) and np.allclose(model.gravity.angular, 0)
        urdf = urdf_joint_order(path)
    data = model.createData()
    assert model.nq == model.nv, f"{robot}: nq != nv"
    n = model.nv
    assert len(urdf) == n, f"{robot}: {len(urdf)} moving joints in the URDF, nv = {n}"
    # Pinocchio's v order: joints 1.. in model order, each one dof here.
    pin_names = [model.names[j] for j in range(1, model.njoints)]
    for j in range(1, model.njoints):
        assert model.joints[j].nv == 1 and model.joints[j].idx_v == j - 1, f"{robot}: joint {model.names[j]}"
    index = [pin_names.index(name) for name, _ in urdf]  # URDF joint k -> Pinocchio's v index

    rng = np.random.default_rng(SEED)
    lines = [
        f"# Pinocchio {pin.__version__} reference values for "
        + (f"models/urdf/{robot}.urdf" if not robot.startswith("chain_") else path) + ", written by",
        "# benchmarks/peers/urdf_pinocchio.py (see its docstring for the format). Do not edit.",
        f"# {STATES} states from numpy.random.default_rng({SEED}): revolute q in [-1, 1], prismatic q in",
        "# [0.005, 0.035] (inside the limits [0, 0.04]), qd and qdd in [-1, 1]; all vectors in URDF joint order.",
        "# M = crba (symmetrised), nle = nonLinearEffects = h + g, g = computeGeneralizedGravity, rnea = M qdd + h + g;",
        "# fixed base; gravity " + ("(0, -9.81, 0)" if robot.startswith("chain_") else "(0, 0, -9.81)") + ".",
        f"robot {robot}",
        f"nv {n}",
        "urdf_joints " + " ".join(name for name, _ in urdf),
        "pinocchio_joints " + " ".join(pin_names),
        "pinocchio_index " + " ".join(str(i) for i in index),
        f"states {STATES}",
    ]
    worst = 0.0
    for s in range(STATES):
        q_u = np.empty(n)
        for k, (_, kind) in enumerate(urdf):
            q_u[k] = rng.uniform(0.005, 0.035) if kind == "prismatic" else rng.uniform(-1, 1)
        qd_u = rng.uniform(-1, 1, n)
        qdd_u = rng.uniform(-1, 1, n)
        # URDF order -> Pinocchio order.
        q, qd, qdd = np.empty(n), np.empty(n), np.empty(n)
        q[index], qd[index], qdd[index] = q_u, qd_u, qdd_u
        m = pin.crba(model, data, q).copy()
        m = np.triu(m) + np.triu(m, 1).T
        nle = pin.nonLinearEffects(model, data, q, qd).copy()
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        tau = pin.rnea(model, data, q, qd, qdd).copy()
        # Self-checks: rnea = M qdd + nle, nle(q, 0) = g.
        worst = max(worst, np.abs(m @ qdd + nle - tau).max() / max(1, np.abs(tau).max()))
        worst = max(worst, np.abs(pin.nonLinearEffects(model, data, q, np.zeros(n)) - g).max() / max(1, np.abs(g).max()))
        # Pinocchio order -> URDF order.
        m_u = m[np.ix_(index, index)]
        lines += [f"state {s}",
                  "q " + " ".join(repr(float(x)) for x in q_u),
                  "qd " + " ".join(repr(float(x)) for x in qd_u),
                  "qdd " + " ".join(repr(float(x)) for x in qdd_u),
                  "M " + " ".join(repr(float(x)) for x in m_u.reshape(-1)),
                  "nle " + " ".join(repr(float(x)) for x in nle[index]),
                  "g " + " ".join(repr(float(x)) for x in g[index]),
                  "rnea " + " ".join(repr(float(x)) for x in tau[index])]
    assert worst < 1e-12, f"{robot}: Pinocchio's own identities fail by {worst:g}"
    out = os.path.join(ROOT, "tests", "reference", robot + ".txt")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"{robot}: nv = {n}, depth-first order {'differs from' if index != list(range(n)) else 'equals'} the URDF "
          f"order; wrote {os.path.relpath(out, ROOT)} (self-check {worst:.1e})", flush=True)
    return path, model


def build_timer():
    """Compile pinocchio_urdf.cpp with the flags and Pinocchio definitions peers.py uses for the chain."""
    prefix = peers.cmeel_prefix()
    src = os.path.join(HERE, "pinocchio_urdf.cpp")
    exe = os.path.join(peers.BUILD, "pinocchio_urdf")
    lib = os.path.join(prefix, "lib")
    cmd = (["g++", "-std=c++17"] + peers.CFLAGS + peers.PIN_DEFINES
           + ["-I" + os.path.join(prefix, "include"), "-I" + os.path.join(prefix, "include", "eigen3"),
              src, "-o", exe, "-L" + lib, "-Wl,-rpath," + lib, "-lpinocchio_default"])
    import hashlib
    import importlib.metadata as md
    key = hashlib.sha256((open(src).read() + " ".join(cmd) + md.version("pin")).encode()).hexdigest()
    stamp = exe + ".key"
    if os.path.exists(exe) and os.path.exists(stamp) and open(stamp).read() == key:
        print("pinocchio: reusing build/pinocchio_urdf", flush=True)
        return exe
    print("pinocchio: compiling pinocchio_urdf.cpp (about 1.5 minutes on a quiet machine, 15 under a load of 12) ...", flush=True)
    peers.run(cmd, "compiling pinocchio_urdf.cpp")
    with open(stamp, "w") as fh:
        fh.write(key)
    return exe


def model_description(model):
    """The Pinocchio model as plain numbers for the C++ timer (which rebuilds it with addJoint and
    appendBodyToJoint, so that no URDF parser library compiled at other flags is involved): per joint its parent,
    kind (RX, RY, RZ, RU = revolute about an axis, PX, PY, PZ, PU), axis, placement and its body's inertia."""
    out = [str(model.njoints - 1)]
    for j in range(1, model.njoints):
        jm = model.joints[j]
        short = jm.shortname()
        kinds = {"JointModelRX": ("R", [1, 0, 0]), "JointModelRY": ("R", [0, 1, 0]), "JointModelRZ": ("R", [0, 0, 1]),
                 "JointModelPX": ("P", [1, 0, 0]), "JointModelPY": ("P", [0, 1, 0]), "JointModelPZ": ("P", [0, 0, 1])}
        if short in kinds:
            kind, axis = kinds[short]
            kind += "XYZ"[axis.index(1)]
        elif short == "JointModelRevoluteUnaligned":
            kind, axis = "RU", list(jm.extract().axis)
        elif short == "JointModelPrismaticUnaligned":
            kind, axis = "PU", list(jm.extract().axis)
        else:
            raise SystemExit(f"joint {model.names[j]}: {short} is not handled by the timer")
        pl = model.jointPlacements[j]
        inert = model.inertias[j]
        vals = (axis + list(pl.rotation.reshape(-1)) + list(pl.translation) + [inert.mass] + list(inert.lever)
                + list(inert.inertia.reshape(-1)))
        assert len(vals) == 28
        out.append(f"{kind} {model.parents[j]} " + " ".join(repr(float(x)) for x in vals))
    return "\n".join(out) + "\n"


def check_description(model, desc_path, exe):
    """The rebuilt model must give Pinocchio's M and nle at the timer's state."""
    n = model.nv
    r = json.loads(peers.run([exe, desc_path, "1"], "pinocchio timing (check)"))
    q, qd = np.array(r["q"]), np.array(r["qd"])
    data = model.createData()
    m = pin.crba(model, data, q)
    m = np.triu(m) + np.triu(m, 1).T
    nle = pin.nonLinearEffects(model, data, q, qd)
    err = max(np.abs(np.array(r["M"]).reshape(n, n) - m).max(), np.abs(np.array(r["nle"]) - nle).max())
    assert err < 1e-12 * max(1, np.abs(nle).max()), f"the C++ rebuild of the model differs by {err:g}"


def ours_timing():
    """Ours, `mass_matrix_bias_gravity` of each robot, both ways: the median batch and the fastest short batch."""
    ours = {}
    for reading in ([], ["--short"]):
        out = peers.cargo(["ns"] + reading, "ours (benchmarks ns " + " ".join(reading) + ")")
        for line in out.splitlines():
            f = line.split("\t")
            if len(f) >= 3 and f[0] in ROBOTS and f[1] == "mass_matrix_bias_gravity":
                ours.setdefault(f[0], {})["short" if reading else "median"] = float(f[2])
    return ours


def table(ours, pinocchio):
    """The ratios of one round, or of the rounds combined, as a markdown table."""
    lines = ["| robot | dof | ours `mass_matrix_bias_gravity` ns (median, fastest) "
             "| Pinocchio crba + nle ns (median, fastest) | ratio of medians | ratio of fastest |",
             "|---|---:|---:|---:|---:|---:|"]
    for robot in ROBOTS:
        o, p = ours.get(robot, {}), pinocchio[robot]
        if "median" in o and "short" in o:
            lines.append(f"| {robot} | {p['nv']} | {o['median']:.0f}, {o['short']:.0f} | {p['ns']:.0f}, "
                         f"{p['fastest']:.0f} | {o['median'] / p['ns']:.2f} | {o['short'] / p['fastest']:.2f} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--no-timing", action="store_true", help="only write the reference files")
    ap.add_argument("--repeats", type=int, default=7, help="timed loops per robot (median reported)")
    ap.add_argument("--rounds", type=int, default=1,
                    help="time Pinocchio and ours alternately this many times (median of the medians, fastest of "
                         "the fastest batches)")
    a = ap.parse_args()
    if a.rounds < 1:
        ap.error("--rounds must be at least 1")
    reference("chain_2")
    models = [(robot,) + reference(robot) for robot in ROBOTS]
    if a.no_timing:
        return
    os.makedirs(peers.BUILD, exist_ok=True)
    exe = build_timer()
    load = os.getloadavg()[0]
    descriptions = {}
    for robot, _, model in models:
        desc = os.path.join(peers.BUILD, f"pinocchio_{robot}.txt")
        with open(desc, "w") as fh:
            fh.write(model_description(model))
        check_description(model, desc, exe)
        descriptions[robot] = desc
    # Pinocchio, then ours, in each round: on a machine whose speed drifts over minutes, alternating them keeps
    # both sides' readings from the same phases.
    rounds = []
    for k in range(a.rounds):
        pinocchio = {}
        for robot, _, model in models:
            r = json.loads(peers.run([exe, descriptions[robot], str(a.repeats)], f"pinocchio timing, {robot}"))
            pinocchio[robot] = {"nv": model.nv, "ns": r["ns"], "ns_all": r["ns_all"], "iters": r["iters"],
                                "fastest": r["fastest"]}
            print(f"{robot}: nv = {model.nv}, Pinocchio crba + nonLinearEffects {r['ns']:.0f} ns per call "
                  f"(median of {a.repeats} loops of {r['iters']} calls; all: "
                  + ", ".join(f"{x:.0f}" for x in r["ns_all"]) + f"; fastest short batch {r['fastest']:.0f})",
                  flush=True)
        ours = ours_timing()
        rounds.append({"pinocchio": pinocchio, "ours": ours})
        if a.rounds > 1:
            print(f"\nRound {k + 1} of {a.rounds}:\n\n" + table(ours, pinocchio) + "\n", flush=True)
    combined_pin = {robot: {"nv": rounds[0]["pinocchio"][robot]["nv"],
                            "ns": float(np.median([r["pinocchio"][robot]["ns"] for r in rounds])),
                            "fastest": min(r["pinocchio"][robot]["fastest"] for r in rounds)} for robot in ROBOTS}
    combined_ours = {}
    for robot in ROBOTS:
        if all("median" in r["ours"].get(robot, {}) and "short" in r["ours"].get(robot, {}) for r in rounds):
            combined_ours[robot] = {"median": float(np.median([r["ours"][robot]["median"] for r in rounds])),
                                    "short": min(r["ours"][robot]["short"] for r in rounds)}
    if a.rounds > 1:
        print(f"The {a.rounds} rounds together (the median of each side's medians, the fastest of its fastest "
              "batches):\n")
    print(table(combined_ours, combined_pin))
    results = {robot: dict(combined_pin[robot], ours=combined_ours.get(robot)) for robot in ROBOTS}
    results["rounds"] = rounds
    results["load_average_start"] = load
    results["load_average_end"] = os.getloadavg()[0]
    with open(os.path.join(peers.BUILD, "urdf_timing.json"), "w") as fh:
        json.dump(results, fh, indent=1)
    print(f"load average {load:.2f} at the start, {results['load_average_end']:.2f} at the end; raw numbers in "
          "benchmarks/peers/build/urdf_timing.json")


if __name__ == "__main__":
    try:
        main()
    except peers.Failure as e:
        print(f"urdf_pinocchio: {e}", file=sys.stderr)
        sys.exit(1)
