"""The closed-loop test's numbers: each `hfic robot run` on franka-sim against the MuJoCo contact
force its launcher logged (the truth), side by side with lwr-sim on the same scenario.

    python scripts/franka_sim/evaluate.py --runs DIR --lwr DIR --out table.md [--check]

`--runs DIR` holds one folder per run, `<scenario>_<law>/`, with the client's `robot_log.csv`
and `summary.json` (hfic robot run) and the launcher's `contact.csv`; `--lwr DIR` holds
`hfic run`'s `<scenario>/summary.json`. Metrics as `hfic_repro::metrics` computes them on
lwr-sim, over t ≥ `metrics.from` of the scenario (given per run in `from.txt`), for a supervised
run from its first tracking tick at path time ≥ `metrics.from` to its lift-off:
- force error: RMS and max of F_true − F_des, F_true the MuJoCo normal force of the tool-surface
  contacts of the physics steps that published the state of each callback (joined on the
  robot's message id = robot time in ms);
- contact lost: the time with F_true = 0 (no tool-surface contact), and the lift-offs;
- the observer's error: RMS of F̂_Φ (fed to the law) − F_true;
- lost cycles, the callback's work time p50/p99/max (summary.json).
`--check` exits non-zero when a run did not start, a log is not finite, or a run of the proposed
law did not complete (the robot stopping the conventional law is a result); the targets
(0 lost cycles; proposed on the plane at most 2× lwr-sim's force error) are reported as
benchmarks, not asserted.
"""

import argparse
import csv
import json
import math
import os
import sys


# control::robot::Phase::Track in the logs' `phase` column
TRACK, LIFT_OFF = 3, 4


