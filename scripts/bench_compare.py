#!/usr/bin/env python3
"""Time rbd (criterion) and Pinocchio (C++) on the same robots and print both medians and the ratio.

    python3 scripts/bench_compare.py                  # everything
    python3 scripts/bench_compare.py --filter lwr4plus/rnea
    python3 scripts/bench_compare.py --skip-rust      # reuse the criterion results on disk
    python3 scripts/bench_compare.py --rounds 5       # 5 interleaved rounds (default 3)

Needs python3 ≥ 3.11 (with venv and pip), a C++17 compiler (g++, or $CXX) and the Rust toolchain; no
Pinocchio install. All of it happens under cargo's target directory, as `cargo metadata` reports
it (so $CARGO_TARGET_DIR and build.target-dir in .cargo/config.toml are honoured; default
<repo>/target):

1. pinocchio-venv/: a Python venv with Pinocchio's C++ headers and libraries from PyPI (the
   `libpinocchio` wheel, which `pip install pin` also pulls in) plus the header-only Eigen and
   urdfdom headers it was built against. Created on the first run (about 420 MB).
2. pinocchio-bench/bench_pinocchio: benches/pinocchio/bench_pinocchio.cpp compiled natively
   (3-5 min of g++; skipped while the source, the flags and the venv are unchanged).
3. control-<robot>/ under <target>/bench: the inputs of the C++ control ticks (hybrid_tick,
   hybrid_tick_lean, conventional_tick and their *_traj; benches/pinocchio/README.md). From each
   robot's scenario TOML (benches/dynamics.rs's TICK_SCENARIOS; tomllib, python ≥ 3.11) the law
   parameters as params.txt, and
   two state sets: 64 seeded random states near q0 and 256 consecutive ticks of the proposed
   law's log of `hfic run <scenario>`, each with the reference τ of both laws from
   `hfic tick <scenario> --law proposed|conventional`. The hfic binary is $HFIC_BIN, else
   `cargo build --release --bin hfic` (<target>/release/hfic). Done once, before the rounds.
4. `cargo bench -p hfic-benches --bench dynamics [-- FILTER]` (the criterion benchmarks of the
   workspace package in benches/; the first build takes ~10 min on 2 cores; its control ticks
   read the state files of step 3 through $HFIC_BENCH_CONTROL, so both sides time the same
   ticks), then the Pinocchio
   binary on each robot (with --control params.txt: it checks its ticks' τ against hfic's on
   every tick to 1e-9 relative, ‖Δτ‖_∞/‖τ‖_∞, before timing anything), back to back on the same
   machine. Criterion writes its results to criterion/ under the target directory
   ($CRITERION_HOME instead, when set).
   Step 4 runs in interleaved rounds (criterion, then Pinocchio, then criterion again, …): this
   VM's speed drifts between processes by up to 1.5×, so one run's ratio cannot decide a row.
5. A markdown table (robot | algorithm | rbd median | Pinocchio median | ratio | range; one row
   per PAIRS entry, so an id compared with several Pinocchio items has several rows),
   printed and written to bench/compare.md: the medians over the rounds of each side's median,
   the median of the per-round ratios and their range. Ratios below 1 mean rbd is faster; `—`
   marks a missing result.

A developer tool, not part of CI. Exit status 0, or 1 with a one-line message if a step fails
(no compiler, no cargo, no criterion results, a failed build or benchmark, a control tick whose τ
differs from hfic's, ...).
"""
import argparse
import hashlib
import json
import os
import re
import shutil
import signal
import random
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BENCH_SOURCE = os.path.join(ROOT, "benches", "pinocchio", "bench_pinocchio.cpp")
# what BENCH_SOURCE includes from its folder (part of the up-to-date stamp)
BENCH_HEADERS = [os.path.join(ROOT, "benches", "pinocchio", "control_tick.hpp")]
# The criterion benchmarks: the one place that names their package and bench target.
CARGO_BENCH = ["cargo", "bench", "-p", "hfic-benches", "--bench", "dynamics"]

ROBOTS = [
    # (our criterion group, URDF, tip, Pinocchio --lock); the scenario of each group's control
    # ticks is benches/dynamics.rs's TICK_SCENARIOS (tick_scenarios())
    ("lwr4plus", "models/lwr4plus.urdf", "lwr_tool_tip", ""),
    ("panda", "tests/data/panda.urdf", "panda_hand_tcp", "panda_finger_joint1,panda_finger_joint2"),
]


def tick_scenarios():
    """benches/dynamics.rs's TICK_SCENARIOS (the one list): criterion group -> the scenario whose
    laws the control ticks time."""
    path = os.path.join(ROOT, "benches", "dynamics.rs")
    with open(path, encoding="utf-8") as f:
        m = re.search(r"const TICK_SCENARIOS[^=]*=\s*\[(.*?)\];", f.read(), re.S)
    found = dict(re.findall(r'\("([^"]+)",\s*"([^"]+)"\)', m.group(1))) if m else {}
    missing = [g for g, *_ in ROBOTS if g not in found]
    if missing:
        raise Failure(f"{path}: TICK_SCENARIOS names no scenario for {missing[0]}")
    return found
