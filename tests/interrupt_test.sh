#!/usr/bin/env bash
# SIGINT and SIGTERM stop a mission at its next tick: it exits 128 + the signal, the files it
# had finished are complete (no temporary file is left), and report.json says it was
# interrupted, when and in which phase.
set -u
rescue=$1
source "$(dirname "${BASH_SOURCE[0]}")/script_helpers.sh"

# The large arena's route (about 5 minutes here): the small one's finished before a signal
# at 12 s on an idle machine.
arena="$(dirname "${BASH_SOURCE[0]}")/../assets/arenas/large_52x15.yaml"

run_and_signal() {  # signal name, expected exit status, seconds before the signal
  local sig=$1 expected=$2 after=$3 out="$work/$1"
  "$rescue" mission --arena "$arena" --out "$out" >"$work/$sig.stdout" 2>"$work/$sig.stderr" &
  local pid=$!
  sleep "$after"
  kill -s "$sig" "$pid"
  wait "$pid"
  local status=$?
  [[ $status -eq $expected ]] || fail "$sig: exit $status, expected $expected ($(tail -3 "$work/$sig.stderr"))"
  local dir="$out/large_52x15"
  local report="$dir/report.json"
  if [[ ! -f "$report" ]]; then
    fail "$sig: no report.json"
    return
  fi
  [[ $(field "$report" "['interrupted']") == True ]] || fail "$sig: report not marked interrupted"
  [[ $(field "$report" "['interrupt']['signal']") == "SIG$sig" ]] || fail "$sig: $(field "$report" "['interrupt']")"
  [[ $(field "$report" "['stop_reason']") == interrupted ]] || fail "$sig: stop_reason $(field "$report" "['stop_reason']")"
  # Everything written is whole: no temporary names left, the maps there and readable.
  local leftovers
  leftovers=$(find "$out" -name '*.tmp' -o -name '*.part*')
  [[ -z $leftovers ]] || fail "$sig: temporary files left: $leftovers"
  for f in metric_map.grid metric_map.bt metric_map_occupied.ply report.json; do
    [[ -s "$dir/$f" ]] || fail "$sig: $f missing or empty"
  done
  "$rescue" grid-info "$dir/metric_map.grid" >/dev/null 2>&1 ||
    fail "$sig: metric_map.grid does not load"
  [[ ! -d "$dir/pictures" ]] || fail "$sig: pictures drawn after the interrupt"
}

run_and_signal INT 130 12
run_and_signal TERM 143 12

finish "interrupt test"
