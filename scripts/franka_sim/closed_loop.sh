#!/usr/bin/env bash
# The closed-loop test against franka-sim (CI step of .ci/run; docs/robot.md):
#   scripts/franka_sim/closed_loop.sh VENV HFIC OUT
# VENV: a venv with franka-sim==1.1.7; HFIC: the hfic binary; OUT: output folder.
# For each scenario (plane, cylinder) and law (proposed, conventional): a fresh franka-sim on
# 127.0.0.1 with the scenario's scene (one client per server), `hfic robot run`, the server
# stopped by its PID; then a run with a stalled callback, which must be stopped and reported;
# then the table (scripts/franka_sim/evaluate.py) against lwr-sim on the same scenarios.
# A short stall must be caught by the supervisor (control::robot) before the robot's reflex.
# Every server binds loopback only, every wait is bounded, and the trap stops the server by its
# PID on any exit: nothing outlives the script.
set -euo pipefail
venv="$1"; hfic="$2"; out="$3"
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
port=1337
rm -rf "$out"; mkdir -p "$out/runs"
server_pid=""

stop_server() {
    if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then
        kill -TERM "$server_pid" 2>/dev/null || true
        for _ in $(seq 1 100); do kill -0 "$server_pid" 2>/dev/null || break; sleep 0.1; done
        kill -KILL "$server_pid" 2>/dev/null || true
        wait "$server_pid" 2>/dev/null || true
    fi
    server_pid=""
}
trap stop_server EXIT INT TERM

# start_server SCENE PROBE LOG [LAUNCHER OPTION]: franka-sim on 127.0.0.1:$port, ready within 60 s
start_server() {
    "$venv/bin/python" "$here/launch.py" --scene "$1" --probe "$2" --port "$port" --time-limit 300 \
        ${4:-} > "$3" 2>&1 &
    server_pid=$!
    if ! timeout 90 "$venv/bin/franka-sim-check" --host 127.0.0.1 --port "$port" --timeout 60 > /dev/null; then
        echo "franka-sim did not become ready; its log:" >&2
        cat "$3" >&2
        return 1
    fi
}

echo "-- lwr-sim on the same scenarios (the FR3 URDF as plant)"
"$hfic" run "$root/scenarios/robot/fr3_plane.toml" "$root/scenarios/robot/fr3_cylinder.toml" \
    --quiet --out "$out/lwr" > "$out/lwr.log" 2>&1 || true   # a non-physical law is a result here
test -s "$out/lwr/fr3_plane/summary.json"
test -s "$out/lwr/fr3_cylinder/summary.json"

# surface, law, launcher option (the last: the proposed law on the plane without MuJoCo's joint
# friction, which franka-sim's τ_J (= the command) passes to the observer)
for case in "plane proposed" "plane conventional" "cylinder proposed" "cylinder conventional" \
            "plane proposed --no-joint-friction"; do
    read -r surface law option <<< "$case"
    tag=""; [ -n "$option" ] && tag="_nofriction"
    {
        run="$out/runs/fr3_${surface}_${law}${tag}"
        mkdir -p "$run"
        echo "-- franka-sim: fr3_$surface / $law ${option}"
        start_server "$root/models/fr3_mjcf/scene_$surface.xml" "$run/contact.csv" "$run/server.log" "$option"
        # 6 s of robot time at 0.6-0.86x real time, the move to q0, the start: well under 120 s
        status=0
        timeout 120 "$hfic" robot run "$root/scenarios/robot/fr3_$surface.toml" --law "$law" \
            --out "$run" > "$run/client.log" 2>&1 || status=$?
        stop_server
        cat "$run/client.log"
        echo "fr3_$surface $law ${option:-}" > "$run/scenario_law.txt"
        echo "1.5" > "$run/from.txt"   # [metrics] from of both scenarios
        # a run that did not start leaves no log: evaluate.py --check fails on it at the end
        if [ "$status" -ne 0 ]; then echo "   (hfic robot run exited $status)"; fi
    }
done

echo "-- a stalled controller is detected: the callback blocks 100 ms at t = 2 s"
stall="$out/stall"
mkdir -p "$stall"
start_server "$root/models/fr3_mjcf/scene_plane.xml" "$stall/contact.csv" "$stall/server.log"
status=0
timeout 120 "$hfic" robot run "$root/scenarios/robot/fr3_plane.toml" --law proposed --out "$stall" \
    --stall-at 2.0 --stall-ms 100 > "$stall/client.log" 2>&1 || status=$?