# our criterion id (the CARGO_BENCH target) -> Pinocchio item (benches/pinocchio/bench_pinocchio.cpp);
# `NxN` in an item stands for the matrix size the binary prints (llt_eigen_fixed7x7). An id that
# has no result (not written yet, or filtered out) shows as `—`. An id may have several rows, one
# per Pinocchio item (control_step_hybrid: the partial `hybrid_step`, the full and the lean tick).
PAIRS = [
    ("fk", "fk_q"),
    ("frame_jacobian", "computeFrameJacobian"),
    ("rnea", "rnea"),
    ("crba", "crba"),
    ("coriolis_matrix", "coriolis_matrix"),
    ("gravity", "gravity"),
    ("aba", "aba"),
    ("mass_matrix_inverse", "minverse"),
    ("compute_all_terms", "computeAllTerms"),
    ("cholesky", "pin_cholesky_decompose"),
    ("cholesky_nalgebra_fixed", "llt_eigen_fixedNxN"),
    ("control_step_hybrid", "hybrid_step"),
    ("control_step_hybrid", "hybrid_tick"),
    ("control_step_hybrid", "hybrid_tick_lean"),
    ("control_step_hybrid_traj", "hybrid_tick_traj"),
    ("control_step_hybrid_traj", "hybrid_tick_lean_traj"),
    ("control_step_conventional", "hybrid_step"),
    ("control_step_conventional", "conventional_tick"),
    ("control_step_conventional_traj", "conventional_tick_traj"),
]
# The control ticks' inputs (benches/pinocchio/README.md): the two laws of each robot's scenario
# (by name), the random states near q0 like benches/dynamics.rs's fixture, and the logged
# trajectory's window from a `hfic run` of the scenario.
CONTROL_LAWS = {"proposed": "hybrid", "conventional": "conventional"}
RANDOM_STATES = {"count": 64, "seed": 20251213, "dq": 0.1, "qd": 1.0, "t0": 1.0, "dt": 1e-3, "f_meas": 9.0}
TRAJ_STATES = {"from": 1.0, "count": 256}
# ImpedanceGains presets and serde defaults of crates/control/src/gains.rs (k_trans, k_rot, zeta,
# k_null, d_null; ForceGains' i_limit). A change there without one here fails the binary's τ
# checks against `hfic tick` instead of passing unnoticed.
GAIN_PRESETS = {
    "paper_simulation": (5000.0, 500.0, 0.7, 20.0, 4.0),
    "paper_experiments": (1500.0, 300.0, 0.7, 20.0, 4.0),
}
GAIN_DEFAULTS = {"k_null": 20.0, "d_null": 4.0}
I_LIMIT_DEFAULT = 20.0

# What the venv gets from PyPI. libpinocchio ships headers and shared libraries under
# site-packages/cmeel.prefix but not its build-time dependencies: Eigen and urdfdom_headers
# (versions as the 4.1.0 wheel was built with, see PINOCCHIO_URDFDOM_HEADERS_* in its CMake export).
PINOCCHIO_WHEEL = "libpinocchio==4.1.0"
HEADER_WHEELS = {  # file under cmeel.prefix/include -> requirement that provides it
    os.path.join("eigen3", "Eigen", "Core"): "cmeel-eigen==3.4.1",
    os.path.join("urdfdom_headers", "urdf_model", "model.h"): "cmeel-urdfdom-headers==3.0.0",
}
# Compile definitions of the wheel's CMake targets pinocchio_headers + pinocchio_parsers, used
# when its pinocchioTargets.cmake cannot be read. Template instantiation and collision support
# are left out on purpose: the algorithms are compiled into the binary with -march=native.
FALLBACK_DEFINES = [
    "BOOST_MPL_LIMIT_LIST_SIZE=30",
    "BOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "BOOST_FUSION_INVOKE_MAX_ARITY=12",
    "PINOCCHIO_WITH_URDFDOM",
    "PINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3",
    "PINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0",
    "PINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0",
]
# The wheel is an SSE2 build: 16-byte Eigen alignment, plain malloc. -march=native on an AVX or
# AVX-512 machine would raise Eigen's alignment to 32/64 bytes, change the layout of the Model that
# libpinocchio_parsers fills and free it with the wrong allocator (a crash, or wrong numbers that
# the binary's self-checks catch). These two macros keep the wheel's layout and still let Eigen
# emit AVX/AVX-512/FMA code (fine while temporaries stay far below 128 KiB, as robot matrices do).
ABI_FLAGS = ["-DEIGEN_MAX_ALIGN_BYTES=16", "-DEIGEN_MALLOC_ALREADY_ALIGNED=1"]
OPT_FLAGS = ["-O3", "-march=native", "-DNDEBUG"]
# GCC 12 reports false positives from Eigen's AVX-512 intrinsics once they are inlined here.
WARN_FLAGS = ["-Wall", "-Wextra", "-Wno-maybe-uninitialized", "-Wno-array-bounds",
              "-Wno-stringop-overread"]


