#!/usr/bin/env bash
# `ikeer submit` on a real Slurm cluster: a one-node cluster on localhost (munged, slurmctld,
# slurmd; every file in a temporary folder), a demo corpus, and
#   1. a 3-task submission whose merged output must hold exactly the samples of a single-process
#      `ikeer run`, byte for byte;
#   2. a submission into a fresh folder with one array task cancelled mid-run: the merge job still
#      runs (afterany) and reports the run incomplete; submitting again finishes the cancelled
#      task from its ledger (the others are skipped) and the merged output equals the reference.
# Every daemon (and any job process left) is stopped by process id on exit, success or not.
#
#   slurm_cluster_test.sh IKEER_BINARY SOURCE_DIR [PYTHON]
# Exit 0 = pass, 1 = fail, 77 = skipped (not root, or slurm-wlm/munge cannot be installed).
set -eEuo pipefail
trap 'echo "[slurm_cluster] FAIL: line $LINENO: \"$BASH_COMMAND\" exited $?" >&2' ERR

IKEER=${1:?usage: slurm_cluster_test.sh IKEER_BINARY SOURCE_DIR [PYTHON]}
SRC=${2:?usage: slurm_cluster_test.sh IKEER_BINARY SOURCE_DIR [PYTHON]}
PY=${3:-/usr/bin/python3}
export PATH="$PATH:/usr/sbin:/sbin"

log() { printf '[slurm_cluster %s] %s\n' "$(date +%T)" "$*"; }
fail() {
  printf '[slurm_cluster] FAIL: %s\n' "$*" >&2
  exit 1
}
skip() {
  printf '[slurm_cluster] SKIP: %s\n' "$*"
  exit 77
}

[[ $(id -u) -eq 0 ]] || skip "needs root (it starts munged, slurmctld and slurmd)"
"$SRC/tools/install-deps" --slurm ||
  skip "tools/install-deps --slurm could not install slurm-wlm and munge"
for tool in munged munge slurmctld slurmd sbatch squeue scancel scontrol sinfo; do
  command -v "$tool" >/dev/null || skip "$tool not found after tools/install-deps --slurm"
done

# ---- the cluster's folder; its processes and cleanup ------------------------------------------
T=$(mktemp -d /tmp/ikeer-slurm-test-XXXXXX)
chmod 755 "$T"  # munged requires execute permission for all on its socket's folders
# Data and runs live in a folder whose name needs quoting (space, single quote): the scripts
# `ikeer submit` writes must survive it, in #SBATCH lines and shell lines alike.
W="$T/work dir 'q'"
mkdir -p "$T/munge" "$T/slurm/state" "$T/slurm/spool" "$W"
chmod 755 "$T/munge"
# Marks every process of this cluster (daemons, and through sbatch's environment, job tasks), so
# cleanup finds them by this exact value; this shell itself does not carry it.
MARK="IKEER_SLURM_TEST=$T"
DAEMON_PIDS=()
JOB_IDS=()

