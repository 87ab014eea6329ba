//! The mutation table's quick plan tells broken spiking models from the shipped one: the ring
//! weights at 0, η_s × 4, the tags kept on a direct reward (the one break no model key
//! expresses, an `AgentEdit` that V1's shadow run applies to the spiking side) and δ̂ without
//! its bootstrap term (which passes V1–V3: only V4's learning test tells it) each fail at
//! least one figure, the shipped model passes every one (`spikenav validate --quick
//! --mutations`). The full table: `docs/validation.md`. Costs four quick validations, the
//! mutations cut at their first failing stage (≈30 s on two cores).

mod common;

use common::scratch;
use std::path::Path;
use std::process::Command;

#[test]
fn quick_plan_fails_ring_off_eta_s_x4_and_kept_tags_and_passes_the_shipped_model() {
    let out = scratch("validate-mutations").join("mutations.h5");
    let st = Command::new(env!("CARGO_BIN_EXE_spikenav"))
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")))
        .args([
            "validate",
            "--quick",
            "--mutations",
            "--mutation",
            "ring_off",
            "--mutation",
            "eta_s_x4",
            "--mutation",
            "tags_kept_on_direct_reward",
            "--mutation",
            "delta_without_bootstrap",
            "--fail-fast",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&st.stdout);
    eprintln!("{stdout}");
    assert!(st.status.success(), "the table does not tell:\n{stdout}\n{}", String::from_utf8_lossy(&st.stderr));
    let f = hdf5::File::open(&out).unwrap();
    let m = f.group("mutations").unwrap();
    let pass = |name: &str| -> u8 { m.group(name).unwrap().attr("all_pass").unwrap().read_scalar().unwrap() };
    assert_eq!(pass("shipped"), 1, "the shipped model fails a figure");
    assert_eq!(pass("ring_off"), 0, "ring weights 0 pass every figure");
    assert_eq!(pass("eta_s_x4"), 0, "η_s × 4 passes every figure");
    assert_eq!(pass("tags_kept_on_direct_reward"), 0, "tags kept on a direct reward pass every figure");
    // The one row only learning can tell: V1–V3 pass, so V4 runs and its margins decide.
    let row = m.group("delta_without_bootstrap").unwrap();
    assert_eq!(pass("delta_without_bootstrap"), 0, "δ̂ without its bootstrap term passes every figure");
    let v = |k: &str| -> f64 { row.attr(k).unwrap().read_scalar().unwrap() };
    let (lo, hi) = (v("v4_ttc_difference_ci_lo"), v("v4_ttc_difference_ci_hi"));
    let margin = spikenav::validate::tolerances::v4_margin(spikenav::validate::tolerances::V4_TTC_GOAL, 20);
    assert!(lo > margin || hi < -margin, "V4 did not tell δ̂ without its bootstrap: [{lo:.2}, {hi:.2}] vs ±{margin}");
    for k in ["v1_credit_ratio_mean", "v2_angle_mean_deg", "v3_width_ratio"] {
        assert!(row.attr(k).is_ok(), "{k}: V1–V3 ran for the row");
    }
}
