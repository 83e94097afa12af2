#!/usr/bin/env bash
# The mean and spread over seeds of one scenario's per-joint tracking RMS:
#   tools/seed_means.sh SEEDS SCENARIO.yaml [--set KEY=VALUE ...]
# runs `splitloop run SCENARIO --set seed=k ...` for k = 1..SEEDS and prints,
# per joint, the mean RMS [deg], its standard deviation and every seed's.
# (`splitloop sweep` does the same over a grid, but its --set splits values
# on commas, so a vector such as controller.w_max=[230,1330,9367] goes here.)
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 SEEDS SCENARIO.yaml [--set KEY=VALUE ...]" >&2; exit 2; }
seeds=$1 scenario=$2
shift 2
bin=${SPLITLOOP:-$(dirname "$0")/../build/release/apps/splitloop}
out=$(mktemp -d /tmp/seed_means.XXXXXX)
trap 'rm -rf "$out"' EXIT
for k in $(seq 1 "$seeds"); do
  "$bin" run "$scenario" --no-csv --out "$out/$k" --set seed="$k" "$@" >/dev/null
done
/usr/bin/python3 - "$out" "$seeds" <<'PY'
import json, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
rms = [json.load(open(f"{out}/{k}/summary.json"))["metrics"]["rms_deg"] for k in range(1, n + 1)]
for j in range(len(rms[0])):
    v = [r[j] for r in rms]
    sd = statistics.stdev(v) if n > 1 else 0.0
    print(f"joint {j + 1}: mean {statistics.mean(v):.4f} deg, sd {sd:.4f} | "
          + " ".join(f"{x:.3f}" for x in v))
PY
