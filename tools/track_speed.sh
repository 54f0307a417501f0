#!/usr/bin/env bash
# Speed and scale of beltnav-cli track, printed as a Markdown section:
#  1. a 1-hour 100 Hz beltnav recording (simulated walking, rectangle laps): the whole
#     `track` process, best of 5, beside bench/accuracy/plain_track.py on the same samples as CSV;
#  2. an 8-hour 200 Hz recording streamed at full speed: wall time, max RSS, sample and step
#     counters against the recording and the truth;
#  3. the same recording through the workstation's replay chain (ReplayTransport at full speed
#     into DeviceLink into LiveProcessor: `beltnav-accuracy replay-scale`), with the resident
#     memory and the link's counters every 30 min of replay time.
#   tools/track_speed.sh BUILD_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:?usage: track_speed.sh BUILD_DIR}
cli="$build/app/beltnav-cli"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

scenario() {  # scenario NAME RATE SECONDS
    python3 - "$@" <<'PY'
import json, sys
name, rate, seconds = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
laps = max(1, int(seconds * 1.3 / 64.4))
path = [[0, 0]]
for _ in range(laps):
    path += [[25.2, 0], [25.2, 7], [0, 7], [0, 0]]
print(json.dumps({"name": name, "kind": "walk", "rate_hz": rate, "seed": "11",
                  "errors": {"preset": "typical"}, "truth_rate_hz": 1,
                  "walker": {"leg_length_m": 0.9, "speed_mps": 1.3}, "path_m": path,
                  "stand_start_s": 5, "stand_end_s": 5}))
PY
}

measure() {  # measure OUTFILE CMD... -> "seconds max_rss_kib"
    local out=$1; shift
    /usr/bin/time -f "%e %M" -o "$work/time" "$@" > "$out"
    cat "$work/time"
}

scenario hour 100 3600 > "$work/hour.json"
"$cli" simulate "$work/hour.json" --out "$work/hour.bnrec" --truth "$work/hour.truth.json" \
    --samples-csv "$work/hour.csv"
best=999; rss=0
for _ in 1 2 3 4 5; do
    read -r t m < <(measure "$work/hour.result.json" "$cli" track "$work/hour.bnrec")
    if python3 -c "import sys; sys.exit(0 if $t < $best else 1)"; then best=$t; rss=$m; fi
done
read -r pt pm < <(measure "$work/plain.json" python3 "$here/bench/accuracy/plain_track.py" "$work/hour.csv")
hour=$(python3 - "$work" <<'PY'
import json, os, sys
w = sys.argv[1]
r = json.load(open(os.path.join(w, "hour.result.json")))
t = json.load(open(os.path.join(w, "hour.truth.json")))
p = json.load(open(os.path.join(w, "plain.json")))
print(r["input"]["samples"], r["step_count"], len(t["steps"]), "%.1f" % r["distance_m"],
      "%.1f" % t["distance_m"], p["steps"], "%.1f" % p["distance_m"],
      os.path.getsize(os.path.join(w, "hour.bnrec")), os.path.getsize(os.path.join(w, "hour.csv")))
PY
)
read -r h_samples h_steps h_true h_dist h_tdist p_steps p_dist h_bytes c_bytes <<< "$hour"

scenario eight 200 28800 > "$work/eight.json"
"$cli" simulate "$work/eight.json" --out "$work/eight.bnrec" --truth "$work/eight.truth.json"
read -r et em < <(measure "$work/eight.result.json" "$cli" track "$work/eight.bnrec")
read -r nt nm < <(measure "$work/eight.summary.json" "$cli" track --no-steps "$work/eight.bnrec")
eight=$(python3 - "$work" <<'PY'
import json, os, sys
w = sys.argv[1]
r = json.load(open(os.path.join(w, "eight.result.json")))
t = json.load(open(os.path.join(w, "eight.truth.json")))
print(r["input"]["samples"], r["input"]["reader"]["sample_frames"], r["step_count"],
      len(t["steps"]), "%.1f" % r["distance_m"], "%.1f" % t["distance_m"],
      r["input"]["reader"]["crc_errors"], os.path.getsize(os.path.join(w, "eight.bnrec")))
PY
)
read -r e_samples e_frames e_steps e_true e_dist e_tdist e_crc e_bytes <<< "$eight"
"$build/app/beltnav-accuracy" replay-scale "$work/eight.bnrec" "$work/eight.truth.json" \
    > "$work/replay.md" ||
    echo "**replay-scale: a counter did not match the file (exit $?)**" >> "$work/replay.md"

cat <<MD
## Speed and scale (tools/track_speed.sh)

Measured on $(nproc) shared cores ($(uname -m), $(date -u +%Y-%m-%d)); wall-clock times of whole
processes (start-up, reading, JSON output), so they include the load of other work on the
machine.

| run | samples | wall time | max RSS | steps / true | distance / true |
|---|---|---|---|---|---|
| \`beltnav-cli track\`, 1 h at 100 Hz, beltnav recording ($((h_bytes / 1000000)) MB), best of 5 | $h_samples | ${best} s | $((rss / 1024)) MiB | $h_steps / $h_true | $h_dist / $h_tdist m |
| plain reference (\`bench/accuracy/plain_track.py\`, same samples as CSV, $((c_bytes / 1000000)) MB) | $h_samples | ${pt} s | $((pm / 1024)) MiB | $p_steps / $h_true | $p_dist / $h_tdist m |
| \`beltnav-cli track\`, 8 h at 200 Hz, streamed ($((e_bytes / 1000000)) MB) | $e_samples | ${et} s | $((em / 1024)) MiB | $e_steps / $e_true | $e_dist / $e_tdist m |
| same, \`--no-steps\` (JSON without the per-step array) | $e_samples | ${nt} s | $((nm / 1024)) MiB | $e_steps / $e_true | $e_dist / $e_tdist m |

The 8-hour run reads the recording frame by frame (\`RecordingReader::next\`), so memory holds
the steps (one record per step in the pipeline, ~0.1 kB) and not the samples; what grows beyond
that is the pipeline's and the JSON text's copy of every step, which \`--no-steps\`
leaves out. Distances are with the default K = 0.475 and datasheet scales (no calibration,
no fitted K), so they are not an accuracy figure; the counts are. Counters: $e_samples samples processed of $e_frames sample
frames in the file, $e_crc CRC errors. The plain reference is the paper's algorithm in pure
Python with none of beltnav's engineering (no mounting detection, ZARU or calibration, fixed
thresholds): it shows what the compiled, streaming pipeline buys in time, and what the
engineering buys in counting (its step count above).

### The 8-hour session through replay (\`beltnav-accuracy replay-scale\`)

The same 8-hour 200 Hz recording replayed as the workstation replays one
(\`LiveProcessor::startReplay\`: \`ReplayTransport\` at full speed, streaming the file, into a
\`DeviceLink\` that keeps the newest 30 min of samples, into the live pipeline with its bounded
view rings). A row every 30 min of replay time: the process's resident memory
(\`/proc/self/status\` VmRSS) and the link's counters; "processed" is the live processor's
sample count.

$(cat "$work/replay.md")
MD
