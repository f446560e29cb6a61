#!/usr/bin/env bash
# cmake/DaisyDdsFree.cmake: a project whose core links the transport (directly or through another
# library) fails to configure, naming the chain; the same project without that link configures.
set -euo pipefail
module_dir="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

project() {  # $1: folder, $2: what daisy_core links
  mkdir -p "$1"
  cat > "$1/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.25)
project(dds_free_check LANGUAGES NONE)
list(APPEND CMAKE_MODULE_PATH "$module_dir")
include(DaisyDdsFree)
add_library(daisy_transport INTERFACE)
add_library(daisy_geometry INTERFACE)
add_library(daisy_middle INTERFACE)
target_link_libraries(daisy_middle INTERFACE $2)
add_library(daisy_core INTERFACE)
target_link_libraries(daisy_core INTERFACE daisy_middle daisy_geometry)
daisy_forbid_dds(daisy_core)
daisy_check_all_dds_free()
CMAKE
}

project "$work/bad" daisy_transport
if cmake -S "$work/bad" -B "$work/bad/build" > "$work/bad.log" 2>&1; then
  echo "FAIL: a core linking daisy_transport through daisy_middle configured"; exit 1
fi
grep -q "daisy_core -> daisy_middle -> daisy_transport" "$work/bad.log" || { echo "FAIL: no chain named"; cat "$work/bad.log"; exit 1; }
project "$work/good" daisy_geometry
cmake -S "$work/good" -B "$work/good/build" > "$work/good.log" 2>&1 || { echo "FAIL: a DDS-free core did not configure"; cat "$work/good.log"; exit 1; }
echo "dds-free check: a core linking the transport fails to configure, one that does not configures"
