#!/bin/sh
# fuzz.sh SECONDS [HARNESS...] - runs each libFuzzer harness of build-fuzz
# for SECONDS from its seed corpus (fuzz/corpus) and dictionary (fuzz/dict);
# SECONDS given as "Nruns" instead makes a deterministic run of N inputs from
# seed 1, cut at FUZZ_RUN_SECONDS (20) on slow harnesses: what `make test`
# does, so CI repeats (a prefix of) what passed here;
# growing a working corpus in build-fuzz/work. Prints each harness's closing
# stats (coverage: cov = edges, ft = features). A crash, leak, timeout or
# out-of-memory input is copied to fuzz/regressions/HARNESS/ (replayed by
# CTest from then on) and the script fails.
set -u
secs=${1:-60}
shift
list=${*:-"png jpeg hdr tiff exr obj ply glb gltf path dem cli"}
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build-fuzz/fuzz
failed=0
passed=0
bad=0
for h in $list; do
    work=$root/build-fuzz/work/$h
    mkdir -p "$work" "$root/build-fuzz/crashes"
    dict=""
    quiet=""
    [ "$h" = cli ] && quiet="-close_fd_mask=2"
    [ -f "$root/fuzz/dict/$h.dict" ] && dict="-dict=$root/fuzz/dict/$h.dict"
    log=$root/build-fuzz/fuzz-$h.log
    case $secs in
        *runs) limit="-runs=${secs%runs} -seed=1 -max_total_time=${FUZZ_RUN_SECONDS:-20}" ;;   # a prefix of a run that passed
        *) limit="-max_total_time=$secs" ;;
    esac
    ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 LSAN_OPTIONS=suppressions=$root/fuzz/lsan.supp \
    "$bin/fuzz_$h" $limit -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
        -print_final_stats=1 $quiet $dict -artifact_prefix="$root/build-fuzz/crashes/$h-" \
        "$work" "$root/fuzz/corpus/$h" > "$log" 2>&1
    rc=$?
    stats=$(grep -E "^#[0-9]+.*(DONE|cov:)" "$log" | tail -1)
    runs=$(grep -E "stat::number_of_executed_units" "$log" | awk '{print $2}')
    echo "fuzz_$h: $secs, ${runs:-?} runs, $stats"
    if [ "$rc" -eq 0 ]; then passed=$((passed + 1)); else bad=$((bad + 1)); fi
    if [ "$rc" -ne 0 ]; then
        failed=1
        mkdir -p "$root/fuzz/regressions/$h"
        for c in "$root"/build-fuzz/crashes/"$h"-*; do
            [ -f "$c" ] && cp "$c" "$root/fuzz/regressions/$h/" && echo "  found: $(basename "$c") -> fuzz/regressions/$h/"
        done
        grep -E "ERROR|SUMMARY" "$log" | head -5 | sed 's/^/  /'
    fi
done
echo "fuzz: $passed passed, $bad failed"
exit $failed
