#!/usr/bin/env bash
# Builds every fuzzing harness of tests/fuzz with clang (libFuzzer,
# AddressSanitizer, UBSan with -fno-sanitize-recover) in build-fuzz/ and runs
# them one after another, each for SECONDS of CPU time (default 60), under
# nice -n 19 so that the machine's other work keeps a core. An input slower
# than 1 s (-timeout=1), a crash, a sanitizer report, an exception the harness
# does not expect or an allocation over 1 GB stops that harness and counts as a
# failure; its input is left in build-fuzz/fuzz/artifacts/<harness>/. Prints
# one line per harness (also in build-fuzz/fuzz/summary.txt) and exits 1 when
# any harness failed.
#
# usage: tests/fuzz/run.sh [SECONDS_PER_HARNESS [HARNESS...]]
#        harnesses: audio model openpose midi rig npy (default: all)
#        A2B_FUZZ_BUILD=DIR builds elsewhere than build-fuzz/.
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${A2B_FUZZ_BUILD:-$ROOT/build-fuzz}
SECONDS_EACH=${1:-60}
shift || true
HARNESSES=("$@")
[ ${#HARNESSES[@]} -gt 0 ] || HARNESSES=(audio model openpose midi rig npy)
OUT=$BUILD/fuzz
FUZZ_DIR=$ROOT/tests/fuzz
mkdir -p "$OUT"
command -v clang++ >/dev/null && [ -n "$(find /usr/lib/llvm-* -name 'libclang_rt.fuzzer-x86_64.a' 2>/dev/null | head -1)" ] ||
  { echo "run.sh: clang and libFuzzer are missing: apt-get install clang libclang-rt-14-dev" >&2; exit 1; }

CC=clang CXX=clang++ cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DA2B_FUZZ=ON \
  -DA2B_TESTS=OFF -DA2B_PYTHON=OFF -DA2B_SANITIZE=address,undefined >"$OUT/configure.log" 2>&1 ||
  { cat "$OUT/configure.log"; exit 1; }
targets=()
for name in "${HARNESSES[@]}"; do targets+=("fuzz_$name"); done
nice -n 19 cmake --build "$BUILD" -j2 --target "${targets[@]}" >"$OUT/build.log" 2>&1 ||
  { grep -E "error|FAILED" -A3 "$OUT/build.log" | head -40; exit 1; }

# Leaks inside the system's codec libraries are theirs, not a2b's (lsan.supp).
export LSAN_OPTIONS=suppressions=$FUZZ_DIR/lsan.supp:print_suppressions=0

# Adds the numbers a libFuzzer run prints at its end (-print_final_stats=1).
stat_of() { awk -v key="stat::$1:" '$1 == key { print $2 }' "$2" | tail -1; }

summary=$OUT/summary.txt
printf "%-9s %8s %11s %8s %14s %8s %12s %12s %8s\n" harness cpu_s execs exec/s corpus crashes slowest_ms slowest_run rss_mb \
  | tee "$summary"
failed=0
for name in "${HARNESSES[@]}"; do
  bin=$BUILD/tests/fuzz/fuzz_$name
  corpus=$OUT/corpus/$name
  artifacts=$OUT/artifacts/$name/$(date +%Y%m%d-%H%M%S)  # earlier runs' findings stay
  log=$OUT/$name.log
  mkdir -p "$corpus" "$artifacts"
  : >"$log"
  corpora=("$corpus" "$FUZZ_DIR/seeds/$name")
  [ -d "$FUZZ_DIR/regressions/$name" ] && corpora+=("$FUZZ_DIR/regressions/$name")
  cpu=0 execs=0 slowest_s=0 rss=0 rc=0
  # libFuzzer's -max_total_time counts wall time; under nice on a busy machine
  # a run gets less CPU than that, so runs are repeated until the CPU time
  # reaches the target (each starts from the corpus the previous one grew).
  while awk -v c="$cpu" -v t="$SECONDS_EACH" 'BEGIN { exit !(c < t) }'; do
    remaining=$(awk -v c="$cpu" -v t="$SECONDS_EACH" 'BEGIN { r = int(t - c + 0.999); print r < 1 ? 1 : r }')
    TIMEFORMAT='%U %S'
    # -close_fd_mask=2: the codecs' own chatter on stderr (mpg123's notes) is
    # dropped; libFuzzer and the sanitizers still report on a copy of it.
    { time nice -n 19 "$bin" -timeout=1 -rss_limit_mb=2048 -malloc_limit_mb=1024 -max_total_time="$remaining" \
        -print_final_stats=1 -close_fd_mask=2 -artifact_prefix="$artifacts/" "${corpora[@]}" \
        >"$OUT/$name.run.log" 2>&1; } 2>"$OUT/$name.time"
    rc=$?
    cat "$OUT/$name.run.log" >>"$log"
    cpu=$(awk -v c="$cpu" '{ printf "%.1f", c + $1 + $2 }' "$OUT/$name.time")
    e=$(stat_of number_of_executed_units "$OUT/$name.run.log"); execs=$((execs + ${e:-0}))
    s=$(stat_of slowest_unit_time_sec "$OUT/$name.run.log"); [ -n "$s" ] && [ "$s" -gt "$slowest_s" ] && slowest_s=$s
    r=$(stat_of peak_rss_mb "$OUT/$name.run.log"); [ -n "$r" ] && [ "$r" -gt "$rss" ] && rss=$r
    [ $rc -eq 0 ] || break
  done
  crashes=$(find "$artifacts" -type f | wc -l)
  if [ $rc -ne 0 ] || [ "$crashes" -gt 0 ]; then
    failed=1
    echo "fuzz_$name failed (exit $rc); the end of $log:" >&2
    tail -40 "$OUT/$name.run.log" >&2
  fi
  # The slowest input of the corpus, each one timed once by the same binary
  # (libFuzzer reports the slowest run of the fuzzing only in whole seconds).
  slowest_ms=$(find "${corpora[@]}" -type f -print0 |
    xargs -0 -n 500 nice -n 19 "$bin" -timeout=1 -rss_limit_mb=2048 -malloc_limit_mb=1024 -close_fd_mask=2 2>&1 |
    awk '/^Executed .* in [0-9]+ ms$/ { if ($(NF-1) > max) max = $(NF-1) } END { print max + 0 }')
  files=$(find "$corpus" -type f | wc -l)
  kb=$(du -sk "$corpus" | cut -f1)
  rate=$(awk -v e="$execs" -v c="$cpu" 'BEGIN { printf "%d", (c > 0 ? e / c : 0) }')
  printf "%-9s %8s %11s %8s %14s %8s %12s %12s %8s\n" "$name" "$cpu" "$execs" "$rate" "${files}f/${kb}KB" \
    "$crashes" "$slowest_ms" "<$((slowest_s + 1))s" "$rss" | tee -a "$summary"
done
echo "cpu_s: CPU time (user + sys); exec/s per CPU second; corpus: files/size grown in $OUT/corpus;" \
  "slowest_ms: slowest corpus input replayed once; slowest_run: libFuzzer's slowest run (whole seconds)" | tee -a "$summary"
exit $failed
