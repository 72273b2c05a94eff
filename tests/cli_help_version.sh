#!/bin/sh
# Every executable of the project (tools, benchmarks, checks) answers --help
# and --version with exit code 0, the version line starting with its name
# (issue #17). Arguments: the source folder, then the built programs. Every
# add_executable of the source tree that is not a test binary (test_*,
# verify_*) must be among them, so that a new program cannot slip past.
set -u
src=$1
shift
status=0
for exe in "$@"; do
  name=$(basename "$exe")
  if ! "$exe" --help >/dev/null 2>&1; then echo "$name: --help did not exit 0"; status=1; fi
  v=$("$exe" --version 2>&1)
  if [ $? -ne 0 ]; then echo "$name: --version did not exit 0"; status=1; fi
  case "$v" in "$name "*) ;; *) echo "$name: --version printed '$v'"; status=1 ;; esac
done
for t in $(grep -rhoE 'add_executable\([a-z_0-9]+' --include=CMakeLists.txt "$src" | sed 's/add_executable(//' | sort -u); do
  case "$t" in test_* | verify_*) continue ;; esac
  found=0
  for exe in "$@"; do [ "$(basename "$exe")" = "$t" ] && found=1; done
  # a program built only with an optional dependency (bench_partition: METIS) may be absent
  allow=" ${ALLOW_ABSENT:-} "
  case "$allow" in *" $t "*) [ $found -eq 0 ] && continue ;; esac
  [ $found -eq 1 ] || { echo "$t: built by the project but not checked (add it to tests/CMakeLists.txt)"; status=1; }
done
[ $status -eq 0 ] && echo "$# programs answer --help and --version"
exit $status
