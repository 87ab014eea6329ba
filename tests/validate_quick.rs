//! `spikenav validate --quick` runs in the suite and its figures are within tolerance; shadow
//! mode does not change the spiking agent's behaviour.

mod common;

use common::scratch;
use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn quick_validation_passes_and_writes_every_figure() {
    let out = scratch("validate-quick").join("validate.h5");
    let st = Command::new(env!("CARGO_BIN_EXE_spikenav"))
        .current_dir(root())
        .args(["validate", "--quick", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&st.stdout);
    eprintln!("{stdout}");
    assert!(st.status.success(), "validate --quick failed:\n{stdout}\n{}", String::from_utf8_lossy(&st.stderr));
    let f = hdf5::File::open(&out).unwrap();
    let v = f.group("validation").unwrap();
    for key in [
        "v1_corr_mean",
        "v1_corr_p5",
        "v1_replica_corr_mean",
        "v1_corr_over_ceiling_mean",
        "v1_corr_over_ceiling_after_direct_reward",
        "v1_credit_ratio_mean",
        "v1_profile_width_ratio",
        "v1_profile_centre_deg",
        "v2_angle_mean_deg",
        "v2_angle_p95_deg",
        "v2_replica_angle_mean_deg",
        "v2_bias_ratio",
        "v2_gain",
        "v3_width_ratio",
        "v3_centre_err_deg",
        "v3_sd_ratio",
        "v3_mass_beyond_60_ratio",
        "v3_half_width_5pct_ratio",
        "v3_fit_baseline_hz",
        "v3_cue_width_spread",
        "v4_trials_to_criterion_rate",
        "v4_trials_to_criterion_spiking",
        "v4_ttc_difference_ci_lo",
        "v4_ttc_difference_ci_hi",
        "v4_latency_spiking_over_rate_ci_lo",
        "v4_latency_spiking_over_rate_ci_hi",
        "v4_latency_spiking_over_rate_geomean",
        "v4_spiking_runs_beyond_rate_weights",
        "v5_map_err_difference_deg_10_ci_lo",
        "v5_map_err_difference_deg_50_ci_hi",
        "v5_map_err_rate_deg",
        "v5_map_err_spiking_deg",
    ] {
        let x: f64 = v.attr(key).unwrap_or_else(|_| panic!("missing /validation@{key}")).read_scalar().unwrap();
        assert!(x.is_finite(), "{key} = {x}");
    }
    for d in [
        "v1/corr",
        "v1/credit_ratio",
        "v1/profile_tag",
        "v1/profile_trace",
        "v3/cue_sigma_deg",
        "v4/latency_spiking_over_rate",
        "v5/map_err_difference_deg",
        "v2/angle_deg",
        "v2/replica_angle_deg",
        "v2/err_across",
        "v1/corr_replica",
        "v4/latency_rate",
        "v4/latency_spiking",
        "v5/map_rate/angle_rad",
    ] {
        assert!(v.dataset(d).is_ok(), "missing /validation/{d}");
    }
}

#[test]
fn shadow_mode_leaves_the_spiking_trajectory_unchanged() {
    let dir = scratch("validate-shadow");
    let mut got = vec![];
    for (name, shadow) in [("plain.h5", false), ("shadow.h5", true)] {
        let out = dir.join(name);
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_spikenav"));
        cmd.current_dir(root()).args(["run", "models/spiking.toml", "--seed", "5", "--trials", "4", "--out"]).arg(&out);
        if shadow {
            cmd.arg("--shadow");
        }
        let st = cmd.output().unwrap();
        assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
        let f = hdf5::File::open(&out).unwrap();
        let pos: Vec<f64> = f.dataset("steps/position_cm").unwrap().read_raw().unwrap();
        let act: Vec<f64> = f.dataset("steps/action_rad").unwrap().read_raw().unwrap();
        let w: Vec<f64> = f.dataset("weights/final").unwrap().read_raw().unwrap();
        if shadow {
            let corr: Vec<f64> = f.dataset("shadow/corr_tag_trace").unwrap().read_raw().unwrap();
            assert_eq!(corr.len(), act.len(), "one correlation per step");
            assert!(f.dataset("shadow/rate/weights_final").is_ok());
            assert!(f.dataset("shadow/rate/navigation_map/angle_rad").is_ok());
        }
        got.push((pos, act, w));
    }
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&got[0].0), bits(&got[1].0), "positions differ with --shadow");
    assert_eq!(bits(&got[0].1), bits(&got[1].1), "actions differ with --shadow");
    assert_eq!(bits(&got[0].2), bits(&got[1].2), "weights differ with --shadow");
}
