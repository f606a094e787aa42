#!/usr/bin/env bash
# Builds a libFuzzer target (Debian clang, -fsanitize=fuzzer,address,undefined) and runs it
# for SECONDS (default 600) on its committed corpus; findings go to fuzz/findings/.
#   fuzz/run.sh [SECONDS] [TARGET] [FUZZER ARGUMENTS...]
# TARGET: spec (default; fuzz/spec_fuzzer.cc on fuzz/corpus/), merge (fuzz/merge_fuzzer.cc,
# hofa sweep merge's shard reader, on fuzz/corpus_merge/) or mjcf (fuzz/mjcf_fuzzer.cc: bytes as
# a spec's MJCF model through hofa's reading of the bundle, MuJoCo's load in the child and the
# mapping, on fuzz/corpus_mjcf/).
# A crash found becomes a regression test in tests/test_mutations.cc or tests/test_cli.cc (spec),
# tests/test_sweep.cc (merge), tests/test_mjcf_bounds.cc (mjcf).
#   FUZZ_JOBS     parallel compiles (default 2)
#   FUZZ_BUILD=0  skip the build and only run
#   extra arguments go to the fuzzer (e.g. -seed=1)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
shift || true
target=spec
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then target=$1; shift; fi
command -v clang++ >/dev/null || { echo "fuzz: needs clang (apt-get install -y clang)" >&2; exit 1; }
[ -f build/derive/version.h ] || { echo "fuzz: build/derive/version.h is missing (run scripts/setup.sh)" >&2; exit 1; }
out=build/fuzz
case "$target" in
  spec)
    # The stages of derive/ up to the pipeline (docs/architecture.md); not cli/ (`hofa sim`: the
    # compiler, the cache, OpenSSL, the runtime).
    sources=$(ls derive/{symbolic,spec,model,method,codegen,report,pipeline}/*.cc)
    libraries=(-lyaml-cpp -lginac -lcln)
    corpus=fuzz/corpus
    options=(-max_len=4096 -dict=fuzz/spec.dict)
    ;;
  merge)
    # The shard reader of cli/ and the runtime it summarizes with (not the MuJoCo plant).
    sources="derive/cli/sweep_shards.cc $(ls runtime/src/*/*.cc | grep -v mujoco)"
    libraries=(-ldl -lpthread)
    corpus=fuzz/corpus_merge
    options=(-max_len=8192 -dict=fuzz/merge.dict)
    ;;
  mjcf)
    # The stages of derive/ (the spec the model is mapped from) and the MuJoCo plant.
    sources="$(ls derive/{symbolic,spec,model,method,codegen,report,pipeline}/*.cc) runtime/src/plants/mujoco_plant.cc runtime/src/plants/mujoco_load.cc
             runtime/src/plants/mjcf_bundle.cc derive/cli/mujoco_mapping.cc"
    libraries=(-lyaml-cpp -lginac -lcln -lmujoco)
    corpus=fuzz/corpus_mjcf
    options=(-max_len=4096 -dict=fuzz/mjcf.dict)
    ;;
  *) echo "fuzz: unknown target '$target' (spec, merge, mjcf)" >&2; exit 1 ;;
esac
mkdir -p "$out" fuzz/findings "$out/corpus_$target"
flags=(-std=c++17 -O1 -g -fno-sanitize-recover=undefined -Iderive -Ibuild/derive -Iruntime/include -isystem /usr/include/eigen3)

if [ "${FUZZ_BUILD:-1}" != 0 ]; then
  for s in $sources; do
    o="$out/$(basename "${s%.cc}").o"
    # Rebuild only what changed (its source or any header newer than the object).
    if [ -f "$o" ] && [ ! "$s" -nt "$o" ] &&
      [ -z "$(find derive runtime build/derive -name '*.h' -newer "$o" | head -1)" ]; then
      continue
    fi
    echo "$s"
  done | xargs -r -P "${FUZZ_JOBS:-2}" -I{} sh -c \
    'o='"$out"'/$(basename {} .cc).o; clang++ "$@" -fsanitize=fuzzer-no-link,address,undefined -c {} -o "$o"' sh "${flags[@]}"
  objects=()
  for s in $sources; do objects+=("$out/$(basename "${s%.cc}").o"); done
  clang++ "${flags[@]}" -fsanitize=fuzzer,address,undefined "fuzz/${target}_fuzzer.cc" "${objects[@]}" \
    "${libraries[@]}" -o "$out/${target}_fuzzer"
fi
cp "$corpus"/* "$out/corpus_$target/"
# CLN's static tables outlive the process by design; they are not findings.
export LSAN_OPTIONS=suppressions=$PWD/scripts/lsan.supp:print_suppressions=0
"$out/${target}_fuzzer" "$out/corpus_$target" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 \
  -artifact_prefix=fuzz/findings/ -print_final_stats=1 "${options[@]}" "$@"