stop_server
cat "$stall/client.log"
if [ "$status" -eq 0 ]; then
    echo "FAIL: the stalled run completed as if nothing happened" >&2
    exit 1
fi
if ! grep -Eq "stalled|communication_constraints_violation|robot stopped the motion" "$stall/client.log"; then
    echo "FAIL: the stalled run did not report a stall" >&2; exit 1
fi
python3 -c "import json,sys; e=json.load(open(sys.argv[1]))['error']; assert e, 'no error recorded'; print('stall detected:', e)" "$stall/summary.json"

echo "-- a short stall (15 ms at t = 3 s) is caught by the supervisor's guards before the robot's reflex"
short="$out/stall_guards"
mkdir -p "$short"
start_server "$root/models/fr3_mjcf/scene_plane.xml" "$short/contact.csv" "$short/server.log"
status=0
timeout 120 "$hfic" robot run "$root/scenarios/robot/fr3_plane.toml" --law proposed --out "$short" \
    --stall-at 3.0 --stall-ms 15 > "$short/client.log" 2>&1 || status=$?
stop_server
cat "$short/client.log"
if [ "$status" -ne 0 ]; then
    echo "FAIL: the robot stopped on a 15 ms stall (its reflex came first)" >&2; exit 1
fi
# the supervisor's stale-input fault (guard bit 512) and the fault phase (7: the safe command,
# gravity and damping) right after the stall, in robot time
python3 - "$short/robot_log.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
h = rows[0]
t, ph, gf = h.index("t [s]"), h.index("phase [1]"), h.index("guard_flags [1]")
hit = [r for r in rows[1:] if float(r[t]) >= 3.0 and int(float(r[gf])) & 512 and int(float(r[ph])) == 7]
assert hit, "no stale-input fault after the stall"
first = float(hit[0][t])
assert first < 3.05, f"the fault came late, at t = {first} s"
print(f"stall caught by the guards at t = {first:.3f} s: safe command (phase fault, bit STALE) until the end")
PY

echo "-- the client's own stall check: a server that does not abort on lost cycles"
stall2="$out/stall_own_check"
mkdir -p "$stall2"
start_server "$root/models/fr3_mjcf/scene_plane.xml" "$stall2/contact.csv" "$stall2/server.log" "--no-comm-constraints"
status=0
timeout 120 "$hfic" robot run "$root/scenarios/robot/fr3_plane.toml" --law proposed --out "$stall2" \
    --stall-at 2.0 --stall-ms 100 > "$stall2/client.log" 2>&1 || status=$?
stop_server
cat "$stall2/client.log"
if [ "$status" -eq 0 ] || ! grep -q "the controller stalled at t = " "$stall2/client.log"; then
    echo "FAIL: the client's stall check did not stop the run" >&2; exit 1
fi

echo "-- refuses to start: the robot serves a different model (joint 4's upper limit changed)"
sed 's/upper="-0.1458"/upper="-0.2"/' "$root/models/fr3.urdf" > "$out/other_robot.urdf"
mkdir -p "$out/mismatch"
start_server "$root/models/fr3_mjcf/scene_plane.xml" "$out/mismatch/contact.csv" "$out/mismatch/server.log" \
    "--urdf $out/other_robot.urdf"
status=0
timeout 60 "$hfic" robot run "$root/scenarios/robot/fr3_plane.toml" --out "$out/mismatch" > "$out/mismatch.log" 2>&1 || status=$?
stop_server
cat "$out/mismatch.log"
if [ "$status" -eq 0 ] || ! grep -q "is not the robot's: joint 3 (\`joint4\`): upper position limit" "$out/mismatch.log"; then
    echo "FAIL: a robot with another model was not refused" >&2; exit 1
fi
test ! -e "$out/mismatch/robot_log.csv"   # refused before any motion

echo "-- refuses to start: no robot at the address (nothing listens on 127.0.0.1:$port now)"
status=0
timeout 60 "$hfic" robot run "$root/scenarios/robot/fr3_plane.toml" --out "$out/refused" > "$out/refused.log" 2>&1 || status=$?
cat "$out/refused.log"
if [ "$status" -eq 0 ] || ! grep -q "robot at 127.0.0.1" "$out/refused.log"; then
    echo "FAIL: a start without a robot was not refused" >&2; exit 1
fi

echo "-- the table: franka-sim (MuJoCo contact force as truth) beside lwr-sim"
"$venv/bin/python" "$here/evaluate.py" --runs "$out/runs" --lwr "$out/lwr" --out "$out/table.md" --check
