#!/usr/bin/env bash
# `rescue mission --window` under a virtual X server (xvfb-run): the window shows the mission's
# view at real-time pace and the mission's results are the same as headless; without a display
# it stops before the mission with the reason, having written nothing.
set -u
rescue=$1
source "$(dirname "${BASH_SOURCE[0]}")/script_helpers.sh"

# 4 s simulated: the mission stops on its time limit (exit 3, as asked). The X authority file
# lives in the test's own folder: xvfb-run's temporary folder of its own failed its clean-up
# once in CI (exit 5 after a passing mission), which is no fault of ours.
start=$(date +%s.%N)
xvfb-run -a -f "$work/xauthority" -e "$work/xvfb.log" "$rescue" mission --window --max-time 4 --no-navigate --out "$work/window" \
  >"$work/stdout" 2>"$work/stderr"
status=$?
end=$(date +%s.%N)
[[ $status -eq 3 ]] || fail "window mission: exit $status, expected 3 ($(tail -3 "$work/stderr"; tail -3 "$work/xvfb.log"))"
report="$work/window/small_6x4/report.json"
if [[ -f "$report" ]]; then
  # A frame per detector frame (every 6th of the 120 camera frames), none closed by a user.
  [[ $(field "$report" "['window']['frames_shown']") == 20 ]] || fail "frames shown: $(field "$report" "['window']")"
  [[ $(field "$report" "['window']['closed_by_user']") == False ]] || fail "window closed"
  # Real-time pace: 4 s simulated take at least 3.5 s of wall time (the first frame at 0 s).
  python3 -c "import sys; sys.exit(0 if float(sys.argv[2]) - float(sys.argv[1]) >= 3.5 else 1)" \
    "$start" "$end" || fail "faster than real time with a window"
  # The simulation is unchanged by the window.
  "$rescue" mission --max-time 4 --no-navigate --out "$work/headless" >/dev/null 2>&1
  headless="$work/headless/small_6x4/report.json"
  for key in "['pose_hash']" "['metric_map']['voxels']" "['victims']['found']" "['frames_rendered']"; do
    [[ $(field "$report" "$key") == $(field "$headless" "$key") ]] || fail "$key differs with a window"
  done
else
  fail "no report from the window mission"
fi

# No display: a clear reason, exit 1, nothing written.
env -u DISPLAY -u WAYLAND_DISPLAY "$rescue" mission --window --video --out "$work/nodisplay" \
  >"$work/stdout" 2>"$work/stderr"
status=$?
[[ $status -eq 1 ]] || fail "no display: exit $status, expected 1"
grep -q "window: cannot" "$work/stderr" || fail "no display: $(cat "$work/stderr")"
[[ ! -e "$work/nodisplay" ]] || fail "a mission that could not open its window wrote output"

finish "window test"
