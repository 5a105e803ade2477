#!/usr/bin/env bash
# Keys against foot slide and cm (docs/results.md, "Foot sliding"): per file, the paper's cosine
# method (alpha 0.95), uniform at the same key count, greedy and optimal under --max-error 2,
# and both again with the contact promise --max-contact-error 0.5.
#   bash bench/contacts_table.sh [build/ci/keypose] [../shared/data]
set -euo pipefail
. "$(dirname "$0")/lib.sh"
bin=${1:-build/ci/keypose}
data=${2:-../shared/data}
files=(cmu/02_01.bvh cmu/09_01.bvh cmu/02_04.bvh other/dataset-1_walk_normal_001.bvh)
bench_slide_header method
for f in "${files[@]}"; do
  path="$data/$f"
  n=$(bench_key_count "$bin" "$path")
  bench_slide_row "$bin" "cosine" "$path"
  bench_slide_row "$bin" "uniform" "$path" --method uniform --keys "$n"
  bench_slide_row "$bin" "greedy 2 cm" "$path" --method greedy --max-error 2
  bench_slide_row "$bin" "optimal 2 cm" "$path" --method optimal --max-error 2
  bench_slide_row "$bin" "greedy 2 cm + contact 0.5 cm" "$path" --method greedy --max-error 2 --max-contact-error 0.5
  bench_slide_row "$bin" "optimal 2 cm + contact 0.5 cm" "$path" --method optimal --max-error 2 --max-contact-error 0.5
done
