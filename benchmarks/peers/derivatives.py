"""Ours against Pinocchio's analytical derivatives and regressor, side by side in one run.

For chain_12 and the URDF robots ur5, panda and human it times, at the benchmark state of our `benchmarks`
binary (q_i = sin(0.7 i + 0.3), qd_i = cos(1.1 i), qdd_i = cos(0.3 i), tau_i = sin(1.3 i), i from 1, in our
coordinate order):

- our `linearisation_terms` (M, dQ/dq, dQ/dqd, so -dtau/dq and -dtau/dqd of the inverse dynamics) against
  `computeRNEADerivatives` (dtau/dq, dtau/dv, and M);
- our `forward_dynamics_jacobians` (qdd and its Jacobians) against `computeABADerivatives`;
- our `regressor` Y(q, qd, qdd) against `computeJointTorqueRegressor`.

Pinocchio's side is pinocchio_urdf.cpp in its `derivatives` mode (the model rebuilt in C++ from the one
`buildModelFromUrdf`, or the chain builder of urdf_pinocchio.py, made; compiled from the headers at -O3
-march=native); ours is `benchmarks derivatives MODEL` built with -C target-cpu=native. Every value is checked
against Pinocchio's to 1e-9 relative (to the largest entry of each matrix, at least 1): the derivative matrices
entry by entry, and the regressors through what they multiply out to, Y theta for ours and Y pi (Pinocchio's
dynamic parameters) for Pinocchio's, both against rnea, since the two regressors have different parameters.

Two tables: the median of REPEATS timed loops on each side (ours: batches of about 2 ms; Pinocchio's: loops of
about 0.2 s), and each side's fastest of 2,000 short batches of about 20 µs. This machine's speed drifts by up
to 1.7 times within minutes, and the two sides are timed one after the other, so the medians' ratio moves with
the drift; a short batch that no other job stretched is the code's own cost, on both sides alike. Even so the
drift can last longer than one side's batches (Pinocchio's fastest batches have read 30 % slower than its own
medians of seconds before), so `--rounds K` times the two programs alternately K times per model and reports
the median of each side's medians and the fastest of its fastest batches, with every round in the JSON.

Run it through the peers' virtual environment: `benchmarks/peers/run derivatives [--repeats 5] [--rounds 3]`.
"""

import argparse
import json
import os
import sys

