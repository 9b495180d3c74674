#!/usr/bin/env bash
# Benchmark of `edgep4 analyze` (not a test): writes a large capture with synth + simulate,
# then times analyze against a bare libpcap read loop over the same file and against
# tshark with the generated Lua dissector (on a prefix: tshark is far slower).
# Usage: bench/analyze-bench.sh [BUILD_DIR] [FRAMES] [TSHARK_FRAMES]   (RUNS=3: best of N per reader)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
frames="${2:-5000000}"
tshark_frames="${3:-100000}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# TID 2 is the forward binding of examples/tasks-operator.json: every command leaves the
# model with a telemetry header (task kind forward), so analyze does its full per-frame work.
"$build/edgep4" synth operator --task line --seconds "$((frames / 1000))" --tid 2 -o "$work/in.pcap" >/dev/null 2>&1
"$build/edgep4" simulate --tasks examples/tasks-operator.json --in "$work/in.pcap" --out "$work/sim" >/dev/null 2>&1
capture="$work/sim/port-1.pcap"
rm -f "$work/in.pcap"
echo "capture: $(stat -c %s "$capture") bytes, $frames frames of 122 bytes (plus 16-byte pcap record headers)"
echo '{"port_classes": {"18007": "operator_command"}}' > "$work/config.json"

cat "$capture" > /dev/null  # warm the page cache so every reader starts equal
runs="${RUNS:-3}"
measure() {  # label, command...: best of $runs wall times (a shared machine is noisy), largest peak RSS
  local label="$1"; shift
  local best="" rss_max=0 secs rss
  for _ in $(seq "$runs"); do
    /usr/bin/time -f "%e %M" -o "$work/time" "$@" > "$work/out" 2>/dev/null
    read -r secs rss < "$work/time"
    if [ -z "$best" ] || [ "$(echo "$secs < $best" | bc -l)" = 1 ]; then best="$secs"; fi
    [ "$rss" -gt "$rss_max" ] && rss_max="$rss"
  done
  echo "$label $best $rss_max"
}
read -r _ loop_s loop_rss < <(measure loop "$build/bench/pcap_loop_bench" "$capture")
read -r _ an_s an_rss < <(measure analyze "$build/edgep4" analyze --quiet --config "$work/config.json" "$capture")
printf '%-40s %10s %14s %12s\n' "reader" "seconds" "frames/s" "peak RSS"
printf '%-40s %10.2f %14.0f %9.1f MiB\n' "bare libpcap loop (pcap_loop_bench)" "$loop_s" "$(echo "$frames / $loop_s" | bc -l)" "$(echo "$loop_rss / 1024" | bc -l)"
printf '%-40s %10.2f %14.0f %9.1f MiB\n' "edgep4 analyze" "$an_s" "$(echo "$frames / $an_s" | bc -l)" "$(echo "$an_rss / 1024" | bc -l)"
echo "analyze / bare loop: $(echo "scale=1; 100 * $loop_s / $an_s" | bc -l) % of the loop's frames per second"

if command -v tshark >/dev/null; then
  "$build/bench/write_dissector_bench" "$work/edgep4.lua"
  read -r _ ts_s ts_rss < <(measure tshark tshark -X "lua_script:$work/edgep4.lua" -r "$capture" -c "$tshark_frames" \
    -T fields -e edgep4.sid -e edgep4.telemetry.ingress_ts -e edgep4.telemetry.egress_ts)
  test "$(wc -l < "$work/out")" -eq "$tshark_frames"
  ts_rate="$(echo "$tshark_frames / $ts_s" | bc -l)"
  printf '%-40s %10.2f %14.0f %9.1f MiB   (first %s frames)\n' "tshark + edgep4.lua -T fields" "$ts_s" "$ts_rate" "$(echo "$ts_rss / 1024" | bc -l)" "$tshark_frames"
  echo "analyze / tshark: $(echo "scale=0; ($frames / $an_s) / $ts_rate" | bc -l)x"
else
  echo "tshark not installed: skipped"
fi
