#!/bin/bash
# signature.sh CXX NATIVE: what decides the last bits of a build's results:
# the compiler and its version, and with NATIVE=ON the CPU type that
# -march=native resolves to.
set -euo pipefail
cxx=$1 native=$2
echo "compiler: $("$cxx" --version | head -1)"
if [ "$native" = ON ]; then
  echo "march: $("$cxx" -march=native -Q --help=target 2>/dev/null | awk '$1 == "-march=" {print $2; exit}')"
else
  echo "march: (generic)"
fi
