#!/usr/bin/env bash
# Builds the libFuzzer targets (Clang 14, ASan + UBSan, tests/fuzz) into
# build-fuzz/ and runs each for SECONDS (default 60) from a seed corpus made
# at run time from ../shared/data (or $WETEXPLORER_DATA): the GNSS captures
# cut into 4 KB pieces, the LI-COR .data files cut into 100-line pieces; the
# site and fault file readers from config/sites/ and config/faults/.
# Nothing of the corpus is committed. A finding stops the script with a
# non-zero exit; its input is under build-fuzz/findings/TARGET/ (minimise it
# with TARGET -minimize_crash=1 INPUT, commit it under
# tests/fuzz/regressions/TARGET/, which every run replays, and add a unit
# test of the fix).
#
#   scripts/fuzz.sh [SECONDS]
set -euo pipefail
EACH="${1:-60}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${WE_FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
DATA="${WETEXPLORER_DATA:-$ROOT/../shared/data}"
TARGETS=(gnss_decoder_fuzz lift_decoder_fuzz licor_data_fuzz flux_csv_fuzz site_file_fuzz fault_file_fuzz)

if [[ ! -f "$BUILD/build.ninja" ]]; then
  CC=clang-14 CXX=clang++-14 cmake -S "$ROOT" -B "$BUILD" -G Ninja \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWE_FUZZ=ON \
    -DWE_BUILD_TESTS=OFF -DWE_BUILD_BENCH=OFF -DWE_BUILD_WEB=OFF > /dev/null
fi
cmake --build "$BUILD" -j "${WE_JOBS:-2}" --target "${TARGETS[@]}"

CORPUS="$BUILD/corpus"
rm -rf "$CORPUS"
for t in "${TARGETS[@]}"; do mkdir -p "$CORPUS/$t"; done
# The repository's own hand-written files seed the YAML readers.
cp "$ROOT"/config/sites/*.yaml "$CORPUS/site_file_fuzz/"
cp "$ROOT"/config/faults/*.yaml "$CORPUS/fault_file_fuzz/"
# Closures for the flux analysis, made here: the first byte picks the gas
# and the dead band, then a 300 s CSV rise with a step half way (a bubble).
for k in 0 1 2; do
  awk -v k="$k" 'BEGIN { printf "%c", 48 + k; print "time_s,conc,h2o_ppm";
    for (t = 0; t <= 300; t++) printf "%d,%.3f,12000\n", t, 1950 + (2 + k) * t * (1 - t / 900) + (t > 150 ? 40 * k : 0) + ((t * 7919) % 13 - 6) / 10 }' \
    > "$CORPUS/flux_csv_fuzz/closure$k.csv"
done
if [[ -d "$DATA" ]]; then
  for f in "$DATA"/gnss/*.log "$DATA"/gnss/*.ubx; do
    [[ -f "$f" ]] && split -b 4096 "$f" "$CORPUS/gnss_decoder_fuzz/$(basename "$f")."
  done
  for f in "$DATA"/goflux/*.data; do
    [[ -f "$f" ]] && split -l 100 "$f" "$CORPUS/licor_data_fuzz/$(basename "$f")."
  done
else
  echo "fuzz.sh: no shared data at $DATA: the targets start from empty corpora" >&2
fi

# What broke a target once (minimised, committed) is in every run's corpus.
for t in "${TARGETS[@]}"; do
  if [[ -d "$ROOT/tests/fuzz/regressions/$t" ]]; then
    cp "$ROOT/tests/fuzz/regressions/$t"/* "$CORPUS/$t/"
  fi
done

for t in "${TARGETS[@]}"; do
  mkdir -p "$BUILD/findings/$t"
  echo "== $t for ${EACH} s ($(ls "$CORPUS/$t" | wc -l) seed inputs)"
  status=0
  "$BUILD/fuzz/$t" -max_total_time="$EACH" -max_len=8192 -timeout=10 -print_final_stats=1 \
    -artifact_prefix="$BUILD/findings/$t/" "$CORPUS/$t" > "$BUILD/findings/$t.log" 2>&1 || status=$?
  grep -E "^(stat::number_of_executed_units|stat::average_exec_per_sec|SUMMARY|invariant)|Done |what\(\)" \
    "$BUILD/findings/$t.log" || true
  if [[ $status -ne 0 ]]; then
    echo "fuzz.sh: $t found an input that breaks it (exit $status): $BUILD/findings/$t/, log $BUILD/findings/$t.log" >&2
    exit 1
  fi
done
