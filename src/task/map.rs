//! Navigation map (paper Fig. 2b): the greedy direction on a cell-centred grid of sample
//! points (points inside the goal dropped), and its error: the mean absolute angle to the
//! straight line to the goal centre, an undefined direction scoring 90°.

use super::Arena;
use crate::cells::action::circular_distance;

#[derive(Debug, Clone, PartialEq)]
pub struct NavigationMap {
    pub x_cm: Vec<f64>,
    pub y_cm: Vec<f64>,
    /// Greedy direction (rad); NaN where it is undefined.
    pub angle_rad: Vec<f64>,
}

/// Sample points of an `n × n` cell-centred grid, without the points inside the goal.
pub fn sample_points(arena: &Arena, n: usize) -> Vec<[f64; 2]> {
    let l = arena.config().arena_cm;
    let mut pts = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let p = [(i as f64 + 0.5) * l / n as f64, (j as f64 + 0.5) * l / n as f64];
            if !arena.in_goal(p) {
                pts.push(p);
            }
        }
    }
    pts
}

impl NavigationMap {
    /// Build a map by asking `greedy` for the direction at each sample point.
    pub fn compute(arena: &Arena, n: usize, mut greedy: impl FnMut([f64; 2]) -> Option<f64>) -> Self {
        let pts = sample_points(arena, n);
        let mut m = NavigationMap { x_cm: vec![], y_cm: vec![], angle_rad: vec![] };
        for p in pts {
            m.x_cm.push(p[0]);
            m.y_cm.push(p[1]);
            m.angle_rad.push(greedy(p).unwrap_or(f64::NAN));
        }
        m
    }

    /// Mean absolute angle (degrees) between the map and the straight line to the goal.
    pub fn error_deg(&self, arena: &Arena) -> f64 {
        let n = self.angle_rad.len();
        if n == 0 {
            return f64::NAN;
        }
        let total: f64 = (0..n)
            .map(|k| {
                let a = self.angle_rad[k];
                if a.is_finite() {
                    circular_distance(a, arena.direction_to_goal([self.x_cm[k], self.y_cm[k]])).to_degrees()
                } else {
                    90.0
                }
            })
            .sum();
        total / n as f64
    }
}
