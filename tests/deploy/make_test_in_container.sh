#!/usr/bin/env bash
# Runs the README's set-up and test command in a fresh debian:bookworm container with the container's
# default 64 MB /dev/shm, as a new user would: the committed tree (git archive HEAD), as root, with make
# (debootstrap's minbase lacks it; the README's commands need it),
# --privileged for the tests that make network namespaces; tests/deploy is skipped there
# (DAISY_DEPLOY_TEST=skip: podman would have to run nested). Removes the container and, when it made it, the base image.
#   tests/deploy/make_test_in_container.sh [COMMAND]     (default: CI=true bash .ci/run)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
command="${1:-CI=true bash .ci/run}"
conf=$(mktemp /tmp/daisy-containers-XXXXXX.conf)
printf '[containers]\ndefault_ulimits = []\n[engine]\ncgroup_manager = "cgroupfs"\nruntime = "runc"\n' >"$conf"
export CONTAINERS_CONF="$conf"
made=$("$here/make_base_image.sh")
name="daisy-make-test-$$"
cleanup() {
  podman rm -f "$name" >/dev/null 2>&1 || true
  [ "$made" != made ] || podman rmi -f docker.io/library/debian:bookworm >/dev/null 2>&1 || true
  rm -f "$conf"
}
trap cleanup EXIT
git -C "$source_dir" archive --format=tar HEAD |
  podman run -i --name "$name" --privileged -e DAISY_DEPLOY_TEST=skip docker.io/library/debian:bookworm \
    bash -c "mkdir -p /work/daisy && tar -x -C /work/daisy && cd /work/daisy && df -h /dev/shm &&
             apt-get update -qq && apt-get install -y -qq --no-install-recommends make >/dev/null && $command"
