#!/usr/bin/env bash
# Data-parallel training without torchrun: starts N local processes of a command (normally
# `build/skelmo train ...`) with the c10d variables skelmo/train/distributed.h reads (RANK,
# WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE, MASTER_ADDR, MASTER_PORT), waits for all, and stops
# the others when one fails. Debian's torchrun (PyTorch 1.13) dies in its own agent here.
#   scripts/train_distributed.sh N [--port P] [--nodes M --node-rank K --master ADDR] -- COMMAND...
# One machine: scripts/train_distributed.sh 2 -- build/skelmo train -c configs/small.yaml ...
# M machines: run the same line on each with --nodes M --node-rank 0..M-1 and --master the address
# of node 0 (its port P, default 29500, must be reachable from the others; Gloo also opens
# ephemeral ports between all nodes: GLOO_SOCKET_IFNAME picks the interface). Rank 0 prints to the
# terminal; the others log to /tmp/skelmo-ranks.*/rank-<r>.log (named at the start). Ctrl-C reaches every process (each
# saves a checkpoint and exits 130, as a single `skelmo train` does).
set -uo pipefail

die() { echo "scripts/train_distributed.sh: $*" >&2; exit 2; }
number() { [[ $2 =~ ^[0-9]+$ ]] || die "$1: '$2' is not a whole number"; }

[[ $# -ge 1 ]] || die "usage: scripts/train_distributed.sh N [--port P] [--nodes M --node-rank K --master ADDR] -- COMMAND..."
procs=$1; shift
number N "$procs"
((procs >= 1 && procs <= 256)) || die "N: $procs must be in [1, 256]"
port=${MASTER_PORT:-29500} nodes=1 node_rank=0 master=${MASTER_ADDR:-127.0.0.1}
while [[ $# -gt 0 && $1 != -- ]]; do
  [[ $# -ge 2 ]] || die "$1: needs a value"
  case $1 in
    --port) number --port "$2"; port=$2 ;;
    --nodes) number --nodes "$2"; nodes=$2 ;;
    --node-rank) number --node-rank "$2"; node_rank=$2 ;;
    --master) master=$2 ;;
    *) die "unknown option '$1' (known: --port, --nodes, --node-rank, --master; then -- COMMAND)" ;;
  esac
  shift 2
done
[[ $# -ge 2 && $1 == -- ]] || die "no command after '--'"
shift
((port >= 1 && port <= 65535)) || die "--port: $port must be in [1, 65535]"
((nodes >= 1)) || die "--nodes: must be at least 1"
((node_rank < nodes)) || die "--node-rank: $node_rank must be below --nodes $nodes"

# The other ranks' logs: a fresh folder (not the run directory, which must start empty).
logs=$(mktemp -d "${TMPDIR:-/tmp}/skelmo-ranks.XXXXXX") || die "cannot create a folder for the logs"

declare -A running=()  # pid -> rank
stop_all() { for p in "${!running[@]}"; do kill -"$1" "$p" 2>/dev/null; done; }
# Ctrl-C reaches every process of the terminal's group by itself (a second SIGINT would make the
# trainer exit without its checkpoint), so the script only waits on; SIGTERM sent to the script
# alone (a scheduler) is passed on.
trap ':' INT
trap 'stop_all TERM' TERM
world=$((nodes * procs))
for ((local = procs - 1; local >= 0; --local)); do
  rank=$((node_rank * procs + local))
  env_line=(env RANK=$rank WORLD_SIZE=$world LOCAL_RANK=$local LOCAL_WORLD_SIZE=$procs
            MASTER_ADDR=$master MASTER_PORT=$port)
  if ((rank == 0)); then
    "${env_line[@]}" "$@" &
  else
    "${env_line[@]}" "$@" >"$logs/rank-$rank.log" 2>&1 &
  fi
  running[$!]=$rank
done
((world > 1 && procs > 1)) && echo "[distributed] $world processes ($procs here); ranks other than 0 log to $logs/rank-<r>.log" >&2

# The first process to fail stops the others; the exit code is the first non-zero one.
code=0
while ((${#running[@]} > 0)); do
  done_pid=""
  wait -n -p done_pid "${!running[@]}"
  status=$?
  [[ -z $done_pid ]] && continue  # a trapped signal interrupted the wait
  rank=${running[$done_pid]}
  unset "running[$done_pid]"
  if ((status != 0 && code == 0)); then
    code=$status
    echo "[distributed] rank $rank exited with $status; stopping the others" >&2
    stop_all TERM
  fi
done
exit $code
