#!/usr/bin/env bash
# The first run of ./ssmkit on a machine lacking Debian packages: a scratch copy of the
# script runs its set-up only (SSMKIT_SETUP_ONLY=1 / `./ssmkit setup`) with stand-in dpkg-query,
# apt-get, id and sudo on a PATH that reaches no real package tool, so nothing is installed or
# built. Each scenario checks the exit status, what apt-get was asked for (and through whom) and
# what the user was told.
#   bash tests/scripts/first_run.sh path/to/ssmkit WORKDIR
set -euo pipefail
script=$1
work=$2
rm -rf "$work" && mkdir -p "$work"

# Real tools the script needs, and nothing else: no real dpkg-query, apt-get or sudo is reachable.
mkdir -p "$work/tools"
for tool in bash env dirname awk grep mktemp tail rm mv nproc sed cat; do
  ln -s "$(command -v "$tool")" "$work/tools/$tool"
done

# Stand-ins. $STATE/missing lists the packages dpkg does not have; $STATE/uid is what `id -u`
# says; $STATE/fail_update, $STATE/fail_install make that apt-get step fail; every apt-get and
# sudo call is appended to $STATE/calls.
mkdir -p "$work/standin"
cat >"$work/standin/dpkg-query" <<'SH'
#!/usr/bin/env bash
# Like dpkg-query -W -f='${Package} ${Status}\n': exit 1 when any package was never installed.
exec awk -v missing_file="$STATE/missing" '
  BEGIN {
    while ((getline line < missing_file) > 0) missing[line] = 1
    for (i = 1; i < ARGC; i++) {
      p = ARGV[i]
      if (p ~ /^-/) continue
      if (p in missing) { print "dpkg-query: no packages found matching " p > "/dev/stderr"; rc = 1 }
      else print p " install ok installed"
    }
    exit rc
  }' "$@"
SH
cat >"$work/standin/apt-get" <<'SH'
#!/usr/bin/env bash
echo "apt-get $*" >>"$STATE/calls"
case " $* " in
  *" update "*) [ -e "$STATE/fail_update" ] && { echo "E: Failed to fetch the package lists" >&2; exit 100; }; exit 0 ;;
  *" install "*)
    [ -e "$STATE/fail_install" ] && { echo "E: Unable to locate package libceres-dev" >&2; exit 100; }
    [ -e "$STATE/install_does_nothing" ] && exit 0
    for p in "$@"; do grep -vx -- "$p" "$STATE/missing" >"$STATE/missing.new" || true; mv "$STATE/missing.new" "$STATE/missing"; done
    exit 0 ;;
