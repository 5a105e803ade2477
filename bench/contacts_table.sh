#!/usr/bin/env bash
# Keys against foot slide and cm (docs/results.md, "Foot sliding"): per file, the paper's cosine
# method (alpha 0.95), uniform at the same key count, greedy and optimal under --max-error 2,
# and both again with the contact promise --max-contact-error 0.5.
#   bash bench/contacts_table.sh [build/ci/keypose] [../shared/data]
set -euo pipefail
bin=${1:-build/ci/keypose}
data=${2:-../shared/data}
files=(cmu/02_01.bvh cmu/09_01.bvh cmu/02_04.bvh other/dataset-1_walk_normal_001.bvh)
row() {  # label, then extract arguments
  local label=$1
  shift
  "$bin" extract "$@" --json | python3 -c '
import json, sys
j = json.load(sys.stdin)
e = j["error"]
s = e["foot_slide"]
print("| {} | {} | {} | {:.3f} | {:.3f} | {:.1f} | {:.1f} | {:.3f} | {:.2f} |".format(
    sys.argv[1], sys.argv[2], j["key_count"], e["position_mean_cm"], e["position_max_cm"],
    s["source_cm_per_s"], s["reconstruction_cm_per_s"], s["max_contact_error_cm"],
    s["reconstruction_skating_ratio"]))' "$(basename "${@:1:1}")" "$label"
}
echo "| file | method | keys | mean cm | max cm | source slide cm/s | rebuilt slide cm/s | max contact cm | skating ratio |"
echo "|---|---|---|---|---|---|---|---|---|"
for f in "${files[@]}"; do
  path="$data/$f"
  n=$("$bin" extract "$path" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["key_count"])')
  row "cosine" "$path"
  row "uniform" "$path" --method uniform --keys "$n"
  row "greedy 2 cm" "$path" --method greedy --max-error 2
  row "optimal 2 cm" "$path" --method optimal --max-error 2
  row "greedy 2 cm + contact 0.5 cm" "$path" --method greedy --max-error 2 --max-contact-error 0.5
  row "optimal 2 cm + contact 0.5 cm" "$path" --method optimal --max-error 2 --max-contact-error 0.5
done
