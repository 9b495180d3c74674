#!/usr/bin/env bash
# The paper's tremor-suppression experiment (Tables 2 and 3) on synthetic traces:
# edgep4 synth operator -> edgep4 simulate, for the three tasks and the thresholds
# 0.1, 0.5, 1 and 2 mm. Every number comes from edgep4's own report; this script only
# writes the task files and lays the rows out.
#
#   examples/tremor-experiment.sh            # uses build/edgep4, seed 1
#   EDGEP4=/usr/local/bin/edgep4 SEED=7 examples/tremor-experiment.sh
#   UPDATE_HZ=150 examples/tremor-experiment.sh   # host reading the device at 150 Hz
set -euo pipefail
cd "$(dirname "$0")/.."

edgep4="${EDGEP4:-build/edgep4}"
seed="${SEED:-1}"
update_hz="${UPDATE_HZ:-}"
[ -x "$edgep4" ] || { echo "tremor-experiment: $edgep4 not found; build first (scripts/setup)" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# tasks_file THRESHOLD|none -> path of a tasks file binding TID 1 on port 0
tasks_file() {
  local file="$work/tasks-$1.json"
  local binding
  if [ "$1" = none ]; then
    binding='{"name": "commands", "tid": 1, "task": "forward"}'
  else
    binding='{"name": "commands", "tid": 1, "task": "tremor_suppression", "threshold_mm": '"$1"'}'
  fi
  printf '{"ports": {"operator": 0, "robot": 1}, "default_ingress_port": 0, "bindings": [%s]}\n' "$binding" >"$file"
  echo "$file"
}

# run TASK THRESHOLD -> the "commands" row of simulate's report:
# binding tid task frames sent dropped clones frame_B kbps reduction_% path_in_mm path_out_mm
run() {
  local capture="$work/$1.pcap"
  if [ ! -f "$capture" ]; then
    "$edgep4" synth operator --task "$1" --seed "$seed" ${update_hz:+--update-hz "$update_hz"} -o "$capture" 2>/dev/null
  fi
  "$edgep4" simulate --tasks "$(tasks_file "$2")" --in "$capture" --out "$work/out-$1-$2" | awk '$1 == "commands"'
}

frame_bytes=""
echo "Table 2: traffic reduction for different tasks (threshold 0.5 mm, seed $seed${update_hz:+, positions at $update_hz Hz})"
printf '%-8s %12s %12s %12s %14s\n' task transmitted discarded "rate_kbps" "reduction_%"
for task in spiral line hold; do
  read -r _ _ _ frames sent dropped _ fb kbps red _ _ <<<"$(run "$task" 0.5)"
  frame_bytes="$fb"
  printf '%-8s %12s %12s %12s %14s\n' "$task" "$sent" "$dropped" "$kbps" "$red"
done
echo
echo "Table 3: effect of different thresholds in drawing a spiral"
printf '%-10s %12s %12s %12s %14s %12s\n' threshold transmitted discarded "rate_kbps" "reduction_%" "length_mm"
for threshold in none 0.1 0.5 1 2; do
  read -r _ _ _ frames sent dropped _ fb kbps red _ path_out <<<"$(run spiral "$threshold")"
  printf '%-10s %12s %12s %12s %14s %12s\n' "$threshold" "$sent" "$dropped" "$kbps" "$red" "$path_out"
done
echo
echo "Data rates count every frame the switch emits at ${frame_bytes} bytes on the wire (98-byte VLAN-tagged"
echo "host frame + 24-byte telemetry header + 4-byte FCS) over the trace's duration."
