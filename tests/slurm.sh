#!/usr/bin/env bash
# The Slurm recipe of docs/farm.md on a real one-node Slurm cluster.
#
# As root on Debian it installs slurm-wlm and munge if needed, starts munged,
# slurmctld and slurmd directly (no systemd) with their own socket, ports and
# state in a temporary folder, submits the recipe exactly as docs/farm.md
# writes it, and checks: frames byte-identical to a single render and
# `verify` exit 0, every task filling its shading cache from the bake job's
# file; a cancelled run keeps only complete frames, writes
# manifests and is recorded by Slurm with exit 143; resubmitting the shards
# that own missing frames completes the sequence byte-identically; a stepped
# array and a resubmitted subset render exactly their shards. It stops every
# daemon it started, by PID. Elsewhere it says why it skips and exits 0.
#
# FLYBY_BIN: the flyby binary (default target/release/flyby, else target/debug/flyby).
set -euo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)

skip() { echo "tests/slurm.sh: skipped: $*"; exit 0; }
fail() { echo "tests/slurm.sh: FAILED: $*" >&2; exit 1; }
[ "$(id -u)" = 0 ] || skip "needs root (it starts slurmctld, slurmd and munged)"
[ -f /etc/debian_version ] || skip "needs Debian (it installs slurm-wlm and munge with apt-get)"
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "tests/slurm.sh: installing slurm-wlm and munge"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null 2>&1 ||
    { apt-get update -qq >/dev/null 2>&1 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null 2>&1; } ||
    skip "apt-get could not install slurm-wlm and munge"
fi
BIN=${FLYBY_BIN:-}
if [ -z "$BIN" ]; then
  for b in "$REPO/target/release/flyby" "$REPO/target/debug/flyby"; do [ -x "$b" ] && BIN=$b && break; done
fi
[ -n "$BIN" ] && [ -x "$BIN" ] || fail "no flyby binary: build it (cargo build) or set FLYBY_BIN"

T=$(mktemp -d /tmp/flyby-slurm.XXXXXX)
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
  done
  rm -rf "$T"
}
trap cleanup EXIT
# Stopped (CI's script ending, Ctrl-C): the daemons stop with it.
trap 'exit 143' TERM
trap 'exit 130' INT

# --- the cluster ---------------------------------------------------------
H=$(hostname -s)
mkdir -p "$T/munge" "$T/state" "$T/spool" "$T/bin"
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 700 "$T/munge"; chmod 400 "$T/munge/munge.key"
munged --force --key-file="$T/munge/munge.key" --socket="$T/munge/socket" \
  --pid-file="$T/munge/munged.pid" --log-file="$T/munge/munged.log" --seed-file="$T/munge/seed" 2>/dev/null
PIDS+=("$(cat "$T/munge/munged.pid")")
# Ports off Slurm's defaults, so that a real cluster on this host is left alone.
PORT=$((20000 + RANDOM % 20000))
cat >"$T/slurm.conf" <<CONF
ClusterName=flybytest
SlurmctldHost=$H
SlurmUser=root
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
AuthType=auth/munge
AuthInfo=socket=$T/munge/socket
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
SelectType=select/cons_tres
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MailProg=/bin/true
ReturnToService=2
MinJobAge=3600
# FIFO scheduling on every event, without the batch delay: the backfill
# scheduler's intervals made the 16-task array wait 50 s instead of 20 s.
SchedulerType=sched/builtin
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
NodeName=$H CPUs=2 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$T/slurm.conf
slurmctld -i
for _ in $(seq 50); do [ -s "$T/slurmctld.pid" ] && break; sleep 0.1; done
PIDS+=("$(cat "$T/slurmctld.pid")")
slurmd -N "$H"
for _ in $(seq 50); do [ -s "$T/slurmd.pid" ] && break; sleep 0.1; done
PIDS+=("$(cat "$T/slurmd.pid")")
for _ in $(seq 100); do
  [ "$(sinfo -h -o %t 2>/dev/null)" = idle ] && break
  sleep 0.2
