#!/usr/bin/env bash
# Makes docker.io/library/debian:bookworm without a registry: debootstrap's minbase from Debian's
# archive, imported into podman. Does nothing when the image exists. Prints "made" when it made it, so
# that the caller can remove it afterwards. Uses $CONTAINERS_CONF if set.
#   tests/deploy/make_base_image.sh
set -euo pipefail
image=docker.io/library/debian:bookworm
if podman image exists "$image"; then exit 0; fi
rootfs=$(mktemp -d /tmp/daisy-rootfs-XXXXXX)
trap 'rm -rf "$rootfs"' EXIT
debootstrap --variant=minbase bookworm "$rootfs" >/dev/null
tar -C "$rootfs" -c . | podman import - "$image" >/dev/null
echo made