import numpy as np
import pinocchio as pin

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402  (the compiler flags, the wheel's layout and the run helper)
import urdf_pinocchio as up  # noqa: E402  (the chain builder, the model description and the C++ timer)

MODELS = ["chain_12", "ur5", "panda", "human"]
TOLERANCE = 1e-9


def pinocchio_model(name):
    """(Pinocchio model, index: our coordinate k -> Pinocchio's v index, gravity) of one model."""
    if name.startswith("chain_"):
        model, order = up.chain_model(int(name.split("_")[1]))
        gravity = [0.0, -9.81, 0.0]
    else:
        path = os.path.join(peers.ROOT, "models", "urdf", name + ".urdf")
        model = pin.buildModelFromUrdf(path)
        order = up.urdf_joint_order(path)
        gravity = [0.0, 0.0, -9.81]
    names = [model.names[j] for j in range(1, model.njoints)]
    return model, [names.index(joint) for joint, _ in order], gravity


def relative(ours, theirs):
    ours, theirs = np.asarray(ours, dtype=float), np.asarray(theirs, dtype=float)
    return float(np.abs(ours - theirs).max() / max(1.0, np.abs(theirs).max()))


def timings(ours, theirs):
    """One round's timings: each side's medians and fastest batches of the three functions."""
    return {
        "ours_ns": [ours["ns_linearisation_terms"], ours["ns_forward_dynamics_jacobians"], ours["ns_regressor"]],
        "pinocchio_ns": [theirs["ns_rnea_derivatives"], theirs["ns_aba_derivatives"], theirs["ns_regressor"]],
        "ours_fastest_ns": ours["fastest_ns"],
        "pinocchio_fastest_ns": theirs["fastest_ns"],
    }


def combined(rounds):
    """The rounds' timings together: the median of each side's medians, the fastest of its fastest batches."""
    out = {}
    for key in ("ours_ns", "pinocchio_ns"):
        out[key] = [float(np.median([r[key][k] for r in rounds])) for k in range(3)]
    for key in ("ours_fastest_ns", "pinocchio_fastest_ns"):
        out[key] = [min(r[key][k] for r in rounds) for k in range(3)]
    return out


def compare(name, repeats, rounds, exe):
    model, index, gravity = pinocchio_model(name)
    n = model.nv
    out = peers.cargo(["derivatives", name, "--batches", str(repeats)], f"ours (benchmarks derivatives {name})")
    ours = json.loads(out[out.find("{"):])
    state = []
    for key in ("q", "qd", "qdd", "tau"):
        v = np.empty(n)
        v[index] = ours[key]
        state.append(" ".join(repr(float(x)) for x in v))
    state.append(" ".join(repr(g) for g in gravity))
    desc = os.path.join(peers.BUILD, f"pinocchio_{name}.txt")
    with open(desc, "w") as fh:
        fh.write(up.model_description(model))
    state_path = os.path.join(peers.BUILD, f"derivatives_state_{name}.txt")
    with open(state_path, "w") as fh:
        fh.write("\n".join(state) + "\n")
    theirs = json.loads(peers.run([exe, desc, str(repeats), "derivatives", state_path], f"pinocchio derivatives, {name}"))
    ix = np.ix_(index, index)
    mat = lambda key: np.array(theirs[key]).reshape(n, n)[ix]  # noqa: E731  (Pinocchio's order -> ours)
    vec = lambda key: np.array(theirs[key])[index]  # noqa: E731
    ours_mat = lambda key: np.array(ours[key]).reshape(n, n)  # noqa: E731
    errors = {
        "dtau_dq": relative(ours_mat("dtau_dq"), mat("dtau_dq")),
        "dtau_dv": relative(ours_mat("dtau_dv"), mat("dtau_dv")),
        "ddq_dq": relative(ours_mat("ddq_dq"), mat("ddq_dq")),
        "ddq_dv": relative(ours_mat("ddq_dv"), mat("ddq_dv")),
        "qdd": relative(ours["qdd_forward"], vec("qdd")),
        "Y theta against rnea": relative(ours["regressor_tau"], vec("rnea")),
        "Pinocchio's Y pi against rnea": relative(vec("regressor_tau"), vec("rnea")),
    }
    worst = max(errors.values())
    if worst > TOLERANCE:
        raise peers.Failure(f"{name}: ours and Pinocchio differ: " + ", ".join(f"{k} {v:.1e}" for k, v in errors.items()))
    # Further rounds, the two programs alternately, for the timings only (the values were checked above).
    each = [timings(ours, theirs)]
    for _ in range(rounds - 1):
        out = peers.cargo(["derivatives", name, "--batches", str(repeats)], f"ours (benchmarks derivatives {name})")
        again = json.loads(out[out.find("{"):])
        theirs_again = json.loads(
            peers.run([exe, desc, str(repeats), "derivatives", state_path], f"pinocchio derivatives, {name}")
        )
        each.append(timings(again, theirs_again))
    return {
        "dof": n,
        **combined(each),
        "rounds": each,
        "ours_ops": [ours["ops_linearisation_terms"], ours["ops_regressor"]],
        "worst_relative_difference": worst,
        "errors": errors,
    }


def ratio_cells(ours, theirs):
    """The table cells of three timings on each side: ours, Pinocchio's and the ratio, for each function."""
    return " | ".join(f"{o:.0f} | {t:.0f} | {o / t:.2f}" for o, t in zip(ours, theirs))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5, help="timed loops per function (median reported)")
    ap.add_argument("--models", default=",".join(MODELS), help="comma-separated models (default: %(default)s)")
    ap.add_argument("--rounds", type=int, default=1,
                    help="time ours and Pinocchio alternately this many times per model (default: %(default)s)")
    a = ap.parse_args()
    if a.rounds < 1:
        ap.error("--rounds must be at least 1")
    os.makedirs(peers.BUILD, exist_ok=True)
    exe = up.build_timer()
    load = os.getloadavg()[0]
    results = {}
    for name in a.models.split(","):
        results[name] = compare(name, a.repeats, a.rounds, exe)
        print(f"{name}: agrees with Pinocchio to {results[name]['worst_relative_difference']:.1e}", flush=True)
    results["load_average_start"] = load
    results["load_average_end"] = os.getloadavg()[0]
    with open(os.path.join(peers.BUILD, "derivatives.json"), "w") as fh:
        json.dump(results, fh, indent=1)
    print()
    print("| model | dof | ours `linearisation_terms` ns | Pinocchio `computeRNEADerivatives` ns | ratio "
          "| ours `forward_dynamics_jacobians` ns | Pinocchio `computeABADerivatives` ns | ratio "
          "| ours `regressor` ns | Pinocchio `computeJointTorqueRegressor` ns | ratio | ops ours (lin., Y) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in a.models.split(","):
        r = results[name]
        print(f"| {name} | {r['dof']} | " + ratio_cells(r["ours_ns"], r["pinocchio_ns"])
              + f" | {r['ours_ops'][0]}, {r['ours_ops'][1]} |")
    if a.rounds > 1:
        print(f"\nThe medians are the median over {a.rounds} alternated rounds of each side's median; every round's "
              "timings are in benchmarks/peers/build/derivatives.json.")
    print("\nThe same, each side's fastest of 2,000 short batches (about 20 µs each)"
          + (f", the fastest over {a.rounds} rounds" if a.rounds > 1 else "") + ":\n")
    print("| model | lin. ours ns | RNEA der. ns | ratio | fd. Jacobians ours ns | ABA der. ns | ratio "
          "| Y ours ns | Y Pinocchio ns | ratio |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in a.models.split(","):
        r = results[name]
        print(f"| {name} | " + ratio_cells(r["ours_fastest_ns"], r["pinocchio_fastest_ns"]) + " |")
    print(f"\nload average {load:.2f} at the start, {results['load_average_end']:.2f} at the end; raw numbers in "
          "benchmarks/peers/build/derivatives.json")


if __name__ == "__main__":
    try:
        main()
    except peers.Failure as e:
        print(f"derivatives: {e}", file=sys.stderr)
        sys.exit(1)
