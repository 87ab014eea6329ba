#!/usr/bin/env bash
# Install the release wheel (scripts/build-wheel.sh) on a machine state without Rust, a C
# compiler or libhdf5: a clean Debian bookworm chroot (debootstrap --variant=minbase, then
# python3 + python3-venv only), a new venv there, `pip install WHEEL[notebook]` with
# --only-binary (nothing may compile), then time: import + load_model("spiking") + a 50-trial
# run (+ save, read back with h5py), `spikenav --help`, a `spikenav run`, and executing
# examples/quickstart.ipynb from a folder that is not the repository. One "TIME …" line per step.
#   scripts/test-wheel-clean.sh [WHEEL]   (default: the newest target/wheel/dist/*.whl)
# As root (debootstrap, chroot, mounts). CLEAN=DIR sets the chroot (default /tmp/spikenav-clean;
# made once, ≈ 1 min, reused; `rm -rf` it for a new one). The chroot gets the host's CA bundle
# so pip inside it trusts the package index as the host does. The pip cache is emptied first,
# so the install time includes the downloads. Last, the run file written inside the chroot is
# compared with one from the development build (target/release/spikenav, when present): same
# datasets, provenance aside (`compare-summaries --ignore-provenance`).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
wheel=${1:-$(ls -t "$root"/target/wheel/dist/spikenav-*manylinux*.whl | head -n 1)}
clean=${CLEAN:-/tmp/spikenav-clean}
say() { echo "test-wheel-clean: $*" >&2; }

if [ ! -x "$clean/usr/bin/python3" ]; then
    command -v debootstrap >/dev/null || apt-get install -y -q debootstrap >&2
    say "debootstrap --variant=minbase bookworm $clean"
    debootstrap --variant=minbase bookworm "$clean" http://deb.debian.org/debian >&2
    cp /etc/resolv.conf "$clean/etc/resolv.conf"
    chroot "$clean" bash -c 'apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
        apt-get install -y -q --no-install-recommends python3 python3-venv' >&2
fi
cp /etc/ssl/certs/ca-certificates.crt "$clean/etc/ssl/certs/ca-certificates.crt"
mountpoint -q "$clean/proc" || mount -t proc proc "$clean/proc"
mountpoint -q "$clean/dev" || mount --bind /dev "$clean/dev"
trap 'umount "$clean/dev" "$clean/proc" 2>/dev/null || true' EXIT
t="$clean/root/t"
rm -rf "$t" && mkdir -p "$t"
cp "$wheel" "$root/examples/quickstart.ipynb" "$t/"

cat > "$t/check.py" <<'EOF'
import os, tempfile, time
t0 = time.perf_counter()
import spikenav
model = spikenav.load_model("spiking")
t1 = time.perf_counter()
r = spikenav.run(model, seed=1, trials=50, shadow=True, record_spikes=[1, 50], progress=False)
t2 = time.perf_counter()
path = os.path.join(tempfile.mkdtemp(), "spiking.h5")
r.save(path)
import h5py
with h5py.File(path) as f:
    n = len(f["trials/latency"])
t3 = time.perf_counter()
print(f"spikenav {spikenav.__version__}, models {spikenav.models()}")
print(f"TIME import + load_model('spiking') {t1 - t0:.2f} s; run(seed=1, trials=50, shadow, "
      f"spikes of trials 1 and 50) {t2 - t1:.2f} s; save + h5py reads {n} trials {t3 - t2:.2f} s")
print(f"latency (steps) trial 1 / 50: {r.latency[0]:.0f} / {r.latency[-1]:.0f}; "
      f"{len(r.spikes('action_cells', trial=50)[0])} action-cell spikes in trial 50")
EOF

cat > "$t/inside.sh" <<'EOF'
set -euo pipefail
cd /root/t
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root
unset PIP_FIND_LINKS
tm() { local s=$(date +%s%N); "$@"; echo "TIME $(( ($(date +%s%N) - s) / 1000000 )) ms: $*" >&2; }
echo "machine: $(. /etc/os-release; echo "$PRETTY_NAME"), $(ldd --version | head -n 1)"
found=$(command -v rustc cargo cc gcc h5cc || true)
echo "rustc, cargo, cc, gcc, h5cc: ${found:-none}"
echo "libhdf5 on the system: $(ls /usr/lib/x86_64-linux-gnu | grep -i hdf5 || echo none)"
rm -rf /root/venv /root/.cache/pip
tm python3 -m venv /root/venv
w=$(ls /root/t/spikenav-*.whl)
tm /root/venv/bin/pip install -q --disable-pip-version-check --only-binary :all: "$w[notebook]"
/root/venv/bin/pip list 2>/dev/null | grep -E "^(spikenav|h5py|numpy) "
tm /root/venv/bin/python check.py
tm /root/venv/bin/spikenav --help > help.txt
head -n 3 help.txt
m=$(ls /root/venv/lib/python3*/site-packages/spikenav/data/models/spiking.toml)
tm /root/venv/bin/spikenav run "$m" --seed 1 --trials 20 --out /root/t/cli.h5 --force 2>&1 | tail -n 3
tm /root/venv/bin/jupyter nbconvert --log-level WARN --to notebook --execute quickstart.ipynb \
    --output /root/t/quickstart.out.ipynb
/root/venv/bin/python - <<'PY'
import nbformat
nb = nbformat.read("/root/t/quickstart.out.ipynb", 4)
code = [c for c in nb.cells if c.cell_type == "code"]
err = [o for c in code for o in c.outputs if o.output_type == "error"]
fig = sum("image/png" in o.get("data", {}) for c in code for o in c.outputs)
print(f"notebook: {len(code)} code cells executed, {len(err)} errors, {fig} figures")
assert not err and fig
PY
EOF
say "in $clean: $(basename "$wheel")"
chroot "$clean" /bin/bash /root/t/inside.sh

dev="$root/target/release/spikenav"
if [ -x "$dev" ]; then
    ref=$(mktemp -d)
    "$dev" run "$root/models/spiking.toml" --seed 1 --trials 20 --out "$ref/cli.h5" 2>/dev/null >/dev/null
    "$dev" compare-summaries --ignore-provenance "$ref/cli.h5" "$t/cli.h5"
    rm -rf "$ref"
fi
