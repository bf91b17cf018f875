#!/usr/bin/env bash
# Checkpoint/restart of `edmd run` through the real binary and real signals:
#   1. SIGKILL at several random moments (seeded, printed), resume each time with the same
#      command: the final file equals an uninterrupted run bit for bit (results, observables,
#      final configuration, event counts), the checkpoint is gone, no temporary is left.
#   2. SIGTERM: exit 143 with a message naming the checkpoint, no output; resume = reference.
#   3. A corrupt or foreign checkpoint: one-line error, exit 1, no output, checkpoint kept.
#   4. A checkpoint of other parameters: a warning, and the run equals a fresh run.
#   5. A checkpoint that cannot be written (file size limit, as on a full disk): a clear error,
#      non-zero exit, no output, the previous checkpoint intact.
#   6. Determinism: the same command run twice concurrently (2 jobs on 2 cores) gives the same
#      file as the run alone.
# Usage: checkpoint_restart_test.sh EDMD_BINARY
set -euo pipefail
EDMD=${1:?usage: $0 EDMD_BINARY}
W=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$W"' EXIT
cd "$W"
fail() { echo "FAIL: $*" >&2; exit 1; }
# What must agree bit for bit (wall times and the command line are allowed to differ).
same() {
  local g
  for g in /results /observables /particles /diagnostics/production /diagnostics/relaxation /diagnostics/stationarity; do
    h5diff -q "$1" "$2" "$g" "$g" >/dev/null 2>&1 || { h5diff -r "$1" "$2" "$g" "$g" | head -20 >&2; return 1; }
  done
}
ARGS=(--nu 0.50 --e 0.85 --box 10,10,12 --relax 5 --collisions-per-particle 2000
      --observe tcoll,cn,rdf,corr,profile --quiet)

start=$(date +%s%N)
"$EDMD" run "${ARGS[@]}" --out ref.h5 --no-checkpoint
ref_ms=$(( ($(date +%s%N) - start) / 1000000 ))
echo "reference run: ${ref_ms} ms"

# 1. SIGKILL at random moments: each attempt waits until its process has written a checkpoint
#    (so that it got past the preparation, whose length depends on the machine's load), then
#    kills it after a further seeded random delay of 0-20% of the reference run.
RANDOM=20261215
kills=0
for k in 1 2 3 4 5; do
  touch marker
  "$EDMD" run "${ARGS[@]}" --out a.h5 --checkpoint-wall 0.05 2>>a.log &
  pid=$!
  for _ in $(seq 1200); do
    { [ a.h5.checkpoint -nt marker ] || ! kill -0 "$pid" 2>/dev/null; } && break
    sleep 0.05
  done
  delay=$(awk -v r=$((RANDOM % 1000)) -v t="$ref_ms" 'BEGIN { printf "%.3f", 0.2 * r / 1000 * t / 1000 }')
  sleep "$delay"
  if kill -9 "$pid" 2>/dev/null; then kills=$((kills + 1)); fi
  wait "$pid" 2>/dev/null || true
  if [ -f a.h5 ]; then echo "run $k finished before its kill"; break; fi
  echo "kill $k, ${delay} s after its first checkpoint"
done
[ -f a.h5 ] || "$EDMD" run "${ARGS[@]}" --out a.h5 --checkpoint-wall 0.05 2>>a.log
resumes=$(grep -c "resuming from checkpoint" a.log || true)
[ "$kills" -ge 3 ] && [ "$resumes" -ge 2 ] || fail "too few kills ($kills) or resumes ($resumes) to test restart"
same ref.h5 a.h5 || fail "resumed run differs from the uninterrupted one"
[ ! -e a.h5.checkpoint ] || fail "checkpoint left behind after completion"
ls a.h5.tmp.* a.h5.checkpoint.tmp >/dev/null 2>&1 && fail "temporary files left behind: $(ls)"
echo "1. $kills kills, $resumes resumes: bit-identical"

