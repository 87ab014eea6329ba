#!/usr/bin/env bash
# Install the system packages the build needs, only when they are missing (idempotent, quiet on
# success). hdf5-metno-sys probes pkg-config for "hdf5"; Debian's libhdf5-dev provides
# hdf5-serial.pc and, through the alternatives system, hdf5.pc.
# `ensure-system.sh ffmpeg` also installs ffmpeg (MP4 output of analysis/replay.py), only then.
set -euo pipefail

need=()
command -v pkg-config >/dev/null 2>&1 || need+=(pkg-config)
if ! command -v pkg-config >/dev/null 2>&1 || ! pkg-config --exists hdf5; then
    need+=(libhdf5-dev)
fi
for extra in "$@"; do
    case "$extra" in
        ffmpeg) command -v ffmpeg >/dev/null 2>&1 || need+=(ffmpeg) ;;
        *) echo "ensure-system: unknown extra '$extra' (known: ffmpeg)" >&2; exit 2 ;;
    esac
done
[ ${#need[@]} -eq 0 ] && exit 0

if [ "$(id -u)" -eq 0 ]; then SUDO=(); else SUDO=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ! { "${SUDO[@]}" apt-get update -q && "${SUDO[@]}" apt-get install -y -q --no-install-recommends "${need[@]}"; } >"$log" 2>&1; then
    cat "$log" >&2
    echo "ensure-system: installing ${need[*]} failed" >&2
    exit 1
fi
if ! pkg-config --exists hdf5; then
    echo "ensure-system: libhdf5-dev installed but pkg-config still finds no 'hdf5'" >&2
    pkg-config --list-all | grep -i hdf5 >&2 || true
    exit 1
fi
