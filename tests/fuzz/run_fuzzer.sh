#!/bin/sh
# run_fuzzer.sh FUZZER BUILD_DIR [SEED_CORPUS] -- LIBFUZZER_ARGS...
# Fuzzes from a writable corpus in BUILD_DIR/fuzz-corpus/<name> (new inputs
# go there, never into the source tree) plus the read-only seed corpus.
# Exit 77 (ctest: skipped) with the reason when the fuzzer was not built.
set -eu
bin=$1; build=$2; shift 2
seed=""
if [ "$#" -gt 0 ] && [ "$1" != "--" ]; then seed=$1; shift; fi
[ "${1:-}" = "--" ] && shift
name=$(basename "$bin")
if [ ! -x "$bin" ]; then
  echo "SKIP: $name was not built: ${GPT_FUZZ_SKIP_REASON:-the clang fuzz sub-build did not run}" >&2
  exit 77
fi
mkdir -p "$build/fuzz-corpus/$name" "$build/fuzz-artifacts"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# libFuzzer's own exit code for a finding is 77, ctest's "skipped": a crash
# would pass as a skip. A finding exits 1.
exec "$bin" "$@" -error_exitcode=1 -print_final_stats=1 -artifact_prefix="$build/fuzz-artifacts/$name-" \
  "$build/fuzz-corpus/$name" $seed
