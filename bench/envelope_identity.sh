#!/usr/bin/env bash
# Whole-plan identity check for issue 9 section 2 (jaw envelopes for f_C): plans every example
# part (examples/parts/*.json and examples/parts/extra/*.json) at configurations 1 and 3
# (examples/jobs/config1.json, config3.json), with --model default and --model paper, with a
# reference binary (e.g. main's build) and a candidate binary, and compares the successes and
# trials of every candidate, the evaluations and the rejected count. Prints one line per plan
# and exits 1 on any difference.
# Usage: bench/envelope_identity.sh REFERENCE_TOLGRASP CANDIDATE_TOLGRASP [THREADS]
set -euo pipefail
cd "$(dirname "$0")/.."
ref="$1"
new="$2"
threads="${3:-2}"
[ -d examples/parts/extra ] || python3 bench/make_extra_parts.py examples/parts/extra
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
status=0
for part in examples/parts/*.json examples/parts/extra/*.json; do
  name=$(basename "$part" .json)
  for config in config1 config3; do
    for model in default paper; do
      "$ref" plan "$part" --job "examples/jobs/$config.json" --model "$model" \
        --threads "$threads" --quiet --out "$out/ref.json" > /dev/null
      "$new" plan "$part" --job "examples/jobs/$config.json" --model "$model" \
        --threads "$threads" --quiet --out "$out/new.json" > /dev/null
      if ! python3 - "$out/ref.json" "$out/new.json" "$name" "$config" "$model" <<'PY'
import json, sys
ref, new = (json.load(open(p)) for p in sys.argv[1:3])
label = " ".join(sys.argv[3:6])
def counts(r):
    return [(c.get("successes", "0"), c.get("trials", "0")) for c in r["candidates"]]
same = (counts(ref) == counts(new) and ref.get("evaluations") == new.get("evaluations")
        and ref.get("perturbations_rejected") == new.get("perturbations_rejected"))
print(f"{'same' if same else 'DIFFERENT'}: {label}: {len(ref['candidates'])} candidates, "
      f"{ref.get('evaluations')} evaluations, Q* {ref.get('q_star')} / {new.get('q_star')}")
sys.exit(0 if same else 1)
PY
      then
        status=1
      fi
    done
  done
done
exit $status
