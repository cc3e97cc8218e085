# Sourced first by every tests/apps/*.sh, which CTest runs as `bash SCRIPT SSMKIT_BINARY WORK_DIR`
# (tests/CMakeLists.txt): strict mode, the tool as $cli, $work made empty, the repository as $root
# and a python3 as $python (Debian's when there, as CTest's environment may hold another first).
set -euo pipefail
cli=$1
work=$2
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
rm -rf "$work" && mkdir -p "$work"
python=/usr/bin/python3
[ -x "$python" ] || python=python3
