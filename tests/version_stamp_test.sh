#!/usr/bin/env bash
# The git version stamped into the binary and its output files is that of the source tree the
# binary was built from (refreshed at every build, cmake/edmd_git_version.cmake): after a commit
# or an edit, `cmake --build` alone must not leave the previous version in the files. A binary
# older than the tree fails here (rebuild). Exit 77 (skipped) outside a git work tree.
# Usage: version_stamp_test.sh EDMD_BINARY SOURCE_DIR
set -euo pipefail
EDMD=${1:?usage: $0 EDMD_BINARY SOURCE_DIR}
SRC=${2:?usage: $0 EDMD_BINARY SOURCE_DIR}
command -v git > /dev/null && git -C "$SRC" rev-parse --is-inside-work-tree > /dev/null 2>&1 || {
  echo "skip: $SRC is not a git work tree"
  exit 77
}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
want=$(git -C "$SRC" describe --always --dirty --tags)
got=$("$EDMD" --version)
[ "$got" = "$want" ] || fail "edmd --version says '$got', the source tree is '$want' (rebuild)"
(cd "$W" && "$EDMD" run --nu 0.3 --e 0.9 --box 6,6,6 --collisions-per-particle 2 --out v.h5 --quiet --no-checkpoint)
attr=$(h5dump -a /parameters/git_version "$W/v.h5" | sed -n 's/.*(0): "\(.*\)".*/\1/p')
[ "$attr" = "$want" ] || fail "/parameters@git_version is '$attr', the source tree is '$want'"
echo "ok: binary and output file stamped $want"
