#!/usr/bin/env bash
# What the DDS bridge costs the loops: a real `splitloop mc` and `splitloop
# rc` serving 10 split robots for 10 s on 127.0.0.1, RUNS times with
# `--dds DOMAIN --dds-hz 100` on both and RUNS times without, alternating;
# prints per run the robots' round-trip p50 and p99 (median over the robots),
# the worst p99, the RC loop's overruns and wake-up p99.
#   tools/bridge_cost.sh [RUNS] [DOMAIN]      (defaults 5, 77; DDS kept on loopback)
set -euo pipefail
runs=${1:-5} domain=${2:-77}
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build/release/apps/splitloop
scenario=$root/config/experiments/split_sin_30ms.yaml
work=$(mktemp -d /tmp/bridge_cost.XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
export CYCLONEDDS_URI='<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
"$bin" keygen "$work/k.key" >/dev/null
set_="network.t_max_ms=0;duration_s=10"

one() {  # label, extra flags...
  local label=$1
  shift
  rm -f "$work/mc.address"
  cat >"$work/mc.yaml" <<YAML
bind: 127.0.0.1:0
address_file: $work/mc.address
out: $work/mc_$label
realtime: {priority: 80}
robots:
  - {id: 1, count: 10, key: $work/k.key, scenario: $scenario, scenario_set: "$set_"}
YAML
  "$bin" mc --config "$work/mc.yaml" "$@" >"$work/mc_$label.log" 2>&1 &
  local mc=$!
  for _ in $(seq 100); do [ -s "$work/mc.address" ] && break; sleep 0.05; done
  cat >"$work/rc.yaml" <<YAML
scenario: $scenario
robot_id: 1
robots: 10
mc: $(cat "$work/mc.address")
bind: 127.0.0.1:0
key: $work/k.key
out: $work/rc_$label
scenario_set: "$set_"
realtime: {priority: 80}
YAML
  "$bin" rc --config "$work/rc.yaml" "$@" >"$work/rc_$label.log" 2>&1
  kill -TERM "$mc"
  wait "$mc" || true
  /usr/bin/python3 - "$work/rc_$label" "$label" "$work/rc_$label.log" <<'PY'
import glob, json, re, statistics, sys
d, label, log = sys.argv[1:4]
rt = [json.load(open(f))["round_trip"] for f in glob.glob(d + "/robot_*/summary.json")]
loop = open(log).read()
over = re.search(r"overruns (\d+)", loop).group(1)
wake = re.search(r"wake-up latency \[us\] p50 \d+ p99 (\d+)", loop).group(1)
print(f"{label:10s} round trip p50 {statistics.median(r['p50_us'] for r in rt):6.0f} us, "
      f"p99 {statistics.median(r['p99_us'] for r in rt):6.0f} us (worst {max(r['p99_us'] for r in rt):.0f}); "
      f"RC loop overruns {over}, wake-up p99 {wake} us")
PY
}

for k in $(seq 1 "$runs"); do
  one "dds_$k" --dds "$domain" --dds-hz 100
  one "plain_$k"
done
