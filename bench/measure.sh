# Shared by scripts/bench and bench/ratio-guard: the captures both time, and how a command
# is timed. Sourced, not run.

# make_captures BUILD_DIR DIR FORWARD_FRAMES LINE_FRAMES
#   DIR/forward.pcap: FORWARD_FRAMES commands of the forward task (TID 2 of
#     examples/tasks-operator.json) after simulate: every frame carries telemetry, so
#     analyze does all its per-frame work.
#   DIR/line.pcap: LINE_FRAMES commands of a drawn line (TID 1, tremor suppression): the
#     input simulate is timed on, most frames dropped, one decisions.csv row per frame.
make_captures() {
  local build="$1" dir="$2" forward="$3" line="$4"
  quietly "$build/edgep4" synth operator --task line --seconds "$(awk -v n="$forward" 'BEGIN { print n / 1000 }')" \
    --tid 2 -o "$dir/forward-in.pcap"
  quietly "$build/edgep4" simulate --tasks examples/tasks-operator.json --in "$dir/forward-in.pcap" --out "$dir/forward-sim"
  mv "$dir/forward-sim/port-1.pcap" "$dir/forward.pcap"
  rm -rf "$dir/forward-in.pcap" "$dir/forward-sim"
  quietly "$build/edgep4" synth operator --task line --seconds "$(awk -v n="$line" 'BEGIN { print n / 1000 }')" \
    -o "$dir/line.pcap"
  echo '{"port_classes": {"18007": "operator_command"}}' > "$dir/analyze-config.json"
  cat "$dir/forward.pcap" "$dir/line.pcap" > /dev/null  # in the page cache, so every reader starts equal
}

# quietly COMMAND...: runs it; its output is shown only when it fails.
quietly() {
  local out
  if ! out="$("$@" 2>&1)"; then
    printf '%s\n%s\n' "failed: $*" "$out" >&2
    return 1
  fi
}

# best_of RUNS PREPARE COMMAND...: prints "SECONDS PEAK_KIB", the fastest wall time of RUNS
# runs (a shared machine is noisy; nanosecond clock, not time(1)'s 10 ms) and the largest peak
# RSS. PREPARE (a shell command, or "") runs before each run, outside the timing. A failing
# run fails the call.
best_of() {
  local runs="$1" prepare="$2"
  shift 2
  local best="" rss_max=0 start end rss tmp
  tmp="$(mktemp)"
  for _ in $(seq "$runs"); do
    [ -n "$prepare" ] && eval "$prepare"
    start=$(date +%s%N)
    /usr/bin/time -f "%M" -o "$tmp" "$@" > /dev/null 2>&1 || { rm -f "$tmp"; echo "failed: $*" >&2; return 1; }
    end=$(date +%s%N)
    rss=$(tail -n 1 "$tmp")
    local ns=$((end - start))
    if [ -z "$best" ] || [ "$ns" -lt "$best" ]; then best=$ns; fi
    [ "$rss" -gt "$rss_max" ] && rss_max=$rss
  done
  rm -f "$tmp"
  awk -v ns="$best" -v rss="$rss_max" 'BEGIN { printf "%.4f %d\n", ns / 1e9, rss }'
}

# ratio_pct LOOP_SECONDS COMMAND_SECONDS: the command's frames/s as a percentage of the loop's.
ratio_pct() { awk -v l="$1" -v c="$2" 'BEGIN { printf "%.1f", 100 * l / c }'; }
