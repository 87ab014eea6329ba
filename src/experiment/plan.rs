//! The plan: every run of an experiment, in one fixed order that everything else (file
//! names, shards, the summary) follows.
//!
//! Order: models in the order of the experiment file, then parameter points (the Cartesian
//! product of the axes, first axis slowest, values in the order given), then replicates
//! 0..seeds. The run's plan index is its position in that order.
//!
//! Replicate r of *every* model and point runs with `RunId::new(seed, r)`: the same start
//! positions (and, for the rate model, the same policy stream) for the same replicate, so
//! differences between models or parameter points are paired comparisons.
//!
//! The selection stage of a tuned experiment ([`super::tune`]) has, per model and point, one
//! block per candidate factor (in `factors` order) of `selection_seeds` replicates, replicate r
//! running as `RunId::new(seed, selection_first_run_index + r)`; the report stage is the plain
//! plan, each (model, point) with its chosen factor.

use super::config::Experiment;
use super::tune::Stage;
use crate::config::{ConfigError, ModelConfig};
use crate::rng::RunId;
use crate::simulation::Shadow;

/// One parameter point: (key, value) per axis, in axis order.
pub type Point = Vec<(String, toml::Value)>;

/// One run of the plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedRun {
    /// Position in the plan.
    pub index: usize,
    /// Index into the experiment's models.
    pub model: usize,
    /// Index into [`Plan::points`].
    pub point: usize,
    /// Replicate r (the `run_index` of the run's [`RunId`]).
    pub replicate: usize,
    pub run_id: RunId,
    /// File stem: `<model>_p<point>_s<replicate>` (selection stage: `<model>_p<point>_t<k>_s<r>`).
    pub name: String,
    /// Selection stage of a tuned experiment: the index of the candidate factor.
    pub candidate: Option<usize>,
}

#[derive(Debug, Clone)]
pub struct Plan {
    pub experiment: Experiment,
    pub points: Vec<Point>,
    pub runs: Vec<PlannedRun>,
}

/// Cartesian product of the axes, last axis fastest.
fn points(exp: &Experiment) -> Result<Vec<Point>, ConfigError> {
    let mut out: Vec<Point> = vec![vec![]];
    for axis in &exp.file.axis {
        let values = axis.points()?;
        out = out
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push((axis.key.clone(), v.clone()));
                    q
                })
            })
            .collect();
    }
    Ok(out)
}

impl Plan {
    pub fn new(experiment: Experiment) -> Result<Self, ConfigError> {
        let points = points(&experiment)?;
        let seed = experiment.file.seed;
        let selection = experiment.file.tune.as_ref().filter(|t| t.stage == Some(Stage::Selection));
        let mut runs = Vec::new();
        for (m, model) in experiment.models.iter().enumerate() {
            for p in 0..points.len() {
                if let Some(t) = selection {
                    for k in 0..t.factors.len() {
                        for r in 0..t.selection_seeds {
                            runs.push(PlannedRun {
                                index: runs.len(),
                                model: m,
                                point: p,
                                replicate: r,
                                run_id: RunId::new(seed, t.selection_first_run_index + r as u64),
                                name: format!("{}_p{p:03}_t{k}_s{r:03}", model.name),
                                candidate: Some(k),
                            });
                        }
                    }
                    continue;
                }
                for r in 0..experiment.file.seeds {
                    runs.push(PlannedRun {
                        index: runs.len(),
                        model: m,
                        point: p,
                        replicate: r,
                        run_id: RunId::new(seed, r as u64),
                        name: format!("{}_p{p:03}_s{r:03}", model.name),
                        candidate: None,
                    });
                }
            }
        }
        Ok(Self { experiment, points, runs })
    }

    /// The factor of the tuned key a run uses: its candidate's (selection stage), its cell's
    /// chosen one (report stage), or none.
    pub fn factor(&self, run: &PlannedRun) -> Option<f64> {
        let t = self.experiment.file.tune.as_ref()?;
        match t.stage? {
            Stage::Selection => run.candidate.map(|k| t.factors[k]),
            Stage::Report => Some(t.chosen_factors[run.model * self.points.len() + run.point]),
        }
    }

    /// The model configuration of a run.
    pub fn config(&self, run: &PlannedRun) -> Result<ModelConfig, ConfigError> {
        let m = &self.experiment.models[run.model];
        self.experiment.model_config_scaled(m, &self.points[run.point], self.factor(run))
    }

    /// The label of a run's cell: the point's, plus `key×factor` in a tuned stage.
    pub fn cell_label(&self, run: &PlannedRun) -> String {
        match (self.factor(run), &self.experiment.file.tune) {
            (Some(f), Some(t)) => format!("{} {}×{f}", self.point_label(run.point), t.key),
            _ => self.point_label(run.point),
        }
    }

