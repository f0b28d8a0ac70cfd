#!/usr/bin/env bash
# A compiler launcher that logs the wall seconds of every compile (and link)
# to $COMPILE_TIME_LOG (default /tmp/dynkern-compile-times.log), one line
# "<seconds> <output file>", for finding where a build's time goes
# (docs/performance.md, "CI time"):
#
#   cmake -S . -B build-t -DCMAKE_BUILD_TYPE=Release \
#     -DCMAKE_CXX_COMPILER_LAUNCHER="$PWD/scripts/compile-time-launcher.sh"
#   cmake --build build-t -j2 && sort -rn /tmp/dynkern-compile-times.log | head
#
# It may be chained before ccache: -DCMAKE_CXX_COMPILER_LAUNCHER="...launcher.sh;ccache".
start=$(date +%s.%N)
"$@"
status=$?
end=$(date +%s.%N)
out=""
prev=""
for arg in "$@"; do
  if [ "$prev" = "-o" ]; then out=$arg; fi
  prev=$arg
done
awk -v s="$start" -v e="$end" -v o="$out" 'BEGIN { printf "%.3f %s\n", e - s, o }' >> "${COMPILE_TIME_LOG:-/tmp/dynkern-compile-times.log}"
exit $status
