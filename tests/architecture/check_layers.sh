#!/usr/bin/env bash
# The stages of derive/ depend one way (docs/architecture.md): a folder includes only its own
# headers and those of the folders before it, and no source file passes 500 lines. Prints each
# violation; exits 1 if there is one.
set -uo pipefail
derive=${1:?usage: check_layers.sh DERIVE_DIR}
layers=(symbolic spec model method codegen report pipeline cli)
violations=0
for i in "${!layers[@]}"; do
  layer=${layers[$i]}
  allowed=" ${layers[*]:0:$((i + 1))} "
  [[ $layer == spec ]] && allowed=" spec "                       # the spec stands alone
  [[ $layer == symbolic ]] && allowed=" symbolic "
  while IFS=: read -r file line include; do
    used=$(sed -E 's/.*#include "([a-z_]+)\/.*/\1/' <<<"$include")
    if [[ $allowed != *" $used "* ]]; then
      echo "$file:$line: $layer/ includes $used/ ($include)"
      violations=$((violations + 1))
    fi
  done < <(grep -n '#include "[a-z_]*/' "$derive/$layer"/*.h "$derive/$layer"/*.cc 2>/dev/null)
done
bash "$(dirname "$0")/check_file_sizes.sh" "$derive" || violations=$((violations + 1))
echo "layers: ${#layers[@]}, violations: $violations"
[[ $violations -eq 0 ]]
