#!/usr/bin/env python3
"""Compare two dynamics files in the oracle format (tests/fixtures/*.json) field by field.

    python3 scripts/compare_oracle.py REFERENCE.json OTHER.json [--tol 1e-9] [--scale-free]

REFERENCE is usually the output of scripts/pinocchio_oracle.py and OTHER that of `hfic dump`
(or of the oracle again, run with --states REFERENCE). Plain Python 3, no packages needed.

Joints are matched by name through meta.joint_names when both files have it (in file order
otherwise), so OTHER may list its joints in another order. The samples are compared pairwise, in
order: both files must hold the same number, and they should be the same states (q, qd, qdd and
aba_tau are compared like every other field, so a mismatch shows up there first).

For every field and every sample, with d = max|other - ref| and s = max|ref| over the entries:
  abs        d
  rel        d / (1 + s)     the measure --tol applies to (and the one of the rbd fixture test)
  scale-free d / s           (0 when d = 0); enforced too with --scale-free
The table shows the worst of each over all samples. Exit status 0 when every field present in
REFERENCE is in OTHER, has the same shape and is within --tol; 1 otherwise or on any error
(one line on stderr).
"""
import argparse
import json
import math
import sys

# How the joints index a field: "v" vector of nv, "m" nv x nv, "j" 6 x nv (columns), "x" no joint index.
KINDS = {
    "q": "v", "qd": "v", "qdd": "v", "aba_tau": "v",
    "g": "v", "tau_rnea": "v", "aba_qdd": "v",
    "M": "m", "C": "m", "J": "j",
    "Jdot_qd": "x", "tip_pos": "x", "tip_rot": "x",
}
ORDER = ["q", "qd", "qdd", "aba_tau", "g", "M", "C", "tau_rnea", "J", "Jdot_qd", "tip_pos", "tip_rot",
         "aba_qdd"]


class CompareError(Exception):
    """A failure reported as one line."""


def load(path):
    try:
        with open(path) as f:
            doc = json.load(f)
    except OSError as e:
        raise CompareError(f"cannot read {path}: {e.strerror}")
    except ValueError as e:
        raise CompareError(f"{path}: not JSON ({e})")
    if not isinstance(doc, dict) or not isinstance(doc.get("samples"), list):
        raise CompareError(f"{path}: no 'samples' list (not an oracle-format file)")
    meta = doc.get("meta")
    doc["meta"] = meta if isinstance(meta, dict) else {}
    return doc


def joint_map(ref, other, ref_path, other_path):
    """For each reference joint k, the index of the same joint in OTHER."""
    rn, on = ref["meta"].get("joint_names"), other["meta"].get("joint_names")
    if rn is None or on is None:
        return None
    if sorted(rn) != sorted(on):
        only_ref = [j for j in rn if j not in on]
        only_other = [j for j in on if j not in rn]
        raise CompareError(f"the joints differ: only in {ref_path}: {only_ref}, only in {other_path}: {only_other}")
    if len(set(rn)) != len(rn):
        raise CompareError(f"{ref_path}: repeated joint names")
    return [on.index(j) for j in rn]


def reorder(value, kind, perm):
    """OTHER's value in the reference's joint order (None if its shape does not allow it)."""
    if perm is None or kind == "x":
        return value
    try:
        if kind == "v":
            return [value[p] for p in perm]
        if kind == "m":
            return [[value[r][c] for c in perm] for r in perm]
        if kind == "j":
            return [[row[c] for c in perm] for row in value]
    except (IndexError, TypeError, KeyError):
        return None
    return value


def flatten(value):
    """(shape, flat list of floats) of a number or a rectangular nested list; None otherwise."""
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return (), [float(value)]
    if not isinstance(value, list):
        return None
    parts = [flatten(v) for v in value]
    if any(p is None for p in parts) or len({p[0] for p in parts}) > 1:
        return None
    inner = parts[0][0] if parts else ()
    return (len(value),) + inner, [x for p in parts for x in p[1]]