    /// Whether a run's model runs with the rate model in shadow.
    pub fn shadow(&self, run: &PlannedRun) -> Shadow {
        Shadow::from_flag(self.experiment.models[run.model].shadow)
    }

    /// The same plan with replicate r running as `RunId::new(seed, first + r)`, for plans run
    /// in memory ([`super::runner::run_in_memory`]) that must not share streams with another
    /// plan of the same seed (validation's stages); file names still count replicates from 0.
    pub fn with_first_run_index(mut self, first: u64) -> Self {
        for r in &mut self.runs {
            r.run_id = RunId::new(self.experiment.file.seed, first + r.replicate as u64);
        }
        self
    }

    /// The runs of one shard, in plan order.
    pub fn shard(&self, shard: Shard) -> impl Iterator<Item = &PlannedRun> {
        self.runs.iter().filter(move |r| shard.contains(r.index))
    }

    /// `key=value` labels of a point, e.g. `learning.tau_c_ms=448.142`.
    pub fn point_label(&self, point: usize) -> String {
        let p = &self.points[point];
        if p.is_empty() {
            "base".into()
        } else {
            p.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" ")
        }
    }
}

/// Slice I of N of the plan: run indices i with i mod N = I (round robin, so every shard gets
/// a mix of models and points and finishes at about the same time).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// SLURM's job-array variables read when `--shard` is absent.
pub const SLURM_TASK_ID: &str = "SLURM_ARRAY_TASK_ID";
pub const SLURM_TASK_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";
pub const SLURM_TASK_MIN: &str = "SLURM_ARRAY_TASK_MIN";

impl Shard {
    /// The whole plan.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    pub fn contains(&self, run_index: usize) -> bool {
        run_index % self.count == self.index
    }

    pub fn is_whole_plan(&self) -> bool {
        self.count == 1
    }

    /// Parse `I/N` (0-based I < N).
    pub fn parse(s: &str) -> anyhow::Result<Self> {
        let err = || anyhow::anyhow!("--shard {s}: expected I/N with 0 ≤ I < N, e.g. 0/4");
        let (i, n) = s.split_once('/').ok_or_else(err)?;
        let (index, count) = (i.trim().parse().map_err(|_| err())?, n.trim().parse().map_err(|_| err())?);
        anyhow::ensure!(count >= 1 && index < count, err());
        Ok(Self { index, count })
    }

    /// The shard of a SLURM array task, if this process is one: task ids are 0-based
    /// (`sbatch --array=0-(N-1)`), N = `SLURM_ARRAY_TASK_COUNT`.
    pub fn from_env(get: impl Fn(&str) -> Option<String>) -> anyhow::Result<Option<Self>> {
        let (Some(id), Some(count)) = (get(SLURM_TASK_ID), get(SLURM_TASK_COUNT)) else {
            return Ok(None);
        };
        if let Some(min) = get(SLURM_TASK_MIN) {
            anyhow::ensure!(
                min.trim() == "0",
                "{SLURM_TASK_MIN} = {min}: array task ids must start at 0 (submit with --array=0-(N-1))"
            );
        }
        let shard = Self::parse(&format!("{id}/{count}"))
            .map_err(|_| anyhow::anyhow!("{SLURM_TASK_ID} = {id}, {SLURM_TASK_COUNT} = {count}: expected 0 ≤ id < count (submit with --array=0-(N-1))"))?;
        Ok(Some(shard))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_plan() {
        let n = 3;
        let mut seen = [0; 10];
        for i in 0..n {
            let s = Shard { index: i, count: n };
            for (k, c) in seen.iter_mut().enumerate() {
                if s.contains(k) {
                    *c += 1;
                }
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
        assert!(Shard::parse("3/3").is_err());
        assert_eq!(Shard::parse("1/2").unwrap(), Shard { index: 1, count: 2 });
    }

    #[test]
    fn slurm_env_gives_the_shard() {
        let env = |k: &str| match k {
            SLURM_TASK_ID => Some("2".to_string()),
            SLURM_TASK_COUNT => Some("4".to_string()),
            SLURM_TASK_MIN => Some("0".to_string()),
            _ => None,
        };
        assert_eq!(Shard::from_env(env).unwrap(), Some(Shard { index: 2, count: 4 }));
        assert_eq!(Shard::from_env(|_| None).unwrap(), None);
        let one_based = |k: &str| if k == SLURM_TASK_MIN { Some("1".into()) } else { env(k) };
        assert!(Shard::from_env(one_based).is_err());
    }
}
