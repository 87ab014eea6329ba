//! Value parsers for numeric flags. clap reports a refused value as
//! `invalid value '-1' for '--trials <TRIALS>': must be ≥ 1, got -1`, so every error names the
//! flag, the value and what is allowed. Negative numbers are parsed (not taken for flags) by
//! the `allow_negative_numbers` of each numeric argument, so `--trials -1` is refused as a
//! value of `--trials` rather than as an unknown argument.

/// A count ≥ 1 (trials, seeds, jobs, repeats).
pub fn count(s: &str) -> Result<usize, String> {
    let v: i128 = s.trim().parse().map_err(|_| format!("must be a whole number ≥ 1, got {s}"))?;
    if v < 1 {
        return Err(format!("must be ≥ 1, got {v}"));
    }
    usize::try_from(v).map_err(|_| format!("must be ≤ {}, got {v}", usize::MAX))
}

/// A seed or index ≥ 0 that fits 64 bits.
pub fn index(s: &str) -> Result<u64, String> {
    let v: i128 = s.trim().parse().map_err(|_| format!("must be a whole number ≥ 0, got {s}"))?;
    if v < 0 {
        return Err(format!("must be ≥ 0, got {v}"));
    }
    u64::try_from(v).map_err(|_| format!("must be ≤ {}, got {v}", u64::MAX))
}

/// A finite number > 0 (simulated seconds, scale factors).
pub fn positive(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("must be a number > 0, got {s}"))?;
    if !(v > 0.0 && v.is_finite()) {
        return Err(format!("must be a finite number > 0, got {v}"));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parsers_name_value_and_range() {
        assert_eq!(count("3"), Ok(3));
        assert_eq!(count("-1").unwrap_err(), "must be ≥ 1, got -1");
        assert!(count("0").unwrap_err().contains("≥ 1"));
        assert!(count("1e3").unwrap_err().contains("whole number"));
        assert_eq!(index("0"), Ok(0));
        assert!(index("-5").unwrap_err().contains("≥ 0, got -5"));
        assert!(index("99999999999999999999999").unwrap_err().contains("≤"));
        assert!(positive("inf").unwrap_err().contains("finite"));
        assert!(positive("nan").unwrap_err().contains("finite"));
        assert_eq!(positive("0.5"), Ok(0.5));
    }
}