def read_csv(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        head = next(r)
        cols = {h: i for i, h in enumerate(head)}
        rows = [[float(x) for x in row] for row in r]
    return cols, rows


def truth_by_message(probe):
    cols, rows = read_csv(probe)
    mi, fi = cols["message_id [1]"], cols["f_normal [N]"]
    acc = {}
    for row in rows:
        k = int(row[mi])
        s, n = acc.get(k, (0.0, 0))
        acc[k] = (s + row[fi], n + 1)
    return {k: s / n for k, (s, n) in acc.items()}


def evaluate(run_dir, t_from):
    cols, rows = read_csv(os.path.join(run_dir, "robot_log.csv"))
    truth = truth_by_message(os.path.join(run_dir, "contact.csv"))
    ids = sorted(truth)
    t_i, rt_i = cols["t [s]"], cols["robot_time [s]"]
    fd_i, fm_i = cols["f_des [N]"], cols["f_meas [N]"]
    e2, emax, n, lost, lifts, m2 = 0.0, 0.0, 0, 0.0, 0, 0.0
    was_in, missing = True, 0
    j = 0
    finite = all(math.isfinite(x) for row in rows for x in row)
    # a supervised run (every robot run): its tracking phase from path time `from` on, as
    # hfic_repro::metrics windows a supervised lwr-sim run
    ph_i, pt_i = cols.get("phase [1]"), cols.get("path_time [s]")
    supervised = ph_i is not None and any(row[ph_i] > 0 for row in rows)
    tracked = ended = False
    for row in rows:
        if supervised:
            # from the first tracking tick at path time ≥ from to the lift-off (a re-approach
            # or a fault in between is part of the task)
            tracked |= row[ph_i] == TRACK
            ended |= row[ph_i] == LIFT_OFF
            if not tracked or ended or row[pt_i] < t_from:
                continue
        elif row[t_i] < t_from:
            continue
        mid = round(row[rt_i] * 1000.0)
        if mid in truth:
            f = truth[mid]
        else:
            # the last physics step published before this state
            missing += 1
            while j + 1 < len(ids) and ids[j + 1] <= mid:
                j += 1
            f = truth[ids[j]] if ids else float("nan")
        e = f - row[fd_i]
        e2 += e * e
        emax = max(emax, abs(e))
        m2 += (row[fm_i] - f) ** 2
        n += 1
        inside = f > 0.0
        if not inside:
            lost += 0.001
            if was_in:
                lifts += 1
        was_in = inside
    summary = json.load(open(os.path.join(run_dir, "summary.json")))
    return {
        "force_rms": math.sqrt(e2 / n) if n else float("nan"),
        "force_max": emax,
        "contact_lost": lost,
        "liftoffs": lifts,
        "observer_rms": math.sqrt(m2 / n) if n else float("nan"),
        "ticks": n,
        "unmatched": missing,
        "finite": finite,
        "summary": summary,
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", required=True)
    ap.add_argument("--lwr", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    lines = [
        "| scenario | law | franka-sim force error RMS / max [N] | lwr-sim force error RMS / max [N] | "
        "franka-sim contact lost [s] (lift-offs) | lwr-sim contact lost [s] (lift-offs) | "
        "observer error RMS [N] | lost cycles | tick p50 / p99 / max [µs] | rate-limited ticks | completed |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    failures, results = [], {}
    for name in sorted(os.listdir(args.runs)):
        d = os.path.join(args.runs, name)
        if not os.path.isfile(os.path.join(d, "from.txt")):
            continue
        scenario, law, *option = open(os.path.join(d, "scenario_law.txt")).read().split()
        label = law + (f" ({' '.join(option)})" if option else "")
        if not os.path.isfile(os.path.join(d, "robot_log.csv")):
            why = open(os.path.join(d, "client.log")).read().strip().replace("\n", " ")
            failures.append(f"{scenario}/{label}: did not run: {why}")
            lines.append(f"| {scenario} | {label} | | | | | | | | | **NO**: did not run: {' '.join(str(why).split())} |")
            continue
        r = evaluate(d, float(open(os.path.join(d, "from.txt")).read()))
        s = r["summary"]
        lwr = json.load(open(os.path.join(args.lwr, scenario, "summary.json")))
        lm = next(l["metrics"] for c in lwr["cases"] for l in c["laws"] if l["law"] == law)
        done = s["error"] is None and r["finite"]
        # the proposed law must run to the end; the robot stopping the conventional law (a reflex
        # at the speed it cannot hold contact) is a result, reported in the table
        if not r["finite"] or (not done and law == "proposed"):
            failures.append(f"{scenario}/{label}: {s['error'] or 'non-finite log'}")
        results[(scenario, law, " ".join(option))] = (r, lm)
        lines.append(
            f"| {scenario} | {label} | {r['force_rms']:.3f} / {r['force_max']:.3f} | "
            f"{lm['force_rms']:.3f} / {lm['force_max']:.3f} | {r['contact_lost']:.3f} ({r['liftoffs']}) | "
            f"{lm['contact_lost']:.3f} ({lm['liftoffs']}) | {r['observer_rms']:.3f} | {s['lost_cycles']} | "
            f"{s['tick_p50'] * 1e6:.0f} / {s['tick_p99'] * 1e6:.0f} / {s['tick_max'] * 1e6:.0f} | "
            f"{s['rate_limited']} | {'yes' if done else '**NO**: ' + ' '.join((s['error'] or 'non-finite log').split())} |"
        )
    notes = []
    lost = sum(r["summary"]["lost_cycles"] for r, _ in results.values())
    notes.append(f"- target 0 lost cycles at the sim's pace: {lost} lost over {len(results)} runs")
    for key in [k for k in results if k[:2] == ("fr3_plane", "proposed")]:
        r, lm = results[key]
        ratio = r["force_rms"] / lm["force_rms"] if lm["force_rms"] > 0 else float("inf")
        notes.append(
            f"- target proposed law on the plane{' (' + key[2] + ')' if key[2] else ''} ≤ 2× lwr-sim's "
            f"force error: {r['force_rms']:.3f} N vs "
            f"{lm['force_rms']:.3f} N = {ratio:.2f}× ({'met' if ratio <= 2.0 else 'not met'})"
        )
    text = "\n".join(lines) + "\n\n" + "\n".join(notes) + "\n"
    open(args.out, "w").write(text)
    print(text)
    if args.check and failures:
        print("runs that did not complete:\n  " + "\n  ".join(failures), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