# 2. SIGTERM once a checkpoint exists (the production has started).
rm -f b.log
"$EDMD" run "${ARGS[@]}" --out b.h5 --checkpoint-wall 0.05 --quiet 2>b.log &
pid=$!
for _ in $(seq 200); do [ -f b.h5.checkpoint ] && break; sleep 0.05; done
kill -TERM "$pid"
rc=0; wait "$pid" || rc=$?
[ "$rc" = 143 ] || fail "SIGTERM: exit $rc, expected 143"
[ ! -e b.h5 ] || fail "SIGTERM left an output file"
grep -q "checkpoint in b.h5.checkpoint" b.log || fail "SIGTERM message does not name the checkpoint: $(cat b.log)"
[ "$(wc -l < b.log)" = 1 ] || fail "SIGTERM: expected one line, got: $(cat b.log)"
"$EDMD" run "${ARGS[@]}" --out b.h5 --checkpoint-wall 0.05
same ref.h5 b.h5 || fail "run resumed after SIGTERM differs"
echo "2. SIGTERM: exit 143, one line, resumed bit-identical"

# 3. Corrupt and foreign checkpoints.
"$EDMD" run "${ARGS[@]}" --out c.h5 --checkpoint-wall 0.05 &
pid=$!
for _ in $(seq 200); do [ -f c.h5.checkpoint ] && break; sleep 0.05; done
kill -9 "$pid"; wait "$pid" 2>/dev/null || true
[ -f c.h5.checkpoint ] || fail "no checkpoint to corrupt"
cp c.h5.checkpoint good.ckpt
size=$(stat -c %s c.h5.checkpoint)
printf '\xff' | dd of=c.h5.checkpoint bs=1 seek=$((size / 2)) conv=notrunc status=none
rc=0; "$EDMD" run "${ARGS[@]}" --out c.h5 2>c.err || rc=$?
[ "$rc" = 1 ] || fail "corrupt checkpoint: exit $rc"
grep -q "corrupt checkpoint" c.err || fail "corrupt checkpoint: message $(cat c.err)"
[ "$(wc -l < c.err)" = 1 ] && [ ! -e c.h5 ] || fail "corrupt checkpoint: output or extra lines"
cp ref.h5 c.h5.checkpoint
rc=0; "$EDMD" run "${ARGS[@]}" --out c.h5 2>c.err || rc=$?
[ "$rc" = 1 ] && grep -q "not an edmd checkpoint" c.err && [ ! -e c.h5 ] || fail "foreign checkpoint: exit $rc, $(cat c.err)"
echo "3. corrupt and foreign checkpoints refused: $(cat c.err)"

# 4. A checkpoint of other parameters is ignored with a warning.
cp good.ckpt d.h5.checkpoint
"$EDMD" run "${ARGS[@]}" --seed 2 --out d.h5 --no-checkpoint
"$EDMD" run "${ARGS[@]}" --seed 2 --out d2.h5 --checkpoint d.h5.checkpoint 2>d.err
grep -q "ignoring checkpoint d.h5.checkpoint: written for other parameters" d.err || fail "no warning: $(cat d.err)"
same d.h5 d2.h5 || fail "run with a foreign-parameter checkpoint differs from a fresh run"
echo "4. checkpoint of other parameters: $(cat d.err)"

# 5. The next checkpoint cannot be written (RLIMIT_FSIZE below its size, as on a full disk).
cp good.ckpt e.h5.checkpoint
limit_kb=$(( $(stat -c %s good.ckpt) / 1024 / 2 ))
rc=0
( trap '' XFSZ; ulimit -f "$limit_kb"; exec "$EDMD" run "${ARGS[@]}" --out e.h5 --checkpoint-wall 0.01 ) 2>e.err || rc=$?
[ "$rc" != 0 ] || fail "write failure: exit 0"
grep -q "cannot write checkpoint" e.err || fail "write failure: message $(cat e.err)"
cmp -s good.ckpt e.h5.checkpoint || fail "write failure damaged the previous checkpoint"
[ ! -e e.h5 ] && [ ! -e e.h5.checkpoint.tmp ] || fail "write failure left output or temporary files"
echo "5. unwritable checkpoint: exit $rc, previous checkpoint intact: $(tail -1 e.err)"

# 6. Determinism across 1 and 2 concurrent jobs.
"$EDMD" run "${ARGS[@]}" --out f1.h5 --no-checkpoint &
"$EDMD" run "${ARGS[@]}" --out f2.h5 --no-checkpoint &
wait
same ref.h5 f1.h5 && same ref.h5 f2.h5 || fail "concurrent runs differ from the run alone"
echo "6. two concurrent runs equal the run alone"
echo "checkpoint/restart: all checks passed"
