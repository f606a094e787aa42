#!/usr/bin/env bash
# Builds the libFuzzer target (Debian clang, -fsanitize=fuzzer,address,undefined) and runs it
# for SECONDS (default 600) on the committed corpus; findings go to fuzz/findings/.
# A crash found becomes a regression test in tests/test_mutations.cc or tests/test_cli.cc.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
command -v clang++ >/dev/null || { echo "fuzz: needs clang (apt-get install -y clang)" >&2; exit 1; }
[ -f build/derive/version.h ] || scripts/setup.sh >/dev/null
out=build/fuzz
mkdir -p "$out" fuzz/findings "$out/corpus"
sources="canonical_order code_block derivation derivation_report design emit_controller expression_parser model pipeline spec total_derivative"
objects=()
for s in $sources; do
  clang++ -std=c++17 -O1 -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined \
    -Iderive -Ibuild/derive -Iruntime/include -isystem /usr/include/eigen3 -c "derive/$s.cc" -o "$out/$s.o" &
  objects+=("$out/$s.o")
done
wait
clang++ -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -Iderive -Ibuild/derive -Iruntime/include -isystem /usr/include/eigen3 fuzz/spec_fuzzer.cc "${objects[@]}" \
  -lyaml-cpp -lginac -lcln -o "$out/spec_fuzzer"
cp fuzz/corpus/* "$out/corpus/"
# CLN's static tables outlive the process by design; they are not findings.
export LSAN_OPTIONS=suppressions=$PWD/scripts/lsan.supp:print_suppressions=0
"$out/spec_fuzzer" "$out/corpus" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 -max_len=4096 \
  -artifact_prefix=fuzz/findings/ -print_final_stats=1
