#!/usr/bin/env bash
# Stored size of shard counts (docs/results.md "Cluster overhead"): one job (l_bracket, density
# 20, 15 angles: 1585 candidates; N = 2000 in shards of 200) on a coordinator and one 2-thread
# worker of each BUILD, then the bytes of the shards table's `counts` column.
#   bench/shard_counts_size.sh BUILD_DIR [BUILD_DIR...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
for b in "$@"; do
  d=$(mktemp -d)
  "$b/worker/tolgrasp-worker" --listen 127.0.0.1:0 --threads 2 > "$d/w.out" 2>/dev/null &
  wp=$!
  until grep -qs "listening on" "$d/w.out"; do sleep 0.05; done
  w=$(sed -n 's/.*listening on \([^ ]*\).*/\1/p' "$d/w.out")
  "$b/coordinator/tolgrasp-coordinator" --listen 127.0.0.1:0 --workers "$w" --db "$d/c.db" \
    > "$d/c.out" 2> "$d/c.log" &
  cp=$!
  until grep -qs "listening on" "$d/c.out"; do sleep 0.05; done
  c=$(sed -n 's/.*listening on \([^ ]*\).*/\1/p' "$d/c.out")
  "$b/client/tolgrasp" submit "$root/examples/parts/l_bracket.json" -c "$c" --perturbations 2000 \
    --density 20 --angles 15 --shard-size 200 --wait --quiet --out "$d/r.json"
  kill $cp $wp
  wait 2>/dev/null || true
  python3 - "$b" "$d" <<'PY'
import json, sqlite3, sys
b, d = sys.argv[1], sys.argv[2]
r = json.load(open(d + "/r.json"))
n, total, most = sqlite3.connect(d + "/c.db").execute(
    "SELECT COUNT(*), SUM(LENGTH(counts)), MAX(LENGTH(counts)) FROM shards").fetchone()
print(f"{b}: {len(r['candidates'])} candidates, {n} shards: counts {total} bytes "
      f"({total // n} per shard, largest {most})")
PY
  rm -rf "$d"
done
