#!/usr/bin/env bash
# The command line: bad input exits 2 with one message naming the file and line, and writes
# nothing; --help works on every command; frames are written.
set -u
rescue=$1
assets=$2
source "$(dirname "${BASH_SOURCE[0]}")/script_helpers.sh"

expect_exit() {  # expected_status description command...
  local expected=$1 what=$2
  shift 2
  "$@" >"$work/stdout" 2>"$work/stderr"
  local status=$?
  [[ $status -eq $expected ]] || fail "$what: exit $status, expected $expected ($(cat "$work/stderr"))"
}

for cmd in mission frames bench check arena-gen dataset train-seg eval-seg bench-seg train-det \
  eval-det bench-det topology traversability scenario grid-info; do
  expect_exit 0 "$cmd --help" "$rescue" "$cmd" --help
  grep -q -- "--" "$work/stdout" || fail "$cmd --help printed no options"
done

printf 'format: rescue-arena/1\nname: bad\nsize: [6, -4]\nrobot: {at: [1, 1]}\ngoal: [2, 2]\n' \
  >"$work/bad.yaml"
expect_exit 2 "mission on a malformed arena" "$rescue" mission --arena "$work/bad.yaml" --out "$work/out"
grep -q "bad.yaml:3: size: expected two positive lengths" "$work/stderr" ||
  fail "message does not name file, line and field: $(cat "$work/stderr")"
[[ $(wc -l <"$work/stderr") -eq 1 ]] || fail "expected one line of error"
[[ ! -e "$work/out" ]] || fail "a failed mission wrote output"

expect_exit 2 "missing arena file" "$rescue" mission --arena "$work/none.yaml" --out "$work/out"
grep -q "none.yaml: cannot read the file" "$work/stderr" || fail "unreadable file not named"
expect_exit 2 "check on a malformed arena" "$rescue" check "$work/bad.yaml"

printf 'format: rescue-robot/1\n' >"$work/robot.yaml"
expect_exit 2 "malformed robot file" "$rescue" mission --robot "$work/robot.yaml" --out "$work/out"
grep -q "robot.yaml:1: missing required field 'name'" "$work/stderr" || fail "robot error: $(cat "$work/stderr")"

expect_exit 2 "a metric map over its memory budget" "$rescue" mission --resolution 0.005 --out "$work/out"
grep -q "over the memory budget of 1024.0 MB" "$work/stderr" || fail "memory budget: $(cat "$work/stderr")"
[[ ! -e "$work/out" ]] || fail "a refused map wrote output"

expect_exit 2 "exploration without the semantic map" "$rescue" mission --explore --no-semantic --out "$work/out"
grep -q -- "--explore: exploration plans on the metric and semantic maps" "$work/stderr" ||
  fail "exploration error: $(cat "$work/stderr")"
[[ ! -e "$work/out" ]] || fail "a refused exploration wrote output"

# An exploration stopped by --max-time still draws the explorer's map: a PNG as wide against
# its height as the 6 x 4 m arena.
expect_exit 3 "an exploration stopped by --max-time" "$rescue" mission --explore --max-time 20 \
  --no-level-ramps-are-floor --no-fitted-ramp-slopes --out "$work/explore"
[[ $(field "$work/explore/small_6x4/report.json" "['stop_reason']") == timed_out ]] ||
  fail "exploration stop: $(field "$work/explore/small_6x4/report.json" "['stop_reason']")"