done
[ "$(sinfo -h -o %t)" = idle ] || fail "the Slurm node did not come up: $(tail -5 "$T/slurmctld.log")"
echo "tests/slurm.sh: one-node Slurm cluster up ($(slurmctld -V))"

# --- the recipe, copied from docs/farm.md ------------------------------------
awk '/<!-- slurm-recipe/ {on = 1; next} on && /^```sh/ {inside = 1; next} inside && /^```/ {exit} inside' \
  "$REPO/docs/farm.md" >"$T/recipe.sh"
grep -q '^exec flyby render' "$T/recipe.sh" || fail "no Slurm recipe found in docs/farm.md"
awk '/<!-- slurm-submit/ {on = 1; next} on && /^```sh/ {inside = 1; next} inside && /^```/ {exit} inside' \
  "$REPO/docs/farm.md" >"$T/submit.sh"
grep -q 'flyby bake' "$T/submit.sh" || fail "no Slurm submission with a bake found in docs/farm.md"
ln -s "$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")" "$T/bin/flyby"
export PATH="$T/bin:$PATH"

# A work folder laid out like the repository: scenes/dragon.toml (here a
# small bunny scene) renders into out/dragon.
workdir() {
  local w=$T/$1 frames=$2 size=$3
  mkdir -p "$w/scenes/meshes"
  cp "$REPO/scenes/meshes/bunny.obj" "$w/scenes/meshes/"
  cat >"$w/scenes/dragon.toml" <<SCENE
[mesh]
path = "meshes/bunny.obj"
radius = 1.0

[camera]
fov_y_deg = 40
frames = $frames
distance = "constant"

[[camera.keyframe]]
position = [-3.0, 0.7, 2.5]

[[camera.keyframe]]
position = [3.0, 0.7, 2.5]

[render]
$size

[output]
directory = "../out/dragon"
pattern = "dragon_####"
SCENE
  echo "$w"
}

# Submit the recipe (array and CPUs as given) and wait for the whole array.
# Its shading cache is baked first, outside Slurm, where it is missing.
submit() {
  local w=$1 array=$2
  [ -f "$w/out/dragon/shading.cache" ] || "$BIN" bake "$w/scenes/dragon.toml" -q
  sbatch --parsable --array="$array" --cpus-per-task=1 --chdir="$w" \
    --output="$T/slurm-%A_%a.out" "$T/recipe.sh"
}
# The submission of docs/farm.md (a bake job, then the array after it), run
# in the work folder with the recipe as render.sh; one CPU per task, as the
# node has two. Prints the array's job id.
submit_as_documented() {
  local w=$1
  sed 's/--cpus-per-task=[0-9]*/--cpus-per-task=1/' "$T/recipe.sh" >"$w/render.sh"
  (cd "$w" && SBATCH_OUTPUT="$T/slurm-%A_%a.out" bash <(sed 's/--cpus-per-task=[0-9]*/--cpus-per-task=1/' "$T/submit.sh")) | tail -1
}
wait_job() {
  for _ in $(seq 6000); do
    [ -z "$(squeue -h -j "$1" 2>/dev/null)" ] && return 0
    squeue -h -j "$1" -o %r 2>/dev/null | grep -q DependencyNeverSatisfied &&
      fail "job $1 waits on a bake that failed: $(cat "$T"/slurm-*.out 2>/dev/null | tail -5)"
    sleep 0.1
  done
  fail "job $1 did not finish: $(squeue -j "$1")"
}
same_as_single() {
  local w=$1
  "$BIN" render "$w/scenes/dragon.toml" -q --output "$w/single"
  for f in "$w"/single/dragon_*.png; do
    cmp -s "$f" "$w/out/dragon/$(basename "$f")" || fail "$(basename "$f") differs from the single render"
  done
  [ "$(ls "$w/out/dragon" | grep -c '^dragon_.*\.png$')" = "$(ls "$w/single" | grep -c '^dragon_.*\.png$')" ] ||
    fail "frame counts differ: $(ls "$w/out/dragon")"
}
pngs() { ls "$1/out/dragon" | grep '^dragon_.*\.png$' | tr '\n' ' '; }