def errors(ref, got):
    """(abs, rel, scale-free) of one field of one sample, or None when the shapes differ."""
    a, b = flatten(ref), flatten(got)
    if a is None or b is None or a[0] != b[0]:
        return None
    d = max((abs(y - x) for x, y in zip(a[1], b[1])), default=0.0)
    s = max((abs(x) for x in a[1]), default=0.0)
    if math.isnan(d):
        d = math.inf
    return d, d / (1.0 + s), (0.0 if d == 0 else (d / s if s > 0 else math.inf))


def compare(ref, other, ref_path, other_path):
    """{field: [abs, rel, scale-free] worst over samples, or a string saying what is wrong}."""
    nr, no = len(ref["samples"]), len(other["samples"])
    if nr != no:
        raise CompareError(f"{ref_path} has {nr} samples, {other_path} has {no}")
    if nr == 0:
        raise CompareError(f"{ref_path}: no samples")
    perm = joint_map(ref, other, ref_path, other_path)
    fields = [f for f in ORDER if f in ref["samples"][0]]
    fields += sorted(f for f in ref["samples"][0] if f not in KINDS)
    result = {}
    for i, (rs, os_) in enumerate(zip(ref["samples"], other["samples"])):
        for f in fields:
            if isinstance(result.get(f), str):
                continue
            if f not in rs:
                result[f] = f"missing in {ref_path} samples[{i}]"
                continue
            if not isinstance(os_, dict) or f not in os_:
                result[f] = f"missing in {other_path} samples[{i}]"
                continue
            got = reorder(os_[f], KINDS.get(f, "x"), perm)
            e = None if got is None else errors(rs[f], got)
            if e is None:
                shape = flatten(os_[f])
                result[f] = (f"samples[{i}]: shape {shape[0] if shape else '?'} in {other_path}, "
                             f"{flatten(rs[f])[0] if flatten(rs[f]) else '?'} in {ref_path}")
                continue
            worst = result.setdefault(f, [0.0, 0.0, 0.0])
            for k in range(3):
                worst[k] = max(worst[k], e[k])
    return result


def meta_notes(ref, other):
    """Differences of the set-up that explain a failed comparison."""
    notes = []
    for key in ("tip_frame", "gravity", "nv"):
        a, b = ref["meta"].get(key), other["meta"].get(key)
        if a is not None and b is not None and a != b:
            notes.append(f"meta.{key} differs: {a} vs {b}")
    return notes


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("reference", help="reference JSON (e.g. the Pinocchio oracle's)")
    ap.add_argument("other", help="JSON to check (e.g. hfic dump's)")
    ap.add_argument("--tol", type=float, default=1e-9, help="largest accepted rel error (default 1e-9)")
    ap.add_argument("--scale-free", action="store_true", help="also require the scale-free error <= --tol")
    a = ap.parse_args(argv)
    if not a.tol >= 0:
        raise CompareError("--tol must be a number >= 0")
    ref, other = load(a.reference), load(a.other)
    result = compare(ref, other, a.reference, a.other)
    width = max(len(f) for f in result)
    print(f"{'field':<{width}}  {'max abs':>9}  {'max rel':>9}  {'scale-free':>10}")
    failed = []
    for f, r in result.items():
        if isinstance(r, str):
            print(f"{f:<{width}}  {r}")
            failed.append(f)
            continue
        over = not r[1] <= a.tol or (a.scale_free and not r[2] <= a.tol)
        if over:
            failed.append(f)
        print(f"{f:<{width}}  {r[0]:9.2e}  {r[1]:9.2e}  {r[2]:10.2e}{'  FAIL' if over else ''}")
    worst = max((r[1] for r in result.values() if not isinstance(r, str)), default=0.0)
    n = len(ref["samples"])
    measure = "rel and scale-free" if a.scale_free else "rel"
    if failed:
        for note in meta_notes(ref, other):
            print(f"note: {note}")
        print(f"FAIL: {len(failed)} of {len(result)} fields over {measure} {a.tol:g} or missing "
              f"({', '.join(failed)}); {n} samples")
        return 1
    print(f"OK: {len(result)} fields, {n} samples, worst rel {worst:.1e} <= {a.tol:g} ({measure})")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except CompareError as e:
        print(f"compare_oracle: error: {e}", file=sys.stderr)
        sys.exit(1)
    except KeyboardInterrupt:
        print("compare_oracle: interrupted", file=sys.stderr)
        sys.exit(130)
