#!/usr/bin/env bash
# No source file under the given folders passes 500 lines: a file holds one role
# (docs/architecture.md). Prints each that does; exits 1 if there is one.
set -uo pipefail
oversized=0
while read -r lines file; do
  [[ $file == total ]] && continue
  if (( lines > 500 )); then
    echo "$file: $lines lines, more than 500"
    oversized=$((oversized + 1))
  fi
done < <(find "$@" -name '*.cc' -o -name '*.h' | xargs wc -l)
echo "files over 500 lines: $oversized"
[[ $oversized -eq 0 ]]
