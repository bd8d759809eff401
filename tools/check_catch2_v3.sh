#!/usr/bin/env bash
# Builds and runs gallop's test suite against Catch2 v3, from its amalgamated single
# header and source (extras/catch_amalgamated.{hpp,cpp} of a Catch2 3.x checkout), for a
# machine whose Debian ships only Catch2 v2 (Debian 12). Debian 13's catch2 3.x package
# is found by CMake itself (find_package(Catch2 3), tests/catch_compat.hpp); this script
# checks the same sources without it.
#
#   tools/check_catch2_v3.sh CATCH2_SOURCE_DIR [WORK_DIR]
#
# Needs the Release build in build/ (tools/setup.sh) for the gallop libraries.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
src="${1:?usage: tools/check_catch2_v3.sh CATCH2_SOURCE_DIR [WORK_DIR]}"
work="${2:-$(mktemp -d)}"
for f in catch_amalgamated.hpp catch_amalgamated.cpp; do
  [ -f "$src/extras/$f" ] || { echo "check_catch2_v3: $src/extras/$f: not found (a Catch2 v3 checkout?)" >&2; exit 2; }
done
[ -f "$root/build/libgallop_bench.a" ] || { echo "check_catch2_v3: build/ has no gallop libraries (run tools/setup.sh)" >&2; exit 2; }
mkdir -p "$work/catch2" "$work/obj"
cp "$src/extras/catch_amalgamated.hpp" "$work/catch2/"
for h in catch_all catch_session; do echo '#include "catch_amalgamated.hpp"' > "$work/catch2/$h.hpp"; done
inc=(-I"$work" -I"$work/catch2" -I"$root/tests" -I/usr/include/eigen3)
for l in design beam motion engine analysis sweep bench; do inc+=(-I"$root/build/layers/$l"); done
defs=(-DGALLOP_CATCH2_V3 -DGALLOP_BINARY="\"$root/build/gallop\"" -DGALLOP_SOURCE_DIR="\"$root\"")
g++ -std=c++20 -O1 -DCATCH_AMALGAMATED_CUSTOM_MAIN -I"$work/catch2" -c "$src/extras/catch_amalgamated.cpp" -o "$work/obj/catch_amalgamated.o"
for f in "$root"/tests/*.cpp; do
  g++ -std=c++20 -O1 "${defs[@]}" "${inc[@]}" -c "$f" -o "$work/obj/$(basename "$f" .cpp).o"
done
libs=()
for l in bench sweep analysis engine motion beam design; do libs+=("$root/build/libgallop_$l.a"); done
g++ "$work"/obj/*.o "${libs[@]}" -ltomlplusplus -ltbb -o "$work/gallop_tests_v3"
cd "$root/build" && "$work/gallop_tests_v3"
