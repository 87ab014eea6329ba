#!/usr/bin/env bash
# Build the self-contained release wheel of the Python package `spikenav` (issue 34): HDF5 and
# zlib compiled from source and linked statically into spikenav/_native (the bindings crate's
# cargo feature `static-hdf5` → hdf5-metno's `static` + `zlib`), repaired and checked by
# auditwheel as a manylinux wheel, so it installs with pip on a glibc Linux x86-64 machine that
# has no Rust toolchain and no libhdf5 (only Python >= 3.11; h5py and numpy come from PyPI).
# Output: target/wheel/dist/spikenav-VERSION-cp311-abi3-manylinux_*.whl, then the summary of
# `auditwheel show` and the shared libraries the extension needs (`ldd`).
#
# Why a separate path: the development build (scripts/ensure-venv.sh, which the tests use)
# links Debian's libhdf5 and must not compile HDF5 (the suite's time budget). This script uses
# its own CARGO_TARGET_DIR (target/wheel/cargo) so target/release is never invalidated, and its
# own throwaway venv (target/wheel/venv: maturin + auditwheel). Not part of scripts/test.sh;
# the script is its own check: it fails when auditwheel finds an external libhdf5 / libz or a
# platform tag other than manylinux.
# Needs: cargo, a C compiler, python3 with venv; CMake and patchelf come from PyPI into the
# build venv (bookworm's are too old for HDF5's sources and for auditwheel).
# First run ≈ 10–15 min on 2 cores (HDF5's C sources + the core in release); later runs reuse
# target/wheel/cargo. PLAT overrides the manylinux tag (default: the oldest that auditwheel
# finds the extension compatible with, given the glibc symbols it uses).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
out="$root/target/wheel"
venv="$out/venv"
say() { echo "build-wheel: $*" >&2; }

if [ ! -x "$venv/bin/auditwheel" ]; then
    say "creating the build venv $venv (maturin, auditwheel, cmake, patchelf)"
    python3 -m venv "$venv"
    # HDF5 2.x needs CMake >= 3.26 and auditwheel repair patchelf >= 0.14.5; Debian bookworm
    # has 3.25 and 0.14.3, so both come from their PyPI wheels.
    "$venv/bin/pip" install -q --disable-pip-version-check "maturin==1.16.0" "auditwheel==6.*" \
        "cmake>=3.26,<4" "patchelf>=0.17" >&2
fi
# The venv's cmake (run by hdf5-metno-src's build script) and patchelf (by auditwheel) first.
export PATH="$venv/bin:$PATH"

say "maturin build --features static-hdf5 (CARGO_TARGET_DIR=$out/cargo)"
rm -rf "$out/raw" "$out/dist"
# pyproject.toml's `compatibility = "linux"` / `auditwheel = "skip"` are the dev build's; here
# the raw wheel is built the same way and auditwheel (below) repairs and tags it. `--strip`:
# no symbols or debug info (the release profile keeps line tables: 18 MB → the size below).
CARGO_TARGET_DIR="$out/cargo" "$venv/bin/maturin" build --release --features static-hdf5 \
    --strip --compatibility linux --auditwheel skip -o "$out/raw" >&2
raw=$(ls "$out"/raw/spikenav-*.whl)

show=$("$venv/bin/auditwheel" show "$raw")
echo "$show" >&2
plat=${PLAT:-$(echo "$show" | grep -o -E 'manylinux_[0-9]+_[0-9]+_x86_64' | head -n 1)}
[ -n "$plat" ] || { say "auditwheel found no manylinux tag for $raw"; exit 1; }
say "auditwheel repair --plat $plat"
"$venv/bin/auditwheel" repair --plat "$plat" -w "$out/dist" "$raw" >&2
wheel=$(ls "$out"/dist/spikenav-*manylinux*.whl)

# The check: the repaired wheel's extension needs no HDF5 or zlib from the system, and
# auditwheel vendored nothing (no spikenav.libs/): everything is inside _native.
so_dir=$(mktemp -d)
trap 'rm -rf "$so_dir"' EXIT
(cd "$so_dir" && python3 -m zipfile -e "$wheel" .)
so=$(ls "$so_dir"/spikenav/_native*.so)
if ldd "$so" | grep -E -i 'hdf5|libz\.' >&2; then
    say "FAIL: the extension still links a system HDF5 / zlib"; exit 1
fi
if [ -d "$so_dir/spikenav.libs" ]; then
    say "FAIL: auditwheel vendored libraries: $(ls "$so_dir/spikenav.libs")"; exit 1
fi
echo "== $wheel ($(du -h "$wheel" | cut -f1))"
"$venv/bin/auditwheel" show "$wheel"
echo "== ldd spikenav/_native (the extension's shared libraries)"
ldd "$so"
