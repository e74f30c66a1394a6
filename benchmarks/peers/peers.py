"""Peer comparison of the benchmark chain: sympy KanesMethod, CasADi, Pinocchio and ours.

Run through ./run (which sets up the virtual environment); see README.md.
"""

import argparse
import copy
import datetime
import hashlib
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import sysconfig
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))  # the workspace root
BUILD = os.path.join(HERE, "build")
PY = sys.executable
CFLAGS = ["-O3", "-march=native"]
PIN_DEFINES = [
    "-DNDEBUG",
    # The definitions pinocchio's CMake targets export (pinocchio::pinocchio_headers).
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
]


class Failure(Exception):
    pass


def log(msg):
    print(msg, flush=True)


def run(cmd, what, env=None, cwd=None, timeout=None):
    """Run a command; on failure stop with its output. Returns stdout."""
    try:
        p = subprocess.run(cmd, cwd=cwd or BUILD, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise Failure(f"{what}: timed out after {timeout} s\n  command: {' '.join(cmd)}")
    except OSError as e:
        raise Failure(f"{what}: could not start {cmd[0]}: {e}")
    if p.returncode != 0:
        tail = "\n".join((p.stderr or p.stdout).strip().splitlines()[-40:])
        raise Failure(f"{what} failed (exit {p.returncode})\n  command: {' '.join(cmd)}\n{tail}")
    return p.stdout


# --- The peers -----------------------------------------------------------------------------------------------

def cmeel_prefix():
    prefix = os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix")
    for sub in ("include/pinocchio", "include/eigen3/Eigen", "include/boost", "lib"):
        if not os.path.exists(os.path.join(prefix, sub)):
            raise Failure(f"Pinocchio's wheel layout not found: {os.path.join(prefix, sub)} is missing "
                          "(delete benchmarks/peers/.venv and rerun to reinstall)")
    return prefix


def build_pinocchio():
    """Compile pinocchio_chain.cpp (header-only algorithms, so all of it at our flags); reuse a previous build
    when the source, flags and Pinocchio version are unchanged."""
    prefix = cmeel_prefix()
    src = os.path.join(HERE, "pinocchio_chain.cpp")
    exe = os.path.join(BUILD, "pinocchio_chain")
    cmd = (["g++", "-std=c++17"] + CFLAGS + PIN_DEFINES
           + ["-I" + os.path.join(prefix, "include"), "-I" + os.path.join(prefix, "include", "eigen3"),
              src, "-o", exe, "-L" + os.path.join(prefix, "lib"), "-Wl,-rpath," + os.path.join(prefix, "lib"),
              "-lpinocchio_default"])
    import importlib.metadata as md
    key = hashlib.sha256((open(src).read() + " ".join(cmd) + md.version("pin")).encode()).hexdigest()
    stamp = exe + ".key"
    if os.path.exists(exe) and os.path.exists(stamp) and open(stamp).read() == key:
        log("pinocchio: reusing build/pinocchio_chain")
        return exe
    log("pinocchio: compiling pinocchio_chain.cpp (about 1.5 minutes) ...")
    t0 = time.perf_counter()
    run(cmd, "compiling pinocchio_chain.cpp")
    with open(stamp, "w") as f:
        f.write(key)
    log(f"pinocchio: compiled in {time.perf_counter() - t0:.0f} s")
    return exe


SYMENGINE_CORE_SYMPY = os.path.join(sys.prefix, "sympy-symengine-core")


def run_sympy(n, core):
    env = dict(os.environ, USE_SYMENGINE="1" if core == "symengine" else "0")
    if core == "symengine":
        # The older sympy whose mechanics module still honours USE_SYMENGINE (requirements-symengine-core.txt).
        if not os.path.isdir(os.path.join(SYMENGINE_CORE_SYMPY, "sympy")):
            raise Failure(f"{SYMENGINE_CORE_SYMPY} is missing: delete benchmarks/peers/.venv and rerun")
        env["PYTHONPATH"] = os.pathsep.join([SYMENGINE_CORE_SYMPY] + [x for x in [env.get("PYTHONPATH")] if x])
    out = run([PY, os.path.join(HERE, "sympy_chain.py"), str(n), BUILD, core], f"sympy ({core} core), N={n}",
              env=env)
    log("  " + out.strip())
    fn = f"sympy_chain{n}" if core == "sympy" else f"sympy_symengine_chain{n}"
    return json.load(open(os.path.join(BUILD, fn + ".json")))


def run_casadi(n):
    out = run([PY, os.path.join(HERE, "casadi_chain.py"), str(n), BUILD], f"casadi, N={n}")
    log("  " + out.strip())
    return json.load(open(os.path.join(BUILD, f"casadi_chain{n}.json")))


def run_c(n, repeats, sympy_fns):
    """Compile the generated C of size n with the driver and time it."""
    srcs = [fn for fn in sympy_fns] + [f"casadi_chain{n}"]
    objs = []
    for fn in srcs:
        run(["gcc"] + CFLAGS + ["-c", fn + ".c", "-o", fn + ".o"], f"compiling {fn}.c")
        objs.append(fn + ".o")
    defs = [f"-DNQ={n}", f"-DCASADI_FN=casadi_chain{n}"]
    for fn in sympy_fns:
        defs.append(("-DSYMPY_SE_FN=" if "symengine" in fn else "-DSYMPY_FN=") + fn)
    exe = f"driver{n}"
    run(["gcc"] + CFLAGS + ["-std=c11"] + defs + [os.path.join(HERE, "driver.c")] + objs + ["-lm", "-o", exe],
        f"compiling the C driver for N={n}")
    return json.loads(run([os.path.join(BUILD, exe), str(repeats)], f"C timing, N={n}"))


def run_pinocchio(exe, n, repeats):
    return json.loads(run([exe, str(n), str(repeats)], f"pinocchio timing, N={n}"))


# --- Ours ----------------------------------------------------------------------------------------------------

def ours_cmd():
    """The command that runs our benchmark binary: PEERS_OURS (a command prefix, split on spaces; a testing
    hook) or `cargo run --release --quiet -p benchmarks --` when benchmarks/Cargo.toml exists; None otherwise."""
    if os.environ.get("PEERS_OURS"):
        return os.environ["PEERS_OURS"].split()
    if os.path.exists(os.path.join(ROOT, "benchmarks", "Cargo.toml")):
        return ["cargo", "run", "--release", "--quiet", "-p", "benchmarks", "--"]
    return None


def cargo(args, what):
    # Ours is built for this processor, as the peers' C is (-march=native), in a target directory of its own so
    # that the ordinary release build is left alone; the same build `cargo xtask bench` times.
    env = None
    if not os.environ.get("PEERS_OURS"):
        env = dict(os.environ, RUSTFLAGS="-C target-cpu=native", CARGO_TARGET_DIR=os.path.join(ROOT, "target", "native"))
    return run(ours_cmd() + args, what, cwd=ROOT, timeout=3600, env=env)


def ours_ns(short=False):
    """{(model, function): {"ns", "ops", "ops_raw", "sin_cos"}} from `benchmarks -- ns` (with `--short`, each
    time the fastest of 2,000 short batches), whose lines are model, function, ns per call, operations and
    (optionally) sin_cos calls. Its operations count a sin_cos call (a sine and a cosine of one angle) once;
    under the rule here a sine and a cosine are one each, so "ops" adds the sin_cos calls back when the fifth
    column is there."""
    args = ["ns", "--short"] if short else ["ns"]
    out = cargo(args, f"ours (cargo run -p benchmarks -- {' '.join(args)})")
    rows = {}
    for line in out.splitlines():
        parts = line.strip().split("\t")
        if len(parts) < 4:
            continue
        try:
            ns, ops = float(parts[2]), int(float(parts[3]))
            sin_cos = int(float(parts[4])) if len(parts) > 4 else None
        except ValueError:
            continue  # a header or a note
        rows[(parts[0], parts[1])] = {"ns": ns, "ops_raw": ops, "sin_cos": sin_cos,
                                      "ops": ops + (sin_cos or 0)}
    return rows


def ours_eval(n):
    out = cargo(["eval", f"chain_{n}"], f"ours (cargo run -p benchmarks -- eval chain_{n})")
    start = out.find("{")
    return json.loads(out[start:])


# --- Checks and the table ------------------------------------------------------------------------------------

def alternate(a, results, sizes, pin_exe, have_ours, ours_rows, ours_short):
    """Rounds 2 to `a.rounds`: ours (every model), then each size's C driver and Pinocchio, again, so that every
    side is timed in the same phases of a machine whose speed drifts over minutes. Each side's time in `results`
    becomes the median of its rounds' medians and its fastest batch the fastest over the rounds; every round is
    kept under "rounds"."""
    # A copy: the first round's numbers are replaced below by the rounds' together.
    rounds = [copy.deepcopy({"ours": ours_rows, "ours_short": ours_short,
                             "sizes": {n: {"c": r["c"], "pinocchio": r["pinocchio"]} for n, r in results.items()}})]
    for k in range(2, a.rounds + 1):
        log(f"round {k} of {a.rounds}")
        this = {"ours": {}, "ours_short": {}, "sizes": {}}
        if have_ours:
            this["ours"], this["ours_short"] = ours_ns(), ours_ns(short=True)
        for n in sizes:
            c = json.loads(run([os.path.join(BUILD, f"driver{n}"), str(a.repeats)], f"C timing, N={n}"))
            this["sizes"][n] = {"c": c, "pinocchio": run_pinocchio(pin_exe, n, a.repeats)}
        rounds.append(this)
        for n in sizes:
            one = this["ours_short"].get((f"chain_{n}", "mass_matrix_bias_gravity"), {}).get("ns")
            cs = this["sizes"][n]["c"]["casadi"].get("fastest")
            log(f"  N = {n}: one call {fmt_ns(one)} ns, CasADi→C {fmt_ns(cs)} ns (fastest batches): "
                f"{fmt_ratio(one, cs)}")

    def median(xs):
        xs = [x for x in xs if x is not None]
        return statistics.median(xs) if xs else None

    for n, r in results.items():
        each = [rd["sizes"][n] for rd in rounds]
        for tool, timing in r["c"].items():
            if isinstance(timing, dict) and "ns" in timing:
                timing["ns"] = median([e["c"][tool]["ns"] for e in each])
                timing["fastest"] = min(e["c"][tool]["fastest"] for e in each)
        r["pinocchio"]["ns"] = median([e["pinocchio"]["ns"] for e in each])
        r["pinocchio"]["fastest"] = min(e["pinocchio"]["fastest"] for e in each)
        model = f"chain_{n}"
        if "ours" in r:
            r["ours"]["ns"] = median([rd["ours"].get((model, "mass_matrix+bias+gravity"), {}).get("ns") for rd in rounds])
            for f, v in r["ours_all"].items():
                v["ns"] = median([rd["ours"].get((model, f), {}).get("ns") for rd in rounds])
            for f in r["ours_short"]:
                times = [rd["ours_short"].get((model, f), {}).get("ns") for rd in rounds]
                r["ours_short"][f] = min(x for x in times if x is not None)
        r["rounds"] = [{"c": {t: {"ns": v["ns"], "fastest": v.get("fastest")} for t, v in e["c"].items()
                              if isinstance(v, dict) and "ns" in v},
                        "pinocchio": {"ns": e["pinocchio"]["ns"], "fastest": e["pinocchio"].get("fastest")},
                        "ours": {f: v["ns"] for (m, f), v in rd["ours"].items() if m == model},
                        "ours_short": {f: v["ns"] for (m, f), v in rd["ours_short"].items() if m == model}}
                       for rd, e in zip(rounds, each)]


def max_abs_diff(a, b):
    fa = [x for row in a for x in (row if isinstance(row, list) else [row])]
    fb = [x for row in b for x in (row if isinstance(row, list) else [row])]
    if len(fa) != len(fb):
        return math.inf
    return max(abs(x - y) for x, y in zip(fa, fb))


def max_abs(a):
    return max(abs(x) for row in a for x in (row if isinstance(row, list) else [row]))


def fmt_ns(x):
    if x is None:
        return "—"
    return f"{x:.0f}" if x >= 100 else f"{x:.1f}"


def fmt_ratio(a, b):
    if a is None or b is None:
        return "—"
    return f"{a / b:.2f}"


def fmt_s(x):
    if x is None:
        return "—"
    return f"{x:.3f}" if x < 1 else f"{x:.1f}"


def fmt_int(x):
    return "—" if x is None else str(x)


def cpu_name():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main():
    ap = argparse.ArgumentParser(prog="benchmarks/peers/run", description=__doc__)
    ap.add_argument("--n", default="2,4,6,8,12", help="chain sizes, comma separated (default 2,4,6,8,12)")
    ap.add_argument("--sympy-max-n", type=int, default=12, help="run sympy only up to this N (default 12)")
    ap.add_argument("--repeats", type=int, default=5, help="timed loops per measurement; the median is shown")
    ap.add_argument("--skip-ours", action="store_true", help="do not build or run ours even if it exists")
    ap.add_argument("--rounds", type=int, default=1,
                    help="time ours, the C drivers and Pinocchio this many times in turn (the median of each "
                         "side's medians and the fastest of its fastest batches are reported)")
    a = ap.parse_args()
    try:
        sizes = [int(x) for x in a.n.split(",") if x.strip()]
    except ValueError:
        sys.exit(f"--n: expected comma-separated integers, got {a.n!r}")
    if not sizes or min(sizes) < 1:
        sys.exit("--n: sizes must be positive")
    if not 1 <= a.repeats <= 64:
        sys.exit("--repeats must be in 1..64")
    if a.rounds < 1:
        sys.exit("--rounds must be at least 1")
    os.makedirs(BUILD, exist_ok=True)
    t_start = time.perf_counter()

    import casadi
    import sympy
    import symengine
    import importlib.metadata as md
    se_dists = list(md.distributions(name="sympy", path=[SYMENGINE_CORE_SYMPY]))
    se_sympy = se_dists[0].version if se_dists else "?"
    versions = {"sympy": sympy.__version__, "sympy_symengine_core": se_sympy, "symengine": symengine.__version__,
                "casadi": casadi.__version__, "pin": md.version("pin"), "python": platform.python_version(),
                "gcc": subprocess.run(["gcc", "-dumpfullversion"], capture_output=True, text=True).stdout.strip()}

    have_ours = ours_cmd() is not None and not a.skip_ours
    why_no_ours = " (--skip-ours)" if a.skip_ours else " (benchmarks/Cargo.toml does not exist)"
    load_start = os.getloadavg()[0]
    results = {}
    try:
        pin_exe = build_pinocchio()
        ours_rows, ours_short = {}, {}
        if have_ours:
            log(f"ours: {' '.join(ours_cmd())} ns ...")
            ours_rows = ours_ns()
            log(f"ours: {' '.join(ours_cmd())} ns --short ...")
            ours_short = ours_ns(short=True)
        else:
            log("ours: not built" + why_no_ours)
        for n in sizes:
            log(f"N = {n} (at {(time.perf_counter() - t_start) / 60:.1f} min)")
            r = {"n": n}
            sympy_fns = []
            if n <= a.sympy_max_n:
                r["sympy"] = run_sympy(n, "sympy")
                sympy_fns.append(f"sympy_chain{n}")
                try:
                    r["sympy_symengine"] = run_sympy(n, "symengine")
                    sympy_fns.append(f"sympy_symengine_chain{n}")
                except Failure as e:
                    log(f"  sympy with the symengine core failed; going on without it:\n{e}")
                    r["sympy_symengine_error"] = str(e).splitlines()[-1]
            r["casadi"] = run_casadi(n)
            r["c"] = run_c(n, a.repeats, sympy_fns)
            r["pinocchio"] = run_pinocchio(pin_exe, n, a.repeats)
            log(f"  pinocchio crba+nle: {r['pinocchio']['ns']:.0f} ns")
            if have_ours:
                key = (f"chain_{n}", "mass_matrix+bias+gravity")
                if key in ours_rows:
                    r["ours"] = dict(ours_rows[key])
                    r["ours"].update(ours_eval(n))
                    r["ours_all"] = {f: v for (m, f), v in ours_rows.items() if m == f"chain_{n}"}
                    r["ours_short"] = {f: v["ns"] for (m, f), v in ours_short.items() if m == f"chain_{n}"}
                else:
                    log(f"  ours: chain_{n} not in the output of `benchmarks -- ns`")
                    r["ours_missing"] = True
            r["elapsed_s"] = time.perf_counter() - t_start
            results[n] = r
        if a.rounds > 1:
            alternate(a, results, sizes, pin_exe, have_ours, ours_rows, ours_short)
    except Failure as e:
        sys.exit(f"\nbenchmarks/peers: {e}")

    # Oracle check against Pinocchio's M and nle.
    log("\nOracle check (max abs difference from Pinocchio's M and nle at the test state):")
    failures = []
    check_lines = []
    for n, r in results.items():
        refM, refN = r["pinocchio"]["M"], r["pinocchio"]["nle"]
        cands = [("CasADi (Python)", r["casadi"]["M"], r["casadi"]["nle"]),
                 ("CasADi (C)", r["c"]["casadi"]["M"], r["c"]["casadi"]["nle"])]
        for key, label in (("sympy", "sympy"), ("sympy_symengine", "sympy/symengine")):
            if key in r:
                cands.append((f"{label} (Python), -forcing", r[key]["M"], [-x for x in r[key]["forcing"]]))
                cands.append((f"{label} (C), -forcing", r["c"][key]["M"], [-x for x in r["c"][key]["forcing"]]))
        if "ours" in r:
            o = r["ours"]
            cands.append(("ours, bias+gravity", o["M"], [b + g for b, g in zip(o["bias"], o["gravity"])]))
        for label, M, v in cands:
            dM, dv = max_abs_diff(M, refM), max_abs_diff(v, refN)
            tolM, tolv = 1e-9 * (1 + max_abs(refM)), 1e-9 * (1 + max_abs(refN))
            ok = dM <= tolM and dv <= tolv
            line = f"  N={n:<3} {label:<34} M {dM:.2e}  nle {dv:.2e}  {'ok' if ok else 'FAIL'}"
            if not ok and "forcing" in label:
                vflip = [-x for x in v]
                if max_abs_diff(vflip, refN) <= tolv:
                    line += " (matches with +forcing: the sign convention is the other way round)"
            check_lines.append(line)
            log(line)
            if not ok:
                failures.append(f"N={n} {label}")

    # The table.
    head = ["N", "ours ns", "ours one call ns", "ours one call, const params ns", "sympy→C ns", "CasADi→C ns",
            "Pinocchio ns", "ours/CasADi", "ours/Pinocchio", "ours/sympy", "one call/CasADi", "one call/Pinocchio",
            "one call/sympy", "const params/CasADi", "ours M + nle ns", "M + nle/CasADi", "ours one call f32 ns",
            "ops ours", "ops ours one call", "ops ours M + nle", "ops sympy",
            "ops CasADi",
            f"sympy derive s (sympy {versions['sympy']}, sympy core)",
            f"sympy derive s (sympy {versions['sympy_symengine_core']}, symengine core)", "sympy CSE s",
            "CasADi graph+codegen s"]
    rows = []
    for n, r in results.items():
        ours = r.get("ours", {}).get("ns")
        sy = r["c"].get("sympy", {}).get("ns")
        cs = r["c"]["casadi"]["ns"]
        pn = r["pinocchio"]["ns"]
        every = r.get("ours_all", {})
        one = every.get("mass_matrix_bias_gravity", {}).get("ns")
        const = every.get("mass_matrix_bias_gravity@const", {}).get("ns")
        nle = every.get("mass_matrix_and_nonlinear_effects", {}).get("ns")
        single = every.get("mass_matrix_bias_gravity@f32", {}).get("ns")
        rows.append([
            str(n), fmt_ns(ours), fmt_ns(one), fmt_ns(const), fmt_ns(sy), fmt_ns(cs), fmt_ns(pn),
            fmt_ratio(ours, cs), fmt_ratio(ours, pn), fmt_ratio(ours, sy),
            fmt_ratio(one, cs), fmt_ratio(one, pn), fmt_ratio(one, sy), fmt_ratio(const, cs),
            fmt_ns(nle), fmt_ratio(nle, cs), fmt_ns(single),
            fmt_int(r.get("ours", {}).get("ops")),
            fmt_int(every.get("mass_matrix_bias_gravity", {}).get("ops")),
            fmt_int(every.get("mass_matrix_and_nonlinear_effects", {}).get("ops")),
            fmt_int(r["sympy"]["ops"]["total"] if "sympy" in r else None),
            fmt_int(r["casadi"]["ops"]["total"]),
            fmt_s(r["sympy"]["derivation_s"] if "sympy" in r else None),
            "failed" if "sympy_symengine_error" in r else
            fmt_s(r["sympy_symengine"]["derivation_s"] if "sympy_symengine" in r else None),
            fmt_s(r["sympy"]["cse_s"] if "sympy" in r else None),
            fmt_s(r["casadi"]["graph_s"] + r["casadi"]["codegen_s"]),
        ])
    table = ["| " + " | ".join(head) + " |", "|" + "|".join("---:" for _ in head) + "|"]
    table += ["| " + " | ".join(row) + " |" for row in rows]
    # The same comparison with every side's fastest short batch.
    # "ours M + nle" is `mass_matrix_and_nonlinear_effects`: M and h + g in one pass, the outputs of CasADi's M
    # and nle (and of Pinocchio's crba and nonLinearEffects).
    short_head = ["N", "ours one call ns", "ours M + nle ns", "sympy→C ns", "CasADi→C ns", "Pinocchio ns",
                  "one call/CasADi", "M + nle/CasADi", "one call/sympy", "M + nle/sympy", "one call/Pinocchio",
                  "M + nle/Pinocchio"]
    short_table = ["| " + " | ".join(short_head) + " |", "|" + "|".join("---:" for _ in short_head) + "|"]
    for n, r in results.items():
        one = r.get("ours_short", {}).get("mass_matrix_bias_gravity")
        nle = r.get("ours_short", {}).get("mass_matrix_and_nonlinear_effects")
        sy = r["c"].get("sympy", {}).get("fastest")
        cs = r["c"]["casadi"].get("fastest")
        pn = r["pinocchio"].get("fastest")
        short_table.append("| " + " | ".join([str(n), fmt_ns(one), fmt_ns(nle), fmt_ns(sy), fmt_ns(cs), fmt_ns(pn),
                                              fmt_ratio(one, cs), fmt_ratio(nle, cs), fmt_ratio(one, sy),
                                              fmt_ratio(nle, sy), fmt_ratio(one, pn), fmt_ratio(nle, pn)]) + " |")

    notes = []
    for n, r in results.items():
        if "sympy_symengine" in r:
            s = r["sympy_symengine"]
            notes.append(f"N={n}: the symengine-core result, converted to sympy and CSE'd ({fmt_s(s['cse_s'])} s), "
                         f"has {s['ops']['total']} ops and runs in {fmt_ns(r['c']['sympy_symengine']['ns'])} ns "
                         "as C.")
        if "ours" in r and r["ours"].get("sin_cos") is None:
            notes.append(f"N={n}: `benchmarks -- ns` gave no sin_cos column, so ours' ops count each sin_cos "
                         "call once instead of twice.")
        if r.get("ours_missing"):
            notes.append(f"N={n}: ours has no chain_{n} (not in the output of `benchmarks -- ns`).")
        if "sympy_symengine_error" in r:
            notes.append(f"N={n}: sympy with the symengine core failed: {r['sympy_symengine_error']}")
        for key in ("sympy", "casadi"):
            if key in r and r[key]["ops"].get("other"):
                notes.append(f"N={n}: {key} also evaluates {r[key]['ops']['other']} other operations "
                             f"(counted in its total): {r[key]['ops'].get('other_ops', '')}")
    elapsed = time.perf_counter() - t_start
    when = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    md_lines = [
        f"# Peer comparison: the N-link spatial chain ({when})",
        "",
        f"Machine: {cpu_name()}, {os.cpu_count()} cores. ns per call: median of {a.repeats} timed loops of about "
        "0.2 s each at the test state"
        + (f" (with --rounds {a.rounds}: ours, the C drivers and Pinocchio timed in turn {a.rounds} times, the "
           "median of each side's medians; the fastest batches below are the fastest over the rounds)"
           if a.rounds > 1 else "")
        + ". C and C++ built with gcc/g++ " + versions["gcc"] + " " + " ".join(CFLAGS)
        + f". sympy {versions['sympy']} (sympy core) and {versions['sympy_symengine_core']} with symengine "
        f"{versions['symengine']} (symengine core), casadi {versions['casadi']}, "
        f"pin (Pinocchio) {versions['pin']}, Python {versions['python']}. Load average (1 min) "
        f"{load_start:.2f} at the start, {os.getloadavg()[0]:.2f} at the end.",
        "",
        "Ours: mass_matrix+bias+gravity (three calls); one call: mass_matrix_bias_gravity (M, h and g from one "
        "program); const params: the same with the parameters known to the compiler, as the peers' C has them; "
        "ours M + nle: mass_matrix_and_nonlinear_effects (M and h + g in one pass, the peers' M and nle); f32: "
        "the one call in single precision; M + nle: the operations of mass_matrix_and_nonlinear_effects. "
        "sympy→C: M and forcing; CasADi→C: M and nle; Pinocchio: crba + "
        "nonLinearEffects. Ours is built with -C target-cpu=native. Ops: additions and subtractions, "
        "multiplications, divisions, and one per sin or cos evaluated; negations are not counted.",
        "",
    ] + table + [
        "",
        "The same, each side's fastest of 2,000 short batches of about 20 µs (other jobs on a shared machine "
        "stretch some batches and never shrink one, so the fastest is each program's own cost, measured alike on "
        "every side even when the machine's speed drifts between the measurements):",
        "",
    ] + short_table + [""]
    if not have_ours:
        md_lines += ["ours: not built" + why_no_ours + ", so no ratios.", ""]
    md_lines += ["Oracle check (max abs difference from Pinocchio):", "", "```text"]
    md_lines += [line.strip() for line in check_lines] + ["```", ""]
    if notes:
        md_lines += ["Notes:", ""] + [f"- {x}" for x in notes] + [""]
    md_lines += [f"Run took {elapsed / 60:.1f} minutes (`benchmarks/peers/run --n {a.n} --sympy-max-n "
                 f"{a.sympy_max_n} --repeats {a.repeats}{f' --rounds {a.rounds}' if a.rounds > 1 else ''}"
                 f"{' --skip-ours' if a.skip_ours else ''}`)."]
    text = "\n".join(md_lines) + "\n"
    with open(os.path.join(BUILD, "latest.md"), "w") as f:
        f.write(text)
    with open(os.path.join(BUILD, "latest.json"), "w") as f:
        json.dump({"versions": versions, "args": vars(a), "elapsed_s": elapsed,
                   "results": {str(k): v for k, v in results.items()}}, f, indent=1)
    print("\n" + text)
    print(f"Written to {os.path.relpath(os.path.join(BUILD, 'latest.md'), ROOT)} (raw data in latest.json).")
    if failures:
        sys.exit("oracle check failed: " + "; ".join(failures))


if __name__ == "__main__":
    main()