marked_pids() {
  local env pid
  for env in /proc/[0-9]*/environ; do
    pid=${env#/proc/}
    pid=${pid%/environ}
    [[ $pid == "$$" || $pid == "$BASHPID" ]] && continue
    if { tr '\0' '\n' <"$env"; } 2>/dev/null | grep -qxF "$MARK"; then echo "$pid"; fi
  done
}

stop_pid() {  # TERM, then KILL after 10 s
  local pid=$1 i
  kill -TERM "$pid" 2>/dev/null || return 0
  for ((i = 0; i < 100; i++)); do
    kill -0 "$pid" 2>/dev/null || return 0
    sleep 0.1
  done
  kill -KILL "$pid" 2>/dev/null || true
}

print_logs() {
  local f
  for f in "$T/munge/munged.out" "$T/slurm/slurmctld.out" "$T/slurm/slurmctld.log" \
    "$T/slurm/slurmd.out" "$T/slurm/slurmd.log"; do
    if [[ -s $f ]]; then
      echo "==== $f (last 60 lines)"
      tail -n 60 "$f"
    fi
  done
  while IFS= read -r -d '' f; do
    echo "==== $f"
    cat "$f"
  done < <(find "$W" -path '*/logs/slurm-*.out' -print0 2>/dev/null)
}

cleanup() {
  local rc=$? id pid left
  trap - EXIT ERR
  set +e
  for id in "${JOB_IDS[@]}"; do scancel "$id" 2>/dev/null; done
  if [[ $rc -ne 0 && $rc -ne 77 ]]; then print_logs; fi
  # slurmd first (it stops the job steps it knows), then the controller, then munge.
  for ((i = ${#DAEMON_PIDS[@]} - 1; i >= 0; i--)); do stop_pid "${DAEMON_PIDS[$i]}"; done
  for pid in "${DAEMON_PIDS[@]}"; do wait "$pid" 2>/dev/null; done
  # slurmstepd and task processes outlive slurmd by design: stop whatever still carries the mark.
  for pid in $(marked_pids); do stop_pid "$pid"; done
  left=$(marked_pids)
  if [[ -n $left ]]; then
    echo "[slurm_cluster] processes still running after cleanup: $left" >&2
    ps -o pid,args -p "${left//$'\n'/,}" >&2
    [[ $rc -eq 0 ]] && rc=1
  fi
  if [[ -z ${IKEER_KEEP_TEST_FILES:-} ]]; then rm -rf "$T"; else echo "kept $T"; fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

wait_for() {  # wait_for SECONDS DESCRIPTION COMMAND...: polls COMMAND every 0.2 s
  local seconds=$1 what=$2 i
  shift 2
  for ((i = 0; i < seconds * 5; i++)); do
    if "$@" >/dev/null 2>&1; then return 0; fi
    sleep 0.2
  done
  fail "timed out after ${seconds}s waiting for $what"
}

free_port() {
  "$PY" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# ---- munge, slurmctld, slurmd -----------------------------------------------------------------
if command -v mungekey >/dev/null; then
  mungekey --create --keyfile="$T/munge/munge.key" --bits=1024
else
  dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
fi
chmod 600 "$T/munge/munge.key"
SOCK="$T/munge/munge.socket"
env "$MARK" munged --foreground --key-file="$T/munge/munge.key" --socket="$SOCK" \
  --pid-file="$T/munge/munged.pid" --log-file="$T/munge/munged.log" \
  --seed-file="$T/munge/munged.seed" >"$T/munge/munged.out" 2>&1 &
DAEMON_PIDS+=($!)
wait_for 20 "munged" bash -c "munge -S '$SOCK' -n | unmunge -S '$SOCK'"

CTLD_PORT=$(free_port)
SLURMD_PORT=$(free_port)
while [[ $SLURMD_PORT == "$CTLD_PORT" ]]; do SLURMD_PORT=$(free_port); done
S="$T/slurm"
cat >"$S/slurm.conf" <<EOF
# One-node test cluster on the loopback interface (written by slurm_cluster_test.sh).
ClusterName=ikeertest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/slurmctld.log
SlurmdLogFile=$S/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmdParameters=config_overrides
KillWait=5
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=1024 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$S/slurm.conf"
env "$MARK" slurmctld -D -f "$SLURM_CONF" >"$S/slurmctld.out" 2>&1 &
DAEMON_PIDS+=($!)
wait_for 30 "slurmctld" scontrol ping
env "$MARK" slurmd -D -f "$SLURM_CONF" -N localhost >"$S/slurmd.out" 2>&1 &
DAEMON_PIDS+=($!)
node_idle() { [[ $(sinfo -h -n localhost -o %T) == idle ]]; }
wait_for 60 "slurmd to register (node idle)" node_idle
log "cluster up: slurmctld :$CTLD_PORT, slurmd :$SLURMD_PORT, conf $SLURM_CONF"

# ---- corpus, job, single-process reference --------------------------------------------------
# 60 s sequences: part 2 must catch a task mid-run; with 30 s ones the refinement (faster since
# the calibrated targets of #13) finished a 3-sequence task between two polls of its ledger.
"$IKEER" make-demo-corpus --out "$W/corpus" --sequences 9 --seconds 60 --seed 5 >/dev/null
JOB="$W/job.yaml"
{
  echo "name: slurm_test"
  echo "corpus:"
  echo "  format: beat2"
  echo "  path: \"$W/corpus\""
  echo "robot: \"$SRC/configs/robots/unitree_g1_29dof/robot.yaml\""
  echo "stages:"
  # The demo job's stages (they include the refinement, so each task runs long enough to be
  # cancelled while it works).
  awk '/^stages:/ {f = 1; next} /^[^ #]/ {f = 0} f' "$SRC/configs/demo.yaml"
  echo "output:"
  echo "  dir: \"$W/reference\""
  # One sample per shard: a kept sequence is committed as soon as it is done, so a cancelled
  # task leaves finished work in its ledger to resume from.
  echo "  shard_max_samples: 1"
  echo "run:"
  echo "  progress: log"
} >"$JOB"
grep -q "stage: ikeer_refine" "$JOB" || fail "could not copy the stages of configs/demo.yaml"

log "reference: ikeer run (single process)"
rc=0
"$IKEER" run "$JOB" --threads 2 >"$W/reference.txt" 2>&1 || rc=$?
[[ $rc -eq 0 || $rc -eq 3 ]] || { cat "$W/reference.txt"; fail "reference run exited $rc"; }

cat >"$T/compare.py" <<'EOF'
# compare.py REF OUT: the same samples (per key, every member byte-identical) and the same
# manifest/rejected ids; shards are grouped differently per task, so compare sample by sample.
import glob, json, os, sys, tarfile

def samples(out):
    result = {}
    for path in sorted(glob.glob(os.path.join(out, "shards", "*.tar"))):
        seen = set()
        with tarfile.open(path) as tar:
            for m in tar.getmembers():
                key, _, ext = m.name.partition(".")
                if key in result and key not in seen:
                    sys.exit(f"{out}: sample {key} is in more than one shard")
                seen.add(key)
                result.setdefault(key, {})[ext] = tar.extractfile(m).read()
    return result

def ids(path):
    with open(path) as f:
        return sorted(json.loads(line)["id"] for line in f if line.strip())

ref, out = sys.argv[1], sys.argv[2]
a, b = samples(ref), samples(out)
problems = [f"only in reference: {k}" for k in sorted(a.keys() - b.keys())]
problems += [f"only in cluster run: {k}" for k in sorted(b.keys() - a.keys())]
for k in sorted(a.keys() & b.keys()):
    if a[k].keys() != b[k].keys():
        problems.append(f"{k}: members {sorted(a[k])} vs {sorted(b[k])}")
    problems += [f"{k}.{e}: bytes differ" for e in sorted(a[k].keys() & b[k].keys())
                 if a[k][e] != b[k][e]]
for listing in ("manifest.jsonl", "rejected.jsonl"):
    if ids(os.path.join(ref, listing)) != ids(os.path.join(out, listing)):
        problems.append(f"{listing}: different sequence ids")
if not a:
    problems.append("the reference has no samples")
if problems:
    sys.exit("\n".join(problems))
members = sum(len(m) for m in a.values())
print(f"identical: {len(a)} samples, {members} members")
EOF

# ---- helpers for the cluster runs -------------------------------------------------------------
SUBMIT_OUT=""
ARRAY_ID=""
MERGE_ID=""
submit() {  # submit OUT: ikeer submit JOB --tasks 3 into OUT; sets ARRAY_ID and MERGE_ID
  SUBMIT_OUT=$(env "$MARK" "$IKEER" submit "$JOB" --tasks 3 --out "$1") ||
    fail "ikeer submit exited $?: $SUBMIT_OUT"
  echo "$SUBMIT_OUT"
  ARRAY_ID=$(sed -n 's/^array job \([0-9]*\):.*/\1/p' <<<"$SUBMIT_OUT")
  MERGE_ID=$(sed -n 's/^merge job \([0-9]*\):.*/\1/p' <<<"$SUBMIT_OUT")
  [[ -n $ARRAY_ID && -n $MERGE_ID ]] || fail "no job ids in: $SUBMIT_OUT"
  JOB_IDS+=("$ARRAY_ID" "$MERGE_ID")
  # Slurm shows the dependency until it is satisfied, then "(null)".
  local dep
  dep=$(scontrol show job "$MERGE_ID" | sed -n 's/.*Dependency=\([^ ]*\).*/\1/p')
  [[ $dep == "afterany:${ARRAY_ID}"* || $dep == "(null)" ]] ||
    fail "merge job $MERGE_ID has dependency '$dep', not afterany:$ARRAY_ID"
}
# merge_ran_last: the merge job started no earlier than the last array task ended.
merge_ran_last() {
  local start last end
  start=$(scontrol show job "$MERGE_ID" | sed -n 's/.*StartTime=\([^ ]*\).*/\1/p')
  last=""
  for end in $(scontrol show job "$ARRAY_ID" | sed -n 's/.*EndTime=\([^ ]*\).*/\1/p'); do
    [[ $end > $last ]] && last=$end
  done
  [[ -n $start && -n $last && ! $start < $last ]] ||
    fail "merge job $MERGE_ID started $start, before the array's last task ended ($last)"
}
jobs_gone() { [[ -z $(squeue -h -j "$ARRAY_ID,$MERGE_ID" 2>/dev/null) ]]; }
job_state() { scontrol show job "$1" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1; }
task_line() {  # task_line OUT K: "kept a, dropped b, failed c, pending d" of task K
  "$IKEER" status "$1" | sed -n "s/^  task-00$2: //p"
}
field() { sed -n "s/.*$1 \([0-9]*\).*/\1/p" <<<"$2"; }

# ---- 1. three tasks, merged, identical to the reference ---------------------------------------
OUT1="$W/cluster run 1"
log "submission 1 into $OUT1"
submit "$OUT1"
wait_for 300 "jobs $ARRAY_ID and $MERGE_ID to leave the queue" jobs_gone
[[ $(job_state "$MERGE_ID") == COMPLETED ]] || fail "merge job ended $(job_state "$MERGE_ID")"
merge_ran_last
MERGE_LOG="$OUT1/logs/slurm-merge-$MERGE_ID.out"
grep -q "^merged 3 task(s)" "$MERGE_LOG" || fail "merge job log $MERGE_LOG: no 'merged 3 task(s)'"
for k in 0 1 2; do
  [[ -s "$OUT1/logs/slurm-${ARRAY_ID}_$k.out" ]] || fail "no log for array task $k"
done
"$PY" -c 'import json, sys; sys.exit(0 if json.load(open(sys.argv[1]))["complete"] else 1)' \
  "$OUT1/stats.json" || fail "stats.json of run 1 does not say complete"
"$PY" "$T/compare.py" "$W/reference" "$OUT1" || fail "run 1 differs from the reference"

# The task with the most kept sequences (refinement is what takes time) is the one to cancel
# in part 2: the longest to run.
BIG=0
BIG_N=-1
for k in 0 1 2; do
  n=$(field kept "$(task_line "$OUT1" "$k")")
  if ((n > BIG_N)); then BIG=$k BIG_N=$n; fi
done
((BIG_N >= 2)) || fail "no task keeps two sequences to cancel between"

# ---- 2. one task cancelled mid-run, reported incomplete, resumed -----------------------------
OUT2="$W/cluster run 2"
log "submission 2 into $OUT2; cancelling task $BIG ($BIG_N kept sequences) mid-run"
submit "$OUT2"
TASK="${ARRAY_ID}_$BIG"
task_running() { [[ $(squeue -h -j "$TASK" -o %T 2>/dev/null) == RUNNING ]]; }
wait_for 120 "array task $TASK to run" task_running
# Once the task has registered its sequences in its ledger, cancel it as soon as it has finished
# one of them (or after 3 s), while others are still pending.
cancelled=""
for ((i = 0; i < 300; i++)); do
  line=$(task_line "$OUT2" "$BIG" 2>/dev/null || true)
  pending=$(field pending "$line")
  if [[ -n $pending ]]; then
    [[ $pending -gt 0 ]] || fail "task $BIG finished before it could be cancelled"
    done_now=$(($(field kept "$line") + $(field dropped "$line") + $(field failed "$line")))
    if ((done_now >= 1 || i >= 15)); then
      scancel "$TASK"
      cancelled="$line"
      break
    fi
  fi
  sleep 0.2
done
[[ -n $cancelled ]] || fail "task $BIG never showed its ledger"
log "cancelled $TASK at: $cancelled"
wait_for 300 "jobs $ARRAY_ID and $MERGE_ID to leave the queue" jobs_gone
[[ $(job_state "$TASK") == CANCELLED ]] || fail "task $TASK ended $(job_state "$TASK")"
# The merge ran anyway (afterany) and said the run is incomplete; so do merge, status and stats.
MERGE_LOG="$OUT2/logs/slurm-merge-$MERGE_ID.out"
grep -q "INCOMPLETE: task(s) $BIG " "$MERGE_LOG" ||
  fail "merge job log $MERGE_LOG does not report task $BIG incomplete"
[[ $(job_state "$MERGE_ID") == FAILED ]] || fail "incomplete merge job ended $(job_state "$MERGE_ID")"
merge_ran_last
rc=0
"$IKEER" merge "$OUT2" >"$T/merge2.txt" 2>&1 || rc=$?
if [[ $rc -ne 1 ]] || ! grep -q INCOMPLETE "$T/merge2.txt"; then
  fail "ikeer merge of the cancelled run exited $rc: $(cat "$T/merge2.txt")"
fi
"$IKEER" status "$OUT2" | grep -q "sequence(s) left: run again to resume" ||
  fail "ikeer status does not show sequences left"
"$PY" -c 'import json, sys; sys.exit(1 if json.load(open(sys.argv[1]))["complete"] else 0)' \
  "$OUT2/stats.json" || fail "stats.json of the cancelled run says complete"

log "resubmitting into $OUT2"
submit "$OUT2"
wait_for 300 "jobs $ARRAY_ID and $MERGE_ID to leave the queue" jobs_gone
[[ $(job_state "$MERGE_ID") == COMPLETED ]] || fail "merge job ended $(job_state "$MERGE_ID")"
merge_ran_last
MERGE_LOG="$OUT2/logs/slurm-merge-$MERGE_ID.out"
if ! grep -q "^merged 3 task(s)" "$MERGE_LOG" || grep -q INCOMPLETE "$MERGE_LOG"; then
  fail "merge after resubmission: $(cat "$MERGE_LOG")"
fi
# Finished tasks did nothing again; the cancelled one continued where its ledger stood.
for k in 0 1 2; do
  task_log="$OUT2/logs/slurm-${ARRAY_ID}_$k.out"
  if [[ $k -eq $BIG ]]; then
    before=$(field kept "$cancelled")
    before=$((before + $(field dropped "$cancelled") + $(field failed "$cancelled")))
    grep -Eq "\(([0-9]+) done before, [1-9][0-9]* now" "$task_log" ||
      fail "resumed task $k processed nothing: $(cat "$task_log")"
    done_before=$(sed -n 's/.*(\([0-9]*\) done before.*/\1/p' "$task_log")
    ((done_before >= before)) || fail "task $k redid work its ledger had ($done_before < $before)"
  else
    grep -q " done before, 0 now" "$task_log" || fail "finished task $k ran again: $(cat "$task_log")"
  fi
done
"$PY" "$T/compare.py" "$W/reference" "$OUT2" || fail "resumed run differs from the reference"
log "PASS"
