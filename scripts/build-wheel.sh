#!/usr/bin/env bash
# Build the self-contained release wheel of the Python package `spikenav` (issue 34): HDF5 and
# zlib compiled from source and linked statically into spikenav/_native (the bindings crate's
# cargo feature `static-hdf5` → hdf5-metno's `static` + `zlib`), repaired and checked by
# auditwheel as a manylinux wheel, so it installs with pip on a glibc Linux x86-64 machine that
# has no Rust toolchain and no libhdf5 (only Python >= 3.11; h5py and numpy come from PyPI).
# Output: target/wheel/dist/spikenav-VERSION-cp311-abi3-manylinux_*.whl, then the summary of
# `auditwheel show` and the shared libraries the extension needs (`ldd`).
#
# How: maturin links with zig (`--zig`, the `ziglang` wheel from PyPI) against glibc 2.28's
# symbol versions, so the wheel is manylinux_2_28 (RHEL/Alma/Rocky 8+, Debian 10+, Ubuntu
# 18.10+) although this machine has glibc 2.36; zig's compiler-rt replaces libgcc_s. HDF5's
# CMake build goes through the same zig compiler (maturin's toolchain file). ZIG=0 links with
# the system's cc instead: then the glibc symbols make it manylinux_2_35.
# Why a separate path: the development build (scripts/ensure-venv.sh, which the tests use)
# links Debian's libhdf5 and must not compile HDF5 (the suite's time budget). This script uses
# its own CARGO_TARGET_DIR (target/wheel/zig, or target/wheel/cargo with ZIG=0) so
# target/release is never invalidated, and its own throwaway venv (target/wheel/venv: maturin,
# auditwheel, ziglang, CMake, patchelf). Not part of scripts/test.sh; the script is its own
# check: it fails when the extension links a system libhdf5 / libz, when auditwheel vendors a
# library or finds no manylinux tag. scripts/test-wheel-clean.sh installs the wheel in a clean
# chroot and times it.
# Needs: cargo (with the x86_64-unknown-linux-gnu target), a C compiler for ZIG=0, python3
# with venv; CMake >= 3.26 and patchelf >= 0.14.5 come from PyPI into the build venv
# (bookworm's 3.25 and 0.14.3 are too old for HDF5's sources and for auditwheel).
# First run ≈ 12 min on 2 loaded cores (HDF5's C sources + the core in release); later runs
# reuse the target folder (seconds). PLAT overrides the manylinux tag (default: the oldest that
# auditwheel finds the extension compatible with).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
out="$root/target/wheel"
venv="$out/venv"
say() { echo "build-wheel: $*" >&2; }

tools=("maturin==1.16.0" "auditwheel==6.*" "ziglang==0.15.*" "cmake>=3.26,<4" "patchelf>=0.17")
if [ "$(cat "$venv/.tools" 2>/dev/null)" != "${tools[*]}" ]; then
    say "creating the build venv $venv (${tools[*]})"
    [ -x "$venv/bin/python" ] || python3 -m venv "$venv"
    "$venv/bin/pip" install -q --disable-pip-version-check "${tools[@]}" >&2
    echo "${tools[*]}" > "$venv/.tools"
fi
# The venv's cmake (run by hdf5-metno-src's build script) and patchelf (by auditwheel) first.
export PATH="$venv/bin:$PATH"

if [ "${ZIG:-1}" = 0 ]; then
    target_dir="$out/cargo" link=(--compatibility linux)
else
    target_dir="$out/zig" link=(--zig --target x86_64-unknown-linux-gnu --compatibility manylinux_2_28)
fi
say "maturin build --features static-hdf5 ${link[*]} (CARGO_TARGET_DIR=$target_dir)"
rm -rf "$out/raw" "$out/dist"
# pyproject.toml's `compatibility = "linux"` / `auditwheel = "skip"` are the dev build's; here
# auditwheel (below) checks, repairs and tags the raw wheel. `--strip`: no symbols or debug
# info (the release profile keeps line tables: the wheel goes from 18 MB to 3.6 MB).
CARGO_TARGET_DIR="$target_dir" "$venv/bin/maturin" build --release --features static-hdf5 --strip \
    "${link[@]}" --auditwheel skip -o "$out/raw" >&2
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