# 1. The recipe as written (a bake job, then 16 shards that use its cache),
# frames identical to one render without a cache file.
W=$(workdir plain 32 "width = 64
height = 36
samples = 4")
job=$(submit_as_documented "$W")
wait_job "$job"
[ -f "$W/out/dragon/shading.cache" ] || fail "the bake job wrote no out/dragon/shading.cache"
same_as_single "$W"
"$BIN" verify "$W/out/dragon" >/dev/null || fail "verify after the array: $("$BIN" verify "$W/out/dragon")"
used=$(grep -l "from out/dragon/shading.cache" "$T"/slurm-"$job"_*.out | wc -l)
[ "$used" = 16 ] || fail "$used of 16 tasks say they filled their cache from out/dragon/shading.cache"
echo "tests/slurm.sh: ok: a bake job, then a 16-task array that uses its cache, renders the single run's frames; verify exits 0"

# 2. scancel mid-way, then resubmit the shards that own missing frames.
W=$(workdir cancel 24 "width = 320
height = 180
samples = 16")
job=$(FLYBY_SHARD_COUNT=4 submit "$W" 0-3)
for _ in $(seq 1200); do
  [ "$(cat "$W"/out/dragon/.flyby-journal.shard-* 2>/dev/null | wc -l)" -ge 2 ] && break
  sleep 0.1
done
scancel "$job"
wait_job "$job"
codes=$(scontrol show job "$job" 2>/dev/null | grep -o 'ExitCode=[0-9:]*' | sort | uniq -c | tr '\n' ' ')
echo "$codes" | grep -q 'ExitCode=143:0' || fail "Slurm recorded no exit 143 for the cancelled tasks: $codes"
ls "$W"/out/dragon/manifest.shard-*-of-4.json >/dev/null 2>&1 || fail "no shard manifest after scancel"
report=$("$BIN" verify "$W/out/dragon" --json || true)
python3 - "$report" <<'PY' || fail "after scancel: $report"
import json, sys
r = json.loads(sys.argv[1])
assert not r["corrupt"] and not r["stale"], r   # every final-named frame decodes
assert r["missing"], "the cancel came too late to test anything"
PY
missing=$(python3 -c 'import json,sys; print(",".join(sorted({str(f % 4) for f in json.loads(sys.argv[1])["missing"]})))' "$report")
job=$(FLYBY_SHARD_COUNT=4 submit "$W" "$missing")
wait_job "$job"
same_as_single "$W"
"$BIN" verify "$W/out/dragon" >/dev/null || fail "verify after resubmitting shards $missing"
echo "tests/slurm.sh: ok: scancel -> exit 143 ($codes), complete frames and manifests; resubmitting shards $missing completes the sequence"

# 3. A stepped array, then the resubmitted rest.
W=$(workdir stepped 12 "width = 64
height = 36
samples = 4")
job=$(FLYBY_SHARD_COUNT=4 submit "$W" 0-3:2)
wait_job "$job"
want="dragon_0000.png dragon_0002.png dragon_0004.png dragon_0006.png dragon_0008.png dragon_0010.png "
[ "$(pngs "$W")" = "$want" ] || fail "--array=0-3:2 rendered $(pngs "$W")"
job=$(FLYBY_SHARD_COUNT=4 submit "$W" 1,3)
wait_job "$job"
same_as_single "$W"
"$BIN" verify "$W/out/dragon" >/dev/null || fail "verify after the stepped array and the subset"
echo "tests/slurm.sh: ok: --array=0-3:2 renders shards 0 and 2 of 4, --array=1,3 the rest"
echo "tests/slurm.sh: passed"
