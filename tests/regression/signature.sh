#!/bin/bash
# signature.sh CXX NATIVE BUILD_TYPE CGAL: what decides a build's results
# to the last bit: the compiler and its version, with NATIVE=ON the CPU type
# that -march=native resolves to, the build type (its optimisation), and
# whether CGAL is there (the profiles' Laguerre volumes).
set -euo pipefail
cxx=$1 native=$2 build_type=$3 cgal=$4
echo "compiler: $("$cxx" --version | head -1)"
echo "build type: $build_type; CGAL: $cgal"
if [ "$native" = ON ]; then
  echo "march: $("$cxx" -march=native -Q --help=target 2>/dev/null | awk '$1 == "-march=" {print $2; exit}')"
else
  echo "march: (generic)"
fi
