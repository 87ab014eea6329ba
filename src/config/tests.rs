//! Config errors name the field, the value and what is allowed.

use super::*;

fn rate_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/models/rate.toml")).unwrap()
}

fn err(overrides: &[&str]) -> String {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    ModelConfig::from_toml_str(&rate_text(), &o).unwrap_err().to_string()
}

#[test]
fn the_shipped_rate_model_loads_and_round_trips() {
    let cfg = ModelConfig::from_toml_str(&rate_text(), &[]).unwrap();
    assert!((cfg.learning.alpha(cfg.theta.cycle_ms()) - 0.8).abs() < 1e-6);
    let again = ModelConfig::from_toml_str(&cfg.to_toml_string(), &[]).unwrap();
    assert_eq!(cfg, again);
    // A reward delay round-trips; D = 0 (the default) leaves the resolved text as it was.
    assert!(!cfg.to_toml_string().contains("dopamine_delay_ms"));
    let late = ModelConfig::from_toml_str(&rate_text(), &["learning.dopamine_delay_ms=300".into()]).unwrap();
    assert_eq!(ModelConfig::from_toml_str(&late.to_toml_string(), &[]).unwrap().learning.dopamine_delay_ms, 300.0);
}

#[test]
fn each_bad_value_is_named_with_its_value_and_range() {
    for (set, field, value) in [
        ("place_cells.sigma_pc_cm=-1", "place_cells.sigma_pc_cm", "-1"),
        ("action_cells.n_ac=2", "action_cells.n_ac", "2"),
        ("task.goal_x_cm=100", "task.goal_x_cm", "100"),
        ("learning.gamma=1", "learning.gamma", "1"),
        ("learning.gamma=-0.1", "learning.gamma", "-0.1"),
        ("action_cells.sigma_ac_deg=0", "action_cells.sigma_ac_deg", "0"),
        ("learning.tau_c_ms=-5", "learning.tau_c_ms", "-5"),
        ("exploration.epsilon_0=1.5", "exploration.epsilon_0", "1.5"),
        ("task.reward_wall=0.5", "task.reward_wall", "0.5"),
        ("learning.dopamine_delay_ms=-100", "learning.dopamine_delay_ms", "-100"),
        ("learning.dopamine_delay_ms=inf", "learning.dopamine_delay_ms", "inf"),
        ("learning.dopamine_delay_ms=nan", "learning.dopamine_delay_ms", "NaN"),
    ] {
        let e = err(&[set]);
        assert!(e.contains(field) && e.contains(value) && e.contains("allowed"), "{set}: {e}");
    }
}

#[test]
fn unknown_keys_and_wrong_types_are_refused() {
    let e = ModelConfig::from_toml_str(&rate_text().replace("gamma = 0.9", "gamma = 0.9\ngama = 0.8"), &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("gama"), "{e}");
    let e = err(&["learning.eta=\"fast\""]);
    assert!(e.contains("eta") || e.contains("invalid type"), "{e}");
    let e = err(&["learning.etaa=0.1"]);
    assert!(e.contains("learning.etaa"), "{e}");
    let e = ModelConfig::from_toml_str(&rate_text().replace("kind = \"rate\"", "kind = \"spiking\""), &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("[spiking]"), "{e}");
}

#[test]
fn a_renamed_key_is_refused_naming_its_replacement() {
    let spiking = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/models/spiking.toml")).unwrap();
    let old = spiking.replace("[spiking]\n", "[spiking]\npc_current_in_generalisation = false\n");
    let e = ModelConfig::from_toml_str(&old, &[]).unwrap_err().to_string();
    assert!(e.contains("pc_current_in_generalisation") && e.contains("place_cells_in_generalisation"), "{e}");
    let e = ModelConfig::from_toml_str(&spiking, &["spiking.pc_current_in_generalisation=true".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("place_cells_in_generalisation = \"silent\""), "{e}");
    let e = ModelConfig::from_toml_str(&spiking, &["spiking.place_cells_in_generalisation=quiet".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("quiet") && e.contains("silent"), "{e}");
}
