#!/usr/bin/env bash
# `make fuzz`: runs every fuzz target (tests/fuzz) with the deterministic driver, the total input
# count split evenly between them, JOBS targets at a time. Each target's report goes to
# OUT/<target>.log, a finding's input to OUT/fuzz-<target>-seed<S>-input<K>.bin. Prints one line
# per target and the wall time; exits 1 when any target reported a finding.
#   tools/fuzz.sh BUILD_DIR OUT INPUTS SEED JOBS TARGET...
set -uo pipefail
build=$1 out=$2 inputs=$3 seed=$4 jobs=$5
shift 5
targets=("$@")
runs=$((inputs / ${#targets[@]}))
mkdir -p "$out"
echo "fuzz: ${#targets[@]} targets x $runs inputs (seed $seed, $jobs at a time) -> $out/"
start=$(date +%s)
printf '%s\n' "${targets[@]}" | xargs -P "$jobs" -I{} sh -c \
  '"$0"/bin/fuzz_{} --seed "$1" --runs "$2" --out "$3" > "$3"/{}.log 2>&1; echo "exit $?" >> "$3"/{}.log' \
  "$build" "$seed" "$runs" "$out"
failed=0
for t in "${targets[@]}"; do
  if grep -qx 'exit 0' "$out/$t.log"; then
    grep "^fuzz_$t: " "$out/$t.log" | tail -1
  else
    failed=1
    echo "fuzz_$t: FINDING:"
    grep -v '^exit ' "$out/$t.log" | tail -4 | sed 's/^/  /'
  fi
done
echo "fuzz: $((${#targets[@]} * runs)) inputs in $(($(date +%s) - start)) s"
exit $failed
