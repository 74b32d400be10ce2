#!/usr/bin/env bash
# Build benches/ceres_bal.cc (the Ceres Solver 2.1 BAL driver) into DIR/ceres_bal, once, against
# Debian's libceres-dev. Used by bal_vs_ceres.sh and bal_scaling.sh.
#
# usage: benches/build_ceres_bal.sh DIR [JOBS]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$1"
threads="${2:-2}"
mkdir -p "$build"
if [ ! -f /usr/include/ceres/ceres.h ]; then
  echo "libceres-dev is not installed: apt-get update && apt-get install -y libceres-dev" >&2
  exit 1
fi

# Build the Ceres driver: pkg-config when Ceres ships a .pc file, else a tiny CMake project
# (Debian's libceres-dev ships CMake config files only).
if [ ! -x "$build/ceres_bal" ] || [ "$here/ceres_bal.cc" -nt "$build/ceres_bal" ]; then
  if pkg-config --exists ceres 2>/dev/null; then
    g++ -O3 -DNDEBUG -std=c++17 "$here/ceres_bal.cc" -o "$build/ceres_bal" $(pkg-config --cflags --libs ceres)
  else
    cat > "$build/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.16)
project(ceres_bal CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_BUILD_TYPE Release)
find_package(Ceres REQUIRED)
add_executable(ceres_bal "$here/ceres_bal.cc")
target_link_libraries(ceres_bal Ceres::ceres)
CMAKE
    cmake -S "$build" -B "$build/cmake" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build "$build/cmake" -j "$threads" >/dev/null
    cp "$build/cmake/ceres_bal" "$build/ceres_bal"
  fi
fi

