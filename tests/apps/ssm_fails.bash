# Sourced by the tests/apps scripts of `ssmkit ssm`'s bad input (not a test itself: ctest runs *.sh):
#   fails EXPECTED_TEXT [--set ...]
# runs `$cli ssm "$config" --no-plots` with the given arguments into "$work/bad" and requires that it fails and
# that its error says EXPECTED_TEXT (a fixed string). $cli, $config and $work are the sourcing script's.
fails() {
  local expected=$1
  shift
  if "$cli" ssm "$config" --no-plots --out "$work/bad" "$@" 2> "$work/bad.log"; then
    echo "accepted: $*" >&2; exit 1
  fi
  grep -qF -- "$expected" "$work/bad.log" || { echo "no '$expected' in:" >&2; cat "$work/bad.log" >&2; exit 1; }
}
