#!/usr/bin/env bash
# Every public header under include/, compiled alone by clang++ with -Weverything -Werror, minus
# the warnings below (each with its reason). Eigen is included as a system header (-isystem):
# its own warnings are not ours. Runs MRFLUID_JOBS compilers at once (default: the core count).
#
#   bash .ci/clang_weverything.sh            (from anywhere; CLANGXX=clang++-14 to pick one)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

disabled=(
  # C++20 library: these flag every use of C++11..20 features (auto, constexpr, designated
  # initialisers, ...) as incompatible with C++98.
  -Wno-c++98-compat -Wno-c++98-compat-pedantic
  # Informational: reports each struct whose members leave alignment padding. Members are
  # ordered for reading (units and meaning together), not for size; none is in a hot array
  # where the bytes would matter more than the clarity.
  -Wno-padded
  # The exception classes (core/error.hpp, io/files.hpp) have virtual functions and are defined
  # in headers: a header-only library has no translation unit to anchor their vtables in, so
  # every includer emits a copy. That is inherent to header-only, and harmless.
  -Wno-weak-vtables
)
clangxx=${CLANGXX:-clang++}
jobs=${MRFLUID_JOBS:-$(nproc 2>/dev/null || echo 2)}
eigen=${EIGEN_INCLUDE:-/usr/include/eigen3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

mapfile -t headers < <(cd include && find . -name '*.hpp' | sed 's|^\./||' | sort)
for h in "${headers[@]}"; do
  printf '#include <%s>\n#include <%s>  // the include guard holds\n' "$h" "$h" >"$work/$(echo "$h" | tr '/.' '__').cpp"
done
echo "[weverything] $clangxx: ${#headers[@]} headers, $jobs at a time, -Weverything -Werror ${disabled[*]}"
status=0
printf '%s\n' "$work"/*.cpp | xargs -P "$jobs" -I{} sh -c \
  '"$0" -std=c++20 -fsyntax-only -Weverything -Werror "$@" -I include -isystem "'"$eigen"'" {} >{}.log 2>&1 || echo {}' \
  "$clangxx" "${disabled[@]}" >"$work/failed.txt" || true
if [[ -s "$work/failed.txt" ]]; then
  while read -r unit; do
    echo "---- $(head -1 "$unit" | sed 's/#include <\(.*\)>/\1/'):"
    cat "$unit.log"
  done <"$work/failed.txt"
  echo "[weverything] $(wc -l <"$work/failed.txt") of ${#headers[@]} headers warn" >&2
  status=1
else
  echo "[weverything] all ${#headers[@]} headers are clean"
fi
exit $status
