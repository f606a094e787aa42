#!/usr/bin/env bash
# The runtime's folders depend one way (docs/architecture.md): a file under include/hofa/<role>/
# or src/<role>/ includes only the headers of its own role and of the roles before it, and no
# source file passes 500 lines. Prints each violation; exits 1 if there is one.
set -uo pipefail
runtime=${1:?usage: check_runtime_layers.sh RUNTIME_DIR}
layers=(base numerics law control simulation plants reports sweeps)
violations=0
for i in "${!layers[@]}"; do
  layer=${layers[$i]}
  allowed=" ${layers[*]:0:$((i + 1))} "
  while IFS=: read -r file line include; do
    used=$(sed -E 's/.*#include "(hofa\/)?(\.\.\/)?([a-z_]+)\/.*/\3/' <<<"$include")
    if [[ $allowed != *" $used "* ]]; then
      echo "$file:$line: $layer/ includes $used/ ($include)"
      violations=$((violations + 1))
    fi
  done < <(grep -n '#include "\(hofa/\|\.\./\)[a-z_]*/' "$runtime/include/hofa/$layer"/*.h "$runtime/src/$layer"/*.cc \
             "$runtime/src/$layer"/*.h 2>/dev/null)
done
# Inside the roles, headers are named by their role: a forwarding name would hide an arrow.
while IFS=: read -r file line include; do
  echo "$file:$line: names an installed forwarding header ($include); name hofa/<role>/ instead"
  violations=$((violations + 1))
done < <(grep -nE '#include [<"]hofa/[a-z_0-9]+\.h[>"]' "$runtime"/include/hofa/*/*.h "$runtime"/src/*/*.cc "$runtime"/src/*/*.h 2>/dev/null)
# Every header lies in a role's folder; include/hofa/<name>.h only forwards to it.
for header in "$runtime"/include/hofa/*.h; do
  name=$(basename "$header")
  if ! grep -q "^#include \"hofa/[a-z_]*/$name\"$" "$header" || [[ $(grep -c '^#include' "$header") -ne 1 ]]; then
    echo "$header: an installed name that does not forward to hofa/<role>/$name"
    violations=$((violations + 1))
  fi
done
bash "$(dirname "$0")/check_file_sizes.sh" "$runtime" || violations=$((violations + 1))
echo "layers: ${#layers[@]}, violations: $violations"
[[ $violations -eq 0 ]]
