#!/usr/bin/env bash
# Collects what the runtime image holds: daisy's executables (debug info stripped) into DEST/bin and the
# shared libraries they load (their ldd closure, C library excluded: the base image has it) into DEST/lib.
# Used by the image's build stage and by tests/deploy (image from executables built on the host).
#   docker/collect-runtime.sh BIN_DIR DEST
set -euo pipefail
bin_dir="$1"
dest="$2"
executables=(daisy daisy-sim daisy-camera daisy-feature daisy-homography daisy-fusion daisy-servo)
mkdir -p "$dest/bin" "$dest/lib"
for exe in "${executables[@]}"; do
  [ -x "$bin_dir/$exe" ] || { echo "collect-runtime: $bin_dir/$exe is missing" >&2; exit 1; }
  strip --strip-debug -o "$dest/bin/$exe" "$bin_dir/$exe"
done
# ldd prints "name => path (address)"; glibc's own libraries stay those of the base image.
ldd "${executables[@]/#/$bin_dir/}" | awk '$2 == "=>" && $3 ~ /^\// { print $3 }' | sort -u |
  grep -Ev '/(libc|libm|libdl|libpthread|librt|libresolv|ld-linux[^/]*)\.so' |
  while read -r lib; do cp -L "$lib" "$dest/lib/"; done
missing=$(ldd "${executables[@]/#/$bin_dir/}" | grep 'not found' || true)
[ -z "$missing" ] || { echo "collect-runtime: unresolved libraries: $missing" >&2; exit 1; }
echo "collect-runtime: ${#executables[@]} executables, $(ls "$dest/lib" | wc -l) libraries, $(du -sh "$dest" | cut -f1)"