class Failure(Exception):
    """A step failed; main() prints the message as one line and exits 1."""


def log(msg):
    print(f"[bench_compare] {msg}", file=sys.stderr, flush=True)


def run_step(what, cmd, **kw):
    """subprocess.run that turns a missing program or a non-zero exit into a Failure."""
    try:
        return subprocess.run(cmd, check=True, **kw)
    except FileNotFoundError:
        raise Failure(f"{what}: {cmd[0]} not found")
    except subprocess.CalledProcessError as e:
        detail = ""
        if isinstance(e.stderr, str) and e.stderr.strip():
            lines = [ln.strip() for ln in e.stderr.splitlines() if ln.strip()]
            detail = ": " + next((ln for ln in lines if ln.startswith("error")), lines[-1])
        raise Failure(f"{what} failed (exit status {e.returncode}){detail}")


# ---------------------------------------------------------------------------- target directory

def bench_package():
    """(package, bench target) that CARGO_BENCH runs."""
    return CARGO_BENCH[CARGO_BENCH.index("-p") + 1], CARGO_BENCH[CARGO_BENCH.index("--bench") + 1]


def cargo_metadata():
    """`cargo metadata --no-deps` of the workspace, or None when cargo is not installed."""
    for var in ("CARGO_TARGET_DIR", "CRITERION_HOME"):
        # a relative value would be read against cargo's (or the bench's) working directory: pin
        # it to ours, for cargo, criterion and this script alike
        if os.environ.get(var):
            os.environ[var] = os.path.abspath(os.environ[var])
    if not shutil.which("cargo"):
        return None
    p = run_step("cargo metadata", ["cargo", "metadata", "--format-version", "1", "--no-deps"],
                 cwd=ROOT, capture_output=True, text=True)
    try:
        meta = json.loads(p.stdout)
        meta["target_directory"] = str(meta["target_directory"])
    except (ValueError, KeyError, TypeError):
        raise Failure("cargo metadata printed no target_directory")
    return meta


def target_dir(meta):
    """Cargo's target directory: what `cargo metadata` says (it honours $CARGO_TARGET_DIR and
    .cargo/config.toml); without cargo, $CARGO_TARGET_DIR, else <repo>/target."""
    if meta is not None:
        return meta["target_directory"]
    return os.environ.get("CARGO_TARGET_DIR") or os.path.join(ROOT, "target")


def criterion_dir(target):
    """Where criterion keeps its results: $CRITERION_HOME, else <target>/criterion."""
    return os.environ.get("CRITERION_HOME") or os.path.join(target, "criterion")


def check_bench_target(meta):
    """Fail early when the workspace has no package and bench target for CARGO_BENCH."""
    package, bench = bench_package()
    pkg = next((p for p in meta.get("packages", []) if p.get("name") == package), None)
    if pkg is None:
        raise Failure(f"the workspace has no package {package} (`{' '.join(CARGO_BENCH)}` cannot run)")
    benches = [t.get("name") for t in pkg.get("targets", []) if "bench" in t.get("kind", [])]
    if bench not in benches:
        raise Failure(f"package {package} has no bench target {bench} (its bench targets: "
                      f"{', '.join(benches) or 'none'})")


# ------------------------------------------------------------------------------ Pinocchio venv

def venv_python(venv):
    return os.path.join(venv, "bin", "python")


def cmeel_prefixes(venv):
    """Candidate cmeel.prefix folders of the venv (purelib and platlib may differ)."""
    code = "import sysconfig; print(sysconfig.get_path('purelib')); print(sysconfig.get_path('platlib'))"
    out = run_step("asking the venv's python for site-packages", [venv_python(venv), "-c", code],
                   capture_output=True, text=True).stdout
    return [os.path.join(p, "cmeel.prefix") for p in dict.fromkeys(out.split())]


def find_prefix(venv):
    for p in cmeel_prefixes(venv):
        if os.path.isfile(os.path.join(p, "include", "pinocchio", "parsers", "urdf.hpp")):
            return p
    return None


def installed_version(venv, dist):
    code = f"import importlib.metadata as m; print(m.version({dist!r}))"
    p = subprocess.run([venv_python(venv), "-c", code], capture_output=True, text=True)
    return p.stdout.strip() if p.returncode == 0 else None


