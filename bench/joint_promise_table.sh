#!/usr/bin/env bash
# Keys against the promises per joint (docs/results.md, "Promises per joint"): per file, greedy
# and optimal under --max-error 2 alone, then with the hands held to 1 cm (--joint-error
# '*Hand*=1'), then with the hands at 1 cm and the legs' rotations within 3 degrees
# (--joint-angle '*Leg=3'); keys, the worst joint in cm, the hands' worst cm and the legs' worst
# degrees (measured with --angles), each from the extract JSON.
#   bash bench/joint_promise_table.sh [build/ci/keypose] [../shared/data]
set -euo pipefail
bin=${1:-build/ci/keypose}
data=${2:-../shared/data}
files=(cmu/02_01.bvh cmu/09_01.bvh)
row() {  # label, then extract arguments
  local label=$1
  shift
  "$bin" extract "$@" --angles --json | python3 -c '
import fnmatch, json, sys
j = json.load(sys.stdin)
e = j["error"]
legs = [a["max_deg"] for a in e["joint_angles"] if fnmatch.fnmatchcase(a["joint"], "*Leg")]
promises = j["promises"] or {"joints": []}
hands = [r["measured_max_cm"] for r in promises["joints"] if r["pattern"] == "*Hand*"]
print("| {} | {} | {} | {:.3f} | {} | {:.2f} |".format(
    sys.argv[1], sys.argv[2], j["key_count"], e["position_max_cm"],
    "{:.3f}".format(hands[0]) if hands else "—", max(legs)))' "$(basename "${@:1:1}")" "$label"
}
echo "| file | method | keys | max cm | hands max cm | legs max deg |"
echo "|---|---|---|---|---|---|"
for f in "${files[@]}"; do
  path="$data/$f"
  for m in greedy optimal; do
    row "$m 2 cm" "$path" --method "$m" --max-error 2
    row "$m 2 cm + hands 1 cm" "$path" --method "$m" --max-error 2 --joint-error '*Hand*=1'
    row "$m 2 cm + hands 1 cm + legs 3°" "$path" --method "$m" --max-error 2 --joint-error '*Hand*=1' \
      --joint-angle '*Leg=3'
  done
done
