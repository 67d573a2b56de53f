# Sourced by the shell tests: a scratch folder removed on exit, failure counting, a JSON field
# reader, and the closing verdict.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
# field FILE "['a']['b']": prints the JSON value (Python's repr for booleans: True / False).
field() { python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(eval('r' + sys.argv[2]))" "$@"; }
# finish NAME: exit 1 with the count if anything failed, else say NAME passed.
finish() {
  if ((failures > 0)); then
    echo "$failures failure(s)"
    exit 1
  fi
  echo "$1 passed"
}