def ensure_venv(venv):
    """Create the venv and install what the C++ build needs; return the cmeel prefix."""
    t0 = time.monotonic()
    if not os.path.isfile(venv_python(venv)):
        log(f"creating the Python venv {venv}")
        try:
            subprocess.run([sys.executable, "-m", "venv", venv], check=True)
        except subprocess.CalledProcessError:
            raise Failure(f"`{sys.executable} -m venv {venv}` failed "
                          "(Debian/Ubuntu: apt install python3-venv)")
    pip = [venv_python(venv), "-m", "pip", "install", "--quiet"]
    prefix = find_prefix(venv)
    if (prefix is None or not os.path.isfile(os.path.join(prefix, "lib", "libpinocchio_parsers.so"))
            or installed_version(venv, "libpinocchio") != PINOCCHIO_WHEEL.split("==")[1]):
        log(f"pip install {PINOCCHIO_WHEEL} (Pinocchio's C++ headers and libraries, ~400 MB)")
        run_step(f"pip install {PINOCCHIO_WHEEL}", pip + [PINOCCHIO_WHEEL])
        prefix = find_prefix(venv)
        if prefix is None:
            raise Failure(f"{PINOCCHIO_WHEEL} installed but no cmeel.prefix/include/pinocchio in {venv}")
    missing = [req for path, req in HEADER_WHEELS.items()
               if not os.path.isfile(os.path.join(prefix, "include", path))]
    if missing:
        log(f"pip install {' '.join(missing)} (header-only build dependencies)")
        run_step("pip install " + " ".join(missing), pip + missing)
        still = [os.path.join(prefix, "include", p) for p in HEADER_WHEELS
                 if not os.path.isfile(os.path.join(prefix, "include", p))]
        if still:
            raise Failure(f"headers still missing after pip install: {still[0]}")
    took = time.monotonic() - t0
    if took > 1:
        log(f"venv ready in {took:.0f} s")
    return prefix


def wheel_defines(prefix):
    """INTERFACE_COMPILE_DEFINITIONS of pinocchio_headers and pinocchio_parsers from the wheel's
    CMake export, minus template instantiation and collision; FALLBACK_DEFINES if unreadable."""
    path = os.path.join(prefix, "lib", "cmake", "pinocchio", "pinocchioTargets.cmake")
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        return FALLBACK_DEFINES
    defs = []
    for target in ("pinocchio_headers", "pinocchio_parsers"):
        m = re.search(r"set_target_properties\(pinocchio::%s .*?INTERFACE_COMPILE_DEFINITIONS \"([^\"]*)\""
                      % target, text, re.S)
        if m:
            defs += [d for d in m.group(1).split(";")
                     if d and "$<" not in d and d not in defs
                     and d not in ("PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", "PINOCCHIO_WITH_COLLISION")]
    return defs if any(d.startswith("PINOCCHIO_WITH_URDFDOM") for d in defs) else FALLBACK_DEFINES


# ------------------------------------------------------------------------------- C++ build

