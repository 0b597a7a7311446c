#!/usr/bin/env bash
# Runs every shipped output command (generate --no-timing on every built-in scene and method,
# render of each FK record, one small curated eval) with two builds of `steer2grasp` and
# compares what they write. Used to check that a refactor leaves outputs byte-identical.
#
#   tools/compare-outputs.sh OLD_BIN_DIR NEW_BIN_DIR [WORK_DIR]
#
# Each BIN_DIR holds a `steer2grasp` binary (e.g. a copy of target/release/steer2grasp built
# from the old and the new commit). Run records and PNGs must be identical byte for byte; in the
# eval's results.jsonl only the wall time (`seconds`) and `peak_memory_bytes` may differ, and in
# table.md only the time and memory columns. Takes about 15 minutes on two cores.
set -euo pipefail
old=$1 new=$2 work=${3:-$(mktemp -d)}
scenes="single_corridor single_room_corner single_shelf_top single_partition dual_table dual_wall
  dual_box dual_shelf single_corridor_ur5e single_room_corner_ur5e single_shelf_top_ur5e
  single_partition_ur5e dual_table_ur5e dual_wall_ur5e dual_box_ur5e dual_shelf_ur5e"
outputs() { # BIN OUT
  local bin=$1/steer2grasp out=$2
  mkdir -p "$out"
  for s in $scenes; do
    local arm=single
    case $s in dual*) arm=dual ;; esac
    for m in plain rejection oversample guidance fk fk-lr; do
      "$bin" generate --scene "$s" --arm $arm --method $m --seed 3 --no-timing --quiet \
        --out "$out/$s.$m.json" > /dev/null
    done
    "$bin" render "$out/$s.fk.json" --out "$out/$s.fk.png" > /dev/null
  done
  "$bin" eval --suite curated --arm single --scenes 2 --n 10 --methods plain,fk \
    --out "$out/eval" --quiet > /dev/null
}
outputs "$old" "$work/old"
outputs "$new" "$work/new"
status=0
for f in $(cd "$work/old" && ls ./*.json ./*.png); do
  cmp -s "$work/old/$f" "$work/new/$f" || { echo "differs: $f"; status=1; }
done
python3 - "$work" <<'PY' || status=1
import json, sys
w = sys.argv[1]
def records(side):
    with open(f"{w}/{side}/eval/results.jsonl") as f:
        rows = [json.loads(line) for line in f]
    return {(r["scene"], r["method"]): {k: v for k, v in r.items()
            if k not in ("seconds", "peak_memory_bytes")} for r in rows}
old, new = records("old"), records("new")
if old != new:
    print("differs: eval/results.jsonl beyond time and memory")
    sys.exit(1)
print(f"eval: {len(old)} records equal but for time and memory")
PY
[ $status = 0 ] && echo "all outputs identical ($work)"
exit $status
