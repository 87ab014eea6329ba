//! Growing a finished (or partly run) sweep with more seeds: `spikenav experiment FILE --out DIR
//! --resume --seeds N` with N above the seeds `DIR` was planned with. Replicate r of every
//! model and point runs as `RunId::new(seed, r)` under the name `…_s{r}` whatever the number of
//! seeds ([`super::plan`]), so the runs already in `DIR` are exactly replicates 0…n−1 of the
//! larger plan: `--resume` keeps them (their files are not touched) and runs only the new
//! replicates, and the summary covers them all.

use super::config::Experiment;

/// Whether `new` is `stored` with more seeds and nothing else changed. Tuned experiments are
/// left out: their selection seeds follow the report seeds, so more seeds would move them.
pub fn adds_seeds(stored: &Experiment, new: &Experiment) -> bool {
    if new.file.seeds <= stored.file.seeds || stored.file.tune.is_some() || new.file.tune.is_some() {
        return false;
    }
    let mut widened = stored.clone();
    widened.file.seeds = new.file.seeds;
    widened == *new
}