def cpu_signature():
    """-march=native binaries belong to one CPU: rebuild when the CPU flags change."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    return hashlib.sha256(line.encode()).hexdigest()[:16]
    except OSError:
        pass
    return ""


def build_bench(prefix, out_dir, force):
    cxx = os.environ.get("CXX", "g++")
    if not shutil.which(cxx):
        raise Failure(f"no C++ compiler: {cxx} not found (install g++ or set CXX)")
    out = os.path.join(out_dir, "bench_pinocchio")
    inc = os.path.join(prefix, "include")
    lib = os.path.join(prefix, "lib")
    if not os.path.isfile(BENCH_SOURCE):
        raise Failure(f"the Pinocchio benchmark source {os.path.relpath(BENCH_SOURCE, ROOT)} is missing")
    if not os.path.isfile(os.path.join(lib, "libpinocchio_default.so")):
        raise Failure(f"no libpinocchio_default.so in {lib} (reinstall {PINOCCHIO_WHEEL} in the venv)")
    flags = OPT_FLAGS + ABI_FLAGS
    cmd = ([cxx, "-std=c++17"] + WARN_FLAGS + flags + ["-D" + d for d in wheel_defines(prefix)]
           + ["-isystem", inc, "-isystem", os.path.join(inc, "eigen3"),
              "-isystem", os.path.join(inc, "urdfdom_headers"),
              f'-DHFIC_BENCH_BUILD="{" ".join(flags)}"', BENCH_SOURCE, "-o", out + ".tmp",
              "-L" + lib, "-Wl,-rpath," + lib, "-lpinocchio_parsers", "-lpinocchio_default"])
    h = hashlib.sha256()
    for path in [BENCH_SOURCE] + BENCH_HEADERS:
        with open(path, "rb") as f:
            h.update(f.read())
    source_hash = h.hexdigest()
    stamp = {"cmd": cmd, "source": source_hash, "cpu": cpu_signature(),
             "libpinocchio": os.path.getmtime(os.path.join(lib, "libpinocchio_default.so"))}
    stamp_file = out + ".stamp.json"
    if not force and os.path.isfile(out):
        try:
            with open(stamp_file) as f:
                if json.load(f) == stamp:
                    log(f"{out} is up to date")
                    return out
        except (OSError, ValueError):
            pass
    os.makedirs(out_dir, exist_ok=True)
    build_log = out + ".build.log"
    log(f"compiling {os.path.relpath(BENCH_SOURCE, ROOT)} with {cxx} (3-5 min, log: {build_log})")
    t0 = time.monotonic()
    with open(build_log, "w") as f:
        f.write(" ".join(cmd) + "\n\n")
        f.flush()
        rc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT).returncode
    if rc != 0:
        raise Failure(f"compiling the Pinocchio benchmark failed (exit status {rc}); see {build_log}")
    if not os.path.isfile(out + ".tmp"):
        raise Failure(f"{cxx} exited 0 but wrote no {out}.tmp; see {build_log}")
    os.replace(out + ".tmp", out)
    with open(stamp_file, "w") as f:
        json.dump(stamp, f, indent=1)
    log(f"built {out} in {time.monotonic() - t0:.0f} s")
    return out


# ------------------------------------------------------------------- control-tick inputs

def hfic_binary(meta, target):
    """$HFIC_BIN, else `cargo build --release --bin hfic` and <target>/release/hfic."""
    env_bin = os.environ.get("HFIC_BIN")
    if env_bin:
        if not os.access(env_bin, os.X_OK):
            raise Failure(f"$HFIC_BIN {env_bin}: not an executable file")
        return os.path.abspath(env_bin)
    if meta is None:
        raise Failure("cargo not found: set $HFIC_BIN to an hfic binary (the control ticks' reference)")
    log("cargo build --release --bin hfic (the reference τ of the control ticks)")
    run_step("cargo build --bin hfic", ["cargo", "build", "--release", "--bin", "hfic"], cwd=ROOT,
             env=dict(os.environ, CARGO_TARGET_DIR=target))
    return os.path.join(target, "release", "hfic")


def load_toml(path):
    try:
        import tomllib
    except ImportError:
        raise Failure(f"reading {path} needs python ≥ 3.11 (tomllib)")
    with open(path, "rb") as f:
        return tomllib.load(f)


def spec_line(key, spec, fields):
    """`key kind v1 v2 ...` of a tagged TOML table, its numbers in the order of `fields[kind]`
    (a list entry flattens; a missing optional entry is its serde default 0)."""
    kind = spec.get("kind")
    if kind not in fields:
        raise Failure(f"{key} kind {kind!r}: the C++ control ticks support {', '.join(fields)}")
    out = []
    for name in fields[kind]:
        v = spec.get(name, 0.0)
        out += [float(x) for x in v] if isinstance(v, list) else [float(v)]
    return f"{key} {kind} " + " ".join(repr(x) for x in out)


def law_line(scn_path, name, law, kind):
    g = law.get("gains", "paper_experiments")
    if isinstance(g, str):
        if g not in GAIN_PRESETS:
            raise Failure(f"{scn_path}: gains preset {g!r} unknown here (GAIN_PRESETS)")
        gains = GAIN_PRESETS[g]
    else:
        gains = (g["k_trans"], g["k_rot"], g["zeta"], g.get("k_null", GAIN_DEFAULTS["k_null"]),
                 g.get("d_null", GAIN_DEFAULTS["d_null"]))
    ff = law.get("force_feedback", {})
    fb = (ff.get("kp", 0.0), ff.get("ki", 0.0), ff.get("kd", 0.0), ff.get("i_limit", I_LIMIT_DEFAULT))
    for key in ("activation",):
        if law.get(key) is not None:
            raise Failure(f"{scn_path}: law {law['name']!r} has `{key}`, which the C++ ticks do not port")
    return f"law {name} {kind} " + " ".join(repr(float(x)) for x in gains + fb)


def control_params(scn_path):
    """The parameter lines of control_tick.hpp from a scenario TOML, and the scenario."""
    scn = load_toml(scn_path)
    here = os.path.dirname(scn_path)
    m = scn["model"]
    unsupported = [k for k, ok in (("tool_offset", m.get("tool_offset", [0, 0, 0]) == [0, 0, 0]),
                                   ("controller_inertia_scale", m.get("controller_inertia_scale", 1.0) == 1.0),
                                   ("armature", m.get("armature") is None),
                                   ("controller_armature", m.get("controller_armature") is None),
                                   ("supervisor", scn.get("supervisor") is None)) if not ok]
    if unsupported:
        raise Failure(f"{scn_path}: {', '.join(unsupported)} not supported by the C++ control ticks")
    urdf = os.path.normpath(os.path.join(here, m["urdf"]))
    with open(urdf, encoding="utf-8", errors="replace") as f:
        if "<mimic" in f.read() and not m.get("mimic_as_independent", False):
            raise Failure(f"{scn_path}: the C++ ticks load mimic joints as independent joints "
                          "(set mimic_as_independent = true)")
    surf = scn["surface"]
    if surf.get("kind") != "plane":
        raise Failure(f"{scn_path}: surface {surf.get('kind')!r}; the C++ control ticks support planes only")
    ref = scn["reference"]
    lines = [f"urdf {urdf}", f"tool {m['tool_frame']}"]
    lines += [f"lock {l['name']} {float(l['value'])!r}" for l in m.get("locked", [])]
    lines += [f"null {j}" for j in m["null_joints"]]
    lines.append("q0 " + " ".join(repr(float(x)) for x in scn["q0"]))
    lines.append(f"plane {surf.get('placement', 'tool_start')} "
                 + " ".join(repr(float(x)) for x in list(surf.get("origin", [0.0] * 3)) + list(surf.get("rpy", [0.0] * 3))))
    lines.append(f"yaw {float(ref.get('yaw', 0.0))!r}")
    lines.append("speed 1.0")
    traj = ref["trajectory"]
    lines.append(spec_line("path", traj["path"], {
        "circle": ["center", "radius", "phase"], "arc": ["center", "radius", "phase"],
        "eight": ["center", "a", "b"], "lissajous": ["center", "a", "b", "ratio", "phase"],
        "line": ["from", "to"]}))
    lines.append(spec_line("timing", traj["timing"], {
        "cruise": ["t0", "ramp", "rate"], "quintic": ["t0", "duration", "s0", "s1"],
        "oscillate": ["t0", "ramp", "amplitude", "period"]}))
    force = ref["force"]
    if force.get("kind") == "steps":
        pairs = [x for tl in zip(force["times"], force["levels"]) for x in tl]
        lines.append("force steps " + " ".join(repr(float(x)) for x in [force["transition"]] + pairs))
    else:
        lines.append(spec_line("force", force, {
            "constant": ["value"], "ramp": ["t0", "duration", "from", "to"],
            "sine": ["mean", "amplitude", "period"]}))
    laws = {l["name"]: l for l in scn.get("laws", [])}
    for name, kind in CONTROL_LAWS.items():
        law = laws.get(name)
        if law is None or law.get("kind") != kind:
            raise Failure(f"{scn_path}: needs a law named {name!r} of kind {kind!r}")
        lines.append(law_line(scn_path, name, law, kind))
    return lines, scn


def random_states(q0):
    """RANDOM_STATES: q0 ± dq, q̇ in ±qd, consecutive ticks from t0, a measured force."""
    r = RANDOM_STATES
    rng = random.Random(r["seed"])
    ticks = []
    for k in range(r["count"]):
        q = [x + rng.uniform(-r["dq"], r["dq"]) for x in q0]
        qd = [rng.uniform(-r["qd"], r["qd"]) for _ in q0]
        ticks.append({"t": r["t0"] + k * r["dt"], "q": q, "qd": qd, "f_meas": r["f_meas"]})
    return ticks


def logged_states(hfic, scn_path, scn, work):
    """TRAJ_STATES: consecutive ticks of the proposed law's log of `hfic run <scenario>`."""
    runs = os.path.join(work, "run")
    run_step(f"hfic run {scn_path}", [hfic, "run", "-q", "--out", runs, scn_path],
             capture_output=True, text=True)
    index = [l["name"] for l in scn["laws"]].index("proposed")
    folder = os.path.join(runs, scn["name"])
    logs = [f for f in sorted(os.listdir(folder)) if f.startswith(f"{scn['name']}_{index}_") and f.endswith(".csv")]
    if not logs:
        raise Failure(f"no log of the law 'proposed' in {folder}")
    n = len(scn["q0"])
    with open(os.path.join(folder, logs[0]), encoding="utf-8") as f:
        header = f.readline().strip().split(",")
        col = {h: i for i, h in enumerate(header)}
        want = (["t [s]"] + [f"q{i} [rad]" for i in range(n)] + [f"qd{i} [rad/s]" for i in range(n)]
                + ["f_meas [N]"])
        missing = [w for w in want if w not in col]
        if missing:
            raise Failure(f"{logs[0]}: no column {missing[0]!r}")
        ticks = []
        for line in f:
            v = line.strip().split(",")
            t = float(v[col["t [s]"]])
            if t < TRAJ_STATES["from"] - 1e-9:
                continue
            ticks.append({"t": t, "q": [float(v[col[f"q{i} [rad]"]]) for i in range(n)],
                          "qd": [float(v[col[f"qd{i} [rad/s]"]]) for i in range(n)],
                          "f_meas": float(v[col["f_meas [N]"]])})
            if len(ticks) == TRAJ_STATES["count"]:
                break
    if len(ticks) < TRAJ_STATES["count"]:
        raise Failure(f"{logs[0]}: fewer than {TRAJ_STATES['count']} ticks from t = {TRAJ_STATES['from']} s")
    return ticks