esac
exit 0
SH
cat >"$work/standin/id" <<'SH'
#!/usr/bin/env bash
[ "$1" = -u ] && cat "$STATE/uid"
SH
cat >"$work/standin/sudo" <<'SH'
#!/usr/bin/env bash
echo "sudo $*" >>"$STATE/calls"
exec "$@"
SH
chmod +x "$work/standin"/*

failures=0
fail() { echo "FAIL [$scenario]: $*"; failures=$((failures + 1)); }

# scenario NAME UID WITH_SUDO MISSING... : a fresh scratch copy of the script and a fresh state.
scenario() {
  scenario=$1 uid=$2 with_sudo=$3; shift 3
  state="$work/$scenario"
  mkdir -p "$state/repo" "$state/bin"
  cp "$script" "$state/repo/ssmkit"
  printf '%s\n' "$@" >"$state/missing"
  echo "$uid" >"$state/uid"
  : >"$state/calls"
  for s in dpkg-query apt-get id; do ln -s "$work/standin/$s" "$state/bin/$s"; done
  [ "$with_sudo" = yes ] && ln -s "$work/standin/sudo" "$state/bin/sudo"
  return 0
}
# run_setup ARGS...: the set-up of `./ssmkit ARGS`, output in $state/out, status in $status.
run_setup() {
  set +e
  env -i PATH="$state/bin:$work/tools" STATE="$state" HOME="$state" TMPDIR="$state" \
    SSMKIT_SETUP_ONLY=1 SSMKIT_BUILD_DIR="$state/build" \
    bash "$state/repo/ssmkit" "$@" >"$state/out" 2>&1
  status=$?
  set -e
  [ -e "$state/build" ] && fail "the set-up created the build folder"
  return 0
}
expect_status() { [ "$status" "$1" 0 ] || fail "exit status $status (expected $1 0); output: $(cat "$state/out")"; }
expect_output() { grep -qF -- "$1" "$state/out" || fail "output lacks '$1'; output: $(cat "$state/out")"; }
# The packages (non-option words after "install") of the apt-get install call in $state/calls.
installed_by_apt() {
  grep -E '^apt-get .*install' "$state/calls" | sed 's/.* install //' | tr ' ' '\n' | grep -v '^-' | grep -v '^$' | sort | tr '\n' ' '
}

# 1. Everything installed: apt-get is never called and nothing is said about packages.
scenario all_installed 0 yes
run_setup run
expect_status -eq
[ -s "$state/calls" ] && fail "apt-get or sudo called: $(cat "$state/calls")"
grep -q "missing" "$state/out" && fail "reports missing packages: $(cat "$state/out")"

# 2. Some missing, as root (dpkg-query exits 1 for them, which once hid them): apt-get update, then
#    an install of exactly those, no sudo; the user is told which; `run`, `test` and `setup` alike.
for command in run test setup; do
  scenario "some_missing_$command" 0 yes libceres-dev python3-matplotlib
  run_setup "$command"
  expect_status -eq
  sed -n 1p "$state/calls" | grep -qE '^apt-get( -o [^ ]+)* update' || fail "first call is not apt-get update: $(cat "$state/calls")"
  [ "$(installed_by_apt)" = "libceres-dev python3-matplotlib " ] || fail "apt-get install asked for '$(installed_by_apt)'"
  [ "$(grep -c . "$state/calls")" -eq 2 ] || fail "expected 2 apt-get calls: $(cat "$state/calls")"
  grep -q '^sudo' "$state/calls" && fail "used sudo as root"
  expect_output "missing 2 of"
  expect_output "libceres-dev python3-matplotlib"
  expect_output "installed 2 Debian packages"
done

# 3. apt-get install fails: non-zero exit, apt's own error shown, and a message naming the step
#    and the packages.
scenario install_fails 0 yes libceres-dev
touch "$state/fail_install"
run_setup run
expect_status -ne
expect_output "E: Unable to locate package libceres-dev"
expect_output "'apt-get install' of libceres-dev failed"

# 4. apt-get update fails: non-zero exit, no install attempted, the step named.
scenario update_fails 0 yes libceres-dev
touch "$state/fail_update"
run_setup test
expect_status -ne
grep -q install "$state/calls" && fail "apt-get install called after a failed update"
expect_output "'apt-get update' failed"
expect_output "nothing was installed"

# 5. Not root and no sudo: non-zero exit before any apt-get, the command to run as root named.
scenario no_sudo 1000 no libeigen3-dev libgtest-dev
run_setup run
expect_status -ne
[ -s "$state/calls" ] && fail "apt-get called without root: $(cat "$state/calls")"
expect_output "not root and sudo not found"
expect_output "apt-get install libeigen3-dev libgtest-dev"

# 6. Not root with sudo: both apt-get steps go through sudo.
scenario with_sudo 1000 yes libeigen3-dev
run_setup run
expect_status -eq
grep -qE '^sudo apt-get .*update' "$state/calls" || fail "apt-get update not through sudo: $(cat "$state/calls")"
grep -qE '^sudo .*apt-get .*install .*libeigen3-dev' "$state/calls" || fail "apt-get install not through sudo: $(cat "$state/calls")"
[ "$(installed_by_apt)" = "libeigen3-dev " ] || fail "apt-get install asked for '$(installed_by_apt)'"
expect_output "through sudo"

# 7. apt-get says it installed but dpkg still lacks the package: an error, not a build that fails
#    later with a CMake message.
scenario install_ineffective 0 yes libspectra-dev
touch "$state/install_does_nothing"
run_setup run
expect_status -ne
expect_output "still not installed: libspectra-dev"

# 8. The MUMPS backend's packages (MUMPS, OpenMPI's headers and runtime) are in the list: missing,
#    they are installed like the others.
scenario mumps_missing 0 yes libmumps-dev libopenmpi-dev openmpi-bin
run_setup setup
expect_status -eq
[ "$(installed_by_apt)" = "libmumps-dev libopenmpi-dev openmpi-bin " ] || fail "apt-get install asked for '$(installed_by_apt)'"
expect_output "libmumps-dev libopenmpi-dev openmpi-bin"

# 9. The BLAS the factorisations run on (OpenBLAS, threaded build) is in the list: missing, it is
#    installed like the others.
scenario openblas_missing 0 yes libopenblas0-pthread
run_setup setup
expect_status -eq
[ "$(installed_by_apt)" = "libopenblas0-pthread " ] || fail "apt-get install asked for '$(installed_by_apt)'"
expect_output "installing: libopenblas0-pthread"

if [ "$failures" -ne 0 ]; then echo "$failures first-run checks failed"; exit 1; fi
echo "first-run set-up: all scenarios OK"