python3 - "$work/explore/small_6x4/exploration_map.png" <<'PY' || fail "exploration_map.png"
import struct, sys
head = open(sys.argv[1], "rb").read(24)
assert head[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
w, h = struct.unpack(">II", head[16:24])
assert h > 0 and abs(w / h - 1.5) < 0.1, (w, h)
PY
# `rescue traversability` rebuilds that map with the run's own rules unless told otherwise.
expect_exit 0 "traversability of the exploration" "$rescue" traversability "$work/explore/small_6x4"
grep -q "rules: the run's own (report.json options) but as given: fitted ramp slopes off, level ramps are floor off" \
  "$work/stdout" || fail "traversability rules: $(tail -2 "$work/stdout")"
expect_exit 0 "traversability with a rule given" "$rescue" traversability "$work/explore/small_6x4" \
  --level-ramps-are-floor
grep -q "level ramps are floor on" "$work/stdout" || fail "traversability rule: $(tail -1 "$work/stdout")"
expect_exit 0 "traversability's frontiers" "$rescue" traversability "$work/explore/small_6x4" \
  --frontiers --level-ramp-goals
grep -q "^frontiers: [0-9]* of [0-9]* clusters in the region" "$work/stdout" ||
  fail "traversability frontiers: $(tail -1 "$work/stdout")"
expect_exit 2 "traversability from a point off the map" "$rescue" traversability \
  "$work/explore/small_6x4" --at 40 40
grep -q "\-\-at 40.00 40.00: expected a point inside the map" "$work/stderr" ||
  fail "traversability --at error: $(cat "$work/stderr")"

expect_exit 2 "a missing segmentation weights file" "$rescue" mission --seg-model "$work/none.pt" --out "$work/out"
grep -q "none.pt: no such weights file" "$work/stderr" || fail "weights error: $(cat "$work/stderr")"
[[ ! -e "$work/out" ]] || fail "a mission without its weights wrote output"
expect_exit 2 "a missing detector weights file" "$rescue" mission --det-model "$work/none.pt" --out "$work/out"
grep -q "none.pt: no such weights file" "$work/stderr" || fail "detector weights error: $(cat "$work/stderr")"
[[ ! -e "$work/out" ]] || fail "a mission without its detector wrote output"
cp "$assets/models/victim_detector.pt" "$work/det.pt"
cp "$assets/models/dgcnn_slim.pt.json" "$work/det.pt.json"
expect_exit 2 "detector weights with another network's manifest" "$rescue" bench-det --model "$work/det.pt"
grep -q 'det.pt.json: format: expected "rescue-detector/1"' "$work/stderr" ||
  fail "detector manifest error: $(cat "$work/stderr")"
mkdir -p "$work/victims"
printf '{"format": "rescue-victims/1", "images": [{"file": "a.png", "boxes": [[1, 2, 3]]}]}' \
  >"$work/victims/labels.json"
expect_exit 2 "eval-det on a malformed data set" "$rescue" eval-det --data "$work/victims"
grep -q "labels.json: images\[0\].boxes\[0\]: expected a box" "$work/stderr" ||
  fail "data set error: $(cat "$work/stderr")"
expect_exit 2 "eval-det on a folder without labels" "$rescue" eval-det --data "$work"
grep -q "labels.json: cannot open it" "$work/stderr" || fail "data set error: $(cat "$work/stderr")"
expect_exit 2 "dataset --victims on a malformed arena" "$rescue" dataset --victims \
  --arenas "$work/bad.yaml" --out "$work/vdata"
[[ ! -e "$work/vdata" ]] || fail "a refused data set wrote output"
expect_exit 0 "dataset --victims" "$rescue" dataset --victims --views 3 \
  --arenas "$assets/arenas/small_6x4.yaml" --out "$work/vdata"
[[ $(ls "$work/vdata/images" | wc -l) -eq 3 ]] || fail "dataset --victims: not 3 images"
expect_exit 0 "eval-det on what dataset --victims wrote" "$rescue" eval-det --no-hog \
  --model "$assets/models/victim_detector.pt" --data "$work/vdata"
grep -q "detector  AP50" "$work/stdout" || fail "eval-det printed no score: $(cat "$work/stdout")"
expect_exit 2 "eval-seg with damaged weights" "$rescue" eval-seg --model "$work/robot.yaml" \
  --data "$work/robot.yaml"
grep -q "robot.yaml.json: no manifest" "$work/stderr" || fail "manifest error: $(cat "$work/stderr")"

expect_exit 2 "arena-gen with a bad size" "$rescue" arena-gen --size 5by4 --out "$work/gen.yaml"
grep -q -- "--size: expected WxH" "$work/stderr" || fail "size error: $(cat "$work/stderr")"
[[ ! -e "$work/gen.yaml" ]] || fail "a refused arena-gen wrote its file"
expect_exit 0 "arena-gen" "$rescue" arena-gen --seed 5 --size 6x4.8 --out "$work/gen.yaml"
expect_exit 0 "arena-gen again" "$rescue" arena-gen --seed 5 --size 6x4.8 --out "$work/gen2.yaml"
cmp -s "$work/gen.yaml" "$work/gen2.yaml" || fail "the same seed wrote different arenas"
expect_exit 0 "check a generated arena" "$rescue" check "$work/gen.yaml"

mkdir -p "$work/no_mission"
expect_exit 2 "topology on a folder with no mission in it" "$rescue" topology "$work/no_mission"
grep -q "no_mission/metric_map.grid" "$work/stderr" || fail "topology error: $(cat "$work/stderr")"
[[ ! -e "$work/no_mission/rebuilt" ]] || fail "a refused topology wrote its exports"
expect_exit 2 "traversability on a folder with no mission in it" "$rescue" traversability "$work/no_mission"
grep -q "no_mission/metric_map.grid" "$work/stderr" || fail "traversability error: $(cat "$work/stderr")"

expect_exit 0 "check the shipped arenas" "$rescue" check "$assets/arenas/small_6x4.yaml"
expect_exit 0 "check the large arena" "$rescue" check "$assets/arenas/large_52x15.yaml"

expect_exit 0 "frames" "$rescue" frames --out "$work/frames" --every 30 --max-frames 2 --ply
for f in color_000000.png depth_000000.png depth_preview_000000.png class_000000.png \
  instance_000000.png cloud_000000.ply color_000030.png frames.json; do
  [[ -s "$work/frames/$f" ]] || fail "frames did not write $f"
done
[[ ! -e "$work/frames/color_000060.png" ]] || fail "--max-frames 2 wrote a third frame"

# Fault options and golden files: bad input named, nothing run.
printf 'format: rescue-scenario/1\narena: %s\nfaults:\n  stuck_wheel: {wheel: middle}\nexpect: [route_completed == true]\n' \
  "$assets/arenas/small_6x4.yaml" >"$work/fault.yaml"
expect_exit 2 "a stuck wheel that is no wheel" "$rescue" scenario "$work/fault.yaml" --out "$work/out"
grep -q "fault.yaml:4: faults.stuck_wheel.wheel: expected front_left, rear_left, front_right or rear_right" \
  "$work/stderr" || fail "stuck wheel error: $(cat "$work/stderr")"
printf 'format: rescue-scenario/1\narena: %s\nfaults: {victim_glimpse: {victim: 9, frames: 2}}\nexpect: [route_completed == true]\n' \
  "$assets/arenas/small_6x4.yaml" >"$work/glimpse.yaml"
expect_exit 2 "a glimpse of a victim the arena lacks" "$rescue" scenario "$work/glimpse.yaml" --check
grep -q "victim: expected a victim's index, 0 to 3" "$work/stderr" || fail "glimpse error: $(cat "$work/stderr")"
printf '{"format": "rescue-golden/1"}' >"$work/golden.json"
expect_exit 2 "a golden file without runs" "$rescue" scenario "$work/glimpse.yaml" --golden "$work/golden.json"
expect_exit 2 "--update-golden without --golden" "$rescue" scenario "$work/fault.yaml" --update-golden
[[ ! -e "$work/out" ]] || fail "a scenario with bad input wrote output"

# Grid files: a truncated one is refused with the reason.
printf 'RESCUEGRID1\n\001\000' >"$work/short.grid"
expect_exit 2 "a truncated grid file" "$rescue" grid-info "$work/short.grid"
grep -q "short.grid: " "$work/stderr" || fail "grid error: $(cat "$work/stderr")"

finish "cli_test"