def reference_tau(hfic, scn_path, law, ticks, work, set_name):
    """τ of `hfic tick` for `ticks`, a fresh controller stepped tick by tick."""
    inp = os.path.join(work, f"{set_name}-inputs.json")
    out = os.path.join(work, f"{set_name}-{law}.json")
    with open(inp, "w") as f:
        json.dump({"speed": 1.0, "ticks": ticks}, f)
    run_step(f"hfic tick --law {law}", [hfic, "tick", scn_path, "--law", law, "--inputs", inp, "--out", out],
             capture_output=True, text=True)
    with open(out) as f:
        res = json.load(f)["ticks"]
    if len(res) != len(ticks):
        raise Failure(f"hfic tick --law {law}: {len(res)} ticks for {len(ticks)} inputs")
    return [r["tau"] for r in res]


def prepare_control(hfic, group, scenario, out_dir):
    """The --control parameter file of `group`: the scenario's law parameters and both state
    sets with the reference τ of both laws."""
    scn_path = os.path.join(ROOT, scenario)
    work = os.path.join(out_dir, f"control-{group}")
    os.makedirs(work, exist_ok=True)
    lines, scn = control_params(scn_path)
    n = len(scn["q0"])
    for set_name, ticks in (("random", random_states(scn["q0"])), ("traj", logged_states(hfic, scn_path, scn, work))):
        taus = {law: reference_tau(hfic, scn_path, law, ticks, work, set_name) for law in CONTROL_LAWS}
        path = os.path.join(work, f"states-{set_name}.txt")
        with open(path, "w") as f:
            f.write(f"# t q[{n}] qd[{n}] f_meas tau_proposed[{n}] tau_conventional[{n}] (hfic tick)\n")
            for k, tk in enumerate(ticks):
                row = [tk["t"]] + tk["q"] + tk["qd"] + [tk["f_meas"]] + taus["proposed"][k] + taus["conventional"][k]
                f.write(" ".join(repr(float(x)) for x in row) + "\n")
        lines.append(f"states {set_name} {path} {n}")
    params = os.path.join(work, "params.txt")
    with open(params, "w") as f:
        f.write(f"# from {scenario} by scripts/bench_compare.py\n" + "\n".join(lines) + "\n")
    log(f"control ticks of {group}: {os.path.relpath(params, out_dir)} from {scenario}")
    return params


