#!/usr/bin/env bash
# Blocks episodes on many cube sets, for the COD: SETS cube sets of 3-6 of the 6 colours drawn at
# random from SEED, PER_VARIATION scripted episodes of each command of each set by ROBOT (panda:
# demonstrations; ur5e: agent episodes), no images. The 7 fixed sets of collect_data.sh show a
# command in few scenes; fresh scenes (the evaluation's, plan-and-execute's) need many.
# Resumable: rerun the same command after a kill.
#   bash benchmarks/cod/collect_random_sets.sh [OUT_DIR] [SETS] [PER_VARIATION] [SEED] [ROBOT]
set -euo pipefail
out=${1:-runs/cod-blocks-demos}
sets=${2:-48}
per=${3:-1}
seed=${4:-0}
robot=${5:-panda}
mkdir -p "$out"
python - "$sets" "$seed" > "$out/sets.new" <<'PY'
import random, sys
from domains.blocksworld.tabletop import COLOURS, MAX_CUBES, MIN_CUBES
rng = random.Random(int(sys.argv[2]))
for _ in range(int(sys.argv[1])):
    print(",".join(rng.sample(sorted(COLOURS), rng.randint(MIN_CUBES, MAX_CUBES))))
PY
if [ -e "$out/sets.txt" ] && ! cmp -s "$out/sets.txt" "$out/sets.new"; then
  echo "$out holds episodes of other cube sets (another SETS or SEED): choose another OUT_DIR" >&2
  rm "$out/sets.new"; exit 2
fi
mv "$out/sets.new" "$out/sets.txt"
i=0
while read -r cubes; do
  n=$(echo "$cubes" | tr ',' '\n' | wc -l)
  tamp collect --env blocks --robot "$robot" --cubes "$cubes" --episodes $((per * n * n)) --workers 2 \
      --seed $((1000 * (seed + 1) + i)) --no-render --out "$out/$robot-$i.hdf5"
  i=$((i + 1))
done < "$out/sets.txt"
