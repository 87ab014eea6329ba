//! The task variant of Brzosko et al. 2017: an open square [−h, h]² centred on the origin, a
//! fixed start, a goal schedule (the goal moves at a given trial; entries into the previous
//! goal are logged), push-back walls, a timeout and the post-reward pause.

use crate::config::brzosko::{BrzoskoConfig, GoalConfig};

/// A goal disc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    pub centre: [f64; 2],
    pub radius: f64,
}

impl Disc {
    fn from_config(g: &GoalConfig) -> Self {
        Self { centre: [g.x_au, g.y_au], radius: g.radius_au }
    }

    /// Squared distance to the centre ≤ r² (the boundary counts), as the original tests it.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let (dx, dy) = (p[0] - self.centre[0], p[1] - self.centre[1]);
        dx * dx + dy * dy <= self.radius * self.radius
    }
}

/// The arena, its walls and the goal schedule.
#[derive(Debug, Clone)]
pub struct OpenField {
    pub half_side: f64,
    pub start: [f64; 2],
    pub wall_push: f64,
    pub timeout_steps: usize,
    pub post_reward_steps: usize,
    goals: Vec<(usize, Disc)>,
}

impl OpenField {
    pub fn new(cfg: &BrzoskoConfig) -> Self {
        let t = &cfg.task;
        Self {
            half_side: t.half_side_au,
            start: [t.start_x_au, t.start_y_au],
            wall_push: t.wall_push_au,
            timeout_steps: t.timeout_ms,
            post_reward_steps: t.post_reward_ms,
            goals: t.goals.iter().map(|g| (g.from_trial, Disc::from_config(g))).collect(),
        }
    }

    /// Index (0-based) of the goal rewarded in `trial` (1-based).
    pub fn goal_index(&self, trial: usize) -> usize {
        self.goals.iter().rposition(|(from, _)| *from <= trial).unwrap_or(0)
    }

    pub fn goal(&self, index: usize) -> Disc {
        self.goals[index].1
    }

    /// The goal of `trial` and the one before it in the schedule (whose entries are logged).
    pub fn goals_of(&self, trial: usize) -> (Disc, Option<Disc>) {
        let k = self.goal_index(trial);
        (self.goals[k].1, k.checked_sub(1).map(|j| self.goals[j].1))
    }

    /// Push back after a move: on or beyond a wall, `wall_push` inwards on one axis, x first.
    /// The move itself is kept (the original's rule, description §1).
    pub fn push_back(&self, p: &mut [f64; 2]) {
        let (h, d) = (self.half_side, self.wall_push);
        if p[0] <= -h {
            p[0] += d;
        } else if p[0] >= h {
            p[0] -= d;
        } else if p[1] <= -h {
            p[1] += d;
        } else if p[1] >= h {
            p[1] -= d;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field() -> OpenField {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/models/brzosko2017.toml")).unwrap();
        let cfg = crate::config::ModelConfig::from_toml_str(&text, &[]).unwrap();
        OpenField::new(cfg.brzosko.as_ref().unwrap())
    }

    /// The original's rule (description §1): after the move, one correction per step, x before
    /// y, the move kept. Beyond two walls at once (a corner), only x is pushed this step; the
    /// recorded replay trials never pass a corner, so this is where the order is checked.
    #[test]
    fn a_corner_is_pushed_on_x_first_and_on_one_axis_per_step() {
        let f = field();
        let (h, d) = (f.half_side, f.wall_push);
        for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let mut p = [sx * (h + 0.003), sy * (h + 0.002)];
            f.push_back(&mut p);
            assert_eq!(p, [sx * (h + 0.003) - sx * d, sy * (h + 0.002)], "corner ({sx}, {sy}): x first, y kept");
            f.push_back(&mut p);
            assert_eq!(p[0], sx * (h + 0.003) - sx * d, "x is inside now: untouched");
            assert_eq!(p[1], sy * (h + 0.002) - sy * d, "corner ({sx}, {sy}): y on the next step");
        }
        // On a wall exactly (the boundary counts), and inside: no push.
        let mut p = [h, 0.0];
        f.push_back(&mut p);
        assert_eq!(p, [h - d, 0.0]);
        let mut p = [h - 0.5, -h + 0.5];
        f.push_back(&mut p);
        assert_eq!(p, [h - 0.5, -h + 0.5]);
    }
}