# ------------------------------------------------------------------------------- measurements

def run_criterion(filter_, target, control_dir):
    cmd = list(CARGO_BENCH)
    if filter_:
        cmd += ["--", filter_]
    log(" ".join(cmd))
    # the control ticks time the state files the C++ peer times (benches/dynamics.rs)
    env = dict(os.environ, CARGO_TARGET_DIR=target, HFIC_BENCH_CONTROL=control_dir)
    run_step("cargo bench", cmd, cwd=ROOT, env=env)


def criterion_median(results, group, bench_id, since=None):
    """Median [ns] of criterion's last run of group/bench_id (under the folder `results`), or None
    (also when `since` is given and the result was written before it: a stale id of a filter)."""
    path = os.path.join(results, group, bench_id, "new", "estimates.json")
    try:
        if since is not None and os.path.getmtime(path) < since:
            return None
        with open(path) as f:
            return float(json.load(f)["median"]["point_estimate"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def run_pinocchio(binary, group, urdf, tip, lock, control, raw_dir):
    cmd = ([binary, os.path.join(ROOT, urdf), "--tip", tip] + (["--lock", lock] if lock else [])
           + (["--control", control] if control else []))
    log(f"Pinocchio on {group}: {' '.join(cmd)}")
    try:
        p = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        raise Failure(f"cannot run {binary}: {e.strerror}")
    with open(os.path.join(raw_dir, f"pinocchio-{group}.txt"), "w") as f:
        f.write(p.stdout + p.stderr)
    if p.returncode != 0:
        if p.returncode == 1:
            why = "self-checks failed (a build or ABI problem?)"
        elif p.returncode < 0:
            why = f"crashed ({signal.Signals(-p.returncode).name}; an Eigen ABI mismatch?)"
        else:
            why = (p.stderr.strip().splitlines() or [f"exit status {p.returncode}"])[-1]
        raise Failure(f"Pinocchio benchmark on {group}: {why}; output in {raw_dir}/pinocchio-{group}.txt")
    res = {}
    for line in p.stdout.splitlines():
        if line.startswith("#"):
            if "check" in line or "model" in line or "control" in line:
                log("  " + line)
            continue
        parts = line.split()
        if len(parts) >= 2:
            try:
                res[parts[0]] = float(parts[1])
            except ValueError:
                pass
    return res


def pinocchio_value(results, item):
    if "NxN" in item:
        pat = re.compile(re.escape(item).replace("NxN", r"\d+x\d+") + "$")
        return next((v for k, v in results.items() if pat.match(k)), None)
    return results.get(item)


def require_criterion_results(results, hint):
    """Fail unless criterion's folder holds at least one of the ids the table reads."""
    if not os.path.isdir(results):
        raise Failure(f"no criterion results under {results} (no such folder){hint}")
    if not any(criterion_median(results, g, ours) is not None for g, *_ in ROBOTS for ours, _ in PAIRS):
        example = os.path.join(results, ROBOTS[0][0], PAIRS[0][0], "new", "estimates.json")
        raise Failure(f"no criterion results under {results} for the ids this script reads "
                      f"(e.g. {example}){hint}")


def median(values):
    v = sorted(values)
    n = len(v)
    return None if n == 0 else (v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2]))


def collect_round(results, pin, since):
    """One round's medians [ns]: {(group, ours, theirs): (rbd, Pinocchio)} (None where missing or, with
    `since`, not measured in this round)."""
    out = {}
    for group, *_ in ROBOTS:
        for ours, theirs in PAIRS:
            out[(group, ours, theirs)] = (criterion_median(results, group, ours, since),
                                          pinocchio_value(pin.get(group, {}), theirs))
    return out


