#!/usr/bin/env bash
# Every component of the installed package links alone: for each module m, a
# consumer that asks for that one component (find_package(splitloop
# COMPONENTS m), and pkg-config splitloop-m), includes every header of
# include/splitloop/m/ and links the whole of libsplitloop_m.a
# (--whole-archive), so that a symbol the module uses from a module it does
# not declare is an undefined reference here, not in a user's build.
#
#   tests/package/components.sh BUILD_DIR    (CTest: house.components)
set -euo pipefail
build=$(cd "${1:?usage: components.sh BUILD_DIR}" && pwd)
work=$(mktemp -d /tmp/splitloop-components.XXXXXX)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >"$work/install.log" 2>&1 || { cat "$work/install.log"; exit 1; }

modules=$(sed -n 's/^set(_splitloop_components \(.*\))$/\1/p' "$prefix/lib/cmake/splitloop/splitloopComponents.cmake" | tr ';' ' ')
[ -n "$modules" ] || { echo "components: no component list in splitloopComponents.cmake"; exit 1; }
project=$work/consumers
mkdir -p "$project"
{
  echo "cmake_minimum_required(VERSION 3.25)"
  echo "project(splitloop_consumers CXX)"
  echo "set(CMAKE_CXX_STANDARD 20)"
} >"$project/CMakeLists.txt"
count=0
for m in $modules; do
  [ "$m" = splitloop ] && continue  # everything: examples/ and scripts/examples use it
  mkdir -p "$project/$m"
  {
    for h in "$prefix"/include/splitloop/"$m"/*.hpp; do echo "#include <splitloop/$m/$(basename "$h")>"; done
    echo "int main() { return 0; }"
  } >"$project/$m/main.cpp"
  cat >"$project/$m/CMakeLists.txt" <<CMAKE
find_package(splitloop CONFIG REQUIRED COMPONENTS $m)
add_executable(consumer_$m main.cpp)
get_target_property(kind splitloop::$m TYPE)
if(kind STREQUAL "INTERFACE_LIBRARY")  # header-only (core, robot)
  target_link_libraries(consumer_$m PRIVATE splitloop::$m)
else()
  target_link_libraries(consumer_$m PRIVATE "\$<LINK_LIBRARY:WHOLE_ARCHIVE,splitloop::$m>")
endif()
CMAKE
  echo "add_subdirectory($m)" >>"$project/CMakeLists.txt"
  count=$((count + 1))
done
cmake -S "$project" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
if ! cmake --build "$work/build" -- -k 0 >"$work/build.log" 2>&1; then
  grep -E "error|undefined reference|FAILED" "$work/build.log" | head -40
  echo "components: a component does not link alone (the lines above name it)"
  exit 1
fi
echo "components: $count components each built alone with find_package(splitloop COMPONENTS <m>), whole archive linked"

# the same through pkg-config
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
for m in $modules; do
  [ "$m" = splitloop ] && continue
  pc=splitloop-$m
  pkg-config --exists "$pc" || { echo "components: no $pc.pc installed"; exit 1; }
  archive=()
  [ -f "$prefix/lib/libsplitloop_$m.a" ] && archive=(-Wl,--whole-archive "$prefix/lib/libsplitloop_$m.a" -Wl,--no-whole-archive)
  # shellcheck disable=SC2046
  if ! g++ -std=c++20 -O0 -o "$work/pc_$m" "$project/$m/main.cpp" $(pkg-config --cflags "$pc") \
      "${archive[@]}" $(pkg-config --libs "$pc") >"$work/pc_$m.log" 2>&1; then
    grep -E "error|undefined reference" "$work/pc_$m.log" | head -20
    echo "components: $pc.pc does not link libsplitloop_$m.a alone"
    exit 1
  fi
done
echo "components: $count components each linked alone with pkg-config --cflags --libs splitloop-<m>"
