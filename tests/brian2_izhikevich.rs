//! spikenav against Brian2 itself (docs/model.md §8): the `izhikevich2007` protocol — the synapse,
//! spikes and dopamine of Brian2's published example `examples/frompapers/Izhikevich_2007.py`,
//! dopamine-modulated throughout — run by `spikenav protocol` and, from the same protocol file,
//! by `analysis/brian2_izhikevich.py` in Brian2 (installed into the analysis venv by
//! `scripts/ensure-venv.sh`, pinned in `analysis/requirements.txt`). c(t), D(t) and w(t) must
//! agree within 10⁻³ of each series' scale; Brian2 integrates with Euler at dt = 0.1 ms, about
//! 10⁻⁴ off the closed form, so agreement far better than 10⁻⁶ would mean the comparison is not
//! against Brian2 at all.

mod common;
use common::*;
use std::path::Path;
use std::process::Command;

#[test]
fn izhikevich2007_agrees_with_brian2() {
    let dir = scratch("brian2");
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let proto = repo.join("protocols/izhikevich2007.toml");
    let out = dir.join("izh.h5");
    run_ok(&["protocol", s(&proto), "--out", s(&out)]);
    let o = Command::new(venv_python())
        .arg(repo.join("analysis/brian2_izhikevich.py"))
        .args([s(&proto), s(&out), "--tolerance", "1e-3"])
        .output()
        .unwrap();
    let text = stdout(&o);
    assert!(o.status.success(), "disagreement with Brian2:\n{text}\n{}", stderr(&o));
    for k in ["c", "D", "w"] {
        let line = text.lines().find(|l| l.starts_with(&format!("{k}:"))).unwrap_or_else(|| panic!("{text}"));
        let err: f64 = line.rsplit(' ').next().unwrap().parse().unwrap();
        assert!(err <= 1e-3 && err > 1e-7, "{k}: relative error {err} (Euler at 0.1 ms is ~1e-4 off)");
    }
    println!("{text}");
}