def table(rounds):
    """The markdown table over interleaved rounds: medians of each side, the median of the
    per-round ratios and their range."""
    fmt = lambda v: "—" if v is None else f"{v:.0f}"
    lines = [f"| robot | algorithm | rbd median [ns] | Pinocchio median [ns] | ratio (median of {len(rounds)} rounds) | range |",
             "|---|---|---|---|---|---|"]
    for group, *_ in ROBOTS:
        for ours, theirs in PAIRS:
            pairs = [r[(group, ours, theirs)] for r in rounds]
            m = median([a for a, _ in pairs if a is not None])
            p = median([b for _, b in pairs if b is not None])
            ratios = [a / b for a, b in pairs if a is not None and b is not None and b > 0]
            ratio = "—" if not ratios else f"{median(ratios):.2f}"
            spread = "—" if not ratios else f"{min(ratios):.2f}–{max(ratios):.2f}"
            lines.append(f"| {group} | {ours} / {theirs} | {fmt(m)} | {fmt(p)} | {ratio} | {spread} |")
    return "\n".join(lines)


# ------------------------------------------------------------------------------------- main

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--filter", metavar="REGEX",
                    help=f"criterion filter passed to `{' '.join(CARGO_BENCH)} -- REGEX` "
                         "(e.g. lwr4plus/rnea); Pinocchio still runs every item")
    ap.add_argument("--skip-rust", action="store_true",
                    help="do not run cargo bench; use the criterion results already in "
                         "<target>/criterion (or $CRITERION_HOME)")
    ap.add_argument("--pinocchio-bin", metavar="PATH",
                    help="use this Pinocchio benchmark binary instead of setting up the venv and building one")
    ap.add_argument("--venv", metavar="DIR", help="Python venv for Pinocchio (default <target>/pinocchio-venv)")
    ap.add_argument("--rebuild", action="store_true", help="rebuild the Pinocchio benchmark even if up to date")
    ap.add_argument("--rounds", type=int, default=3, metavar="N",
                    help="interleaved rounds of criterion and Pinocchio (default 3; 1 with --skip-rust)")
    a = ap.parse_args()
    if a.rounds < 1:
        raise Failure(f"--rounds {a.rounds}: at least 1")

    meta = cargo_metadata()
    if meta is None and not a.skip_rust:
        raise Failure("cargo not found (install the Rust toolchain, or use --skip-rust with results on disk)")
    target = target_dir(meta)
    results = criterion_dir(target)
    log(f"cargo target directory: {target}" + ("" if meta else " (cargo not found: not asked)"))
    # what can be checked before the long steps
    if a.skip_rust:
        require_criterion_results(results, f": run without --skip-rust (or `{' '.join(CARGO_BENCH)}`) first")
    else:
        check_bench_target(meta)
    if a.pinocchio_bin:
        binary = os.path.abspath(a.pinocchio_bin)
        if not os.access(binary, os.X_OK):
            raise Failure(f"--pinocchio-bin {a.pinocchio_bin}: not an executable file")
    else:
        prefix = ensure_venv(os.path.abspath(a.venv or os.path.join(target, "pinocchio-venv")))
        binary = build_bench(prefix, os.path.join(target, "pinocchio-bench"), a.rebuild)

    # ours, then Pinocchio, back to back on the same machine, in interleaved rounds (criterion
    # overwrites its `new` estimates each run: a round's medians are read before the next)
    out_dir = os.path.join(target, "bench")
    os.makedirs(out_dir, exist_ok=True)
    # the control ticks' parameters and states with their reference τ, once for all rounds
    hfic = hfic_binary(meta, target)
    scenarios = tick_scenarios()
    controls = {g: prepare_control(hfic, g, scenarios[g], out_dir) for g, *_ in ROBOTS}
    rounds = []
    for k in range(1 if a.skip_rust else a.rounds):
        since = None if a.skip_rust else time.time()
        if not a.skip_rust:
            log(f"round {k + 1} of {a.rounds}")
            run_criterion(a.filter, target, out_dir)
            require_criterion_results(results, f" after `{' '.join(CARGO_BENCH)}`" +
                                      (f" (does --filter {a.filter} match any id?)" if a.filter else ""))
        pin = {g: run_pinocchio(binary, g, urdf, tip, lock, controls[g], out_dir)
               for g, urdf, tip, lock in ROBOTS}
        rounds.append(collect_round(results, pin, since))

    md = table(rounds)
    print(md)
    path = os.path.join(out_dir, "compare.md")
    with open(path, "w", encoding="utf-8") as f:
        f.write(md + "\n")
    log(f"wrote {path}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Failure as e:
        print(f"bench_compare: error: {e}", file=sys.stderr)
        sys.exit(1)
    except OSError as e:  # a file or program that a step needs is missing or unwritable
        where = f"{e.filename}: " if e.filename else ""
        print(f"bench_compare: error: {where}{e.strerror or e}", file=sys.stderr)
        sys.exit(1)
    except KeyboardInterrupt:
        print("bench_compare: interrupted", file=sys.stderr)
        sys.exit(130)
