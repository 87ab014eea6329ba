//! Square arena with a goal disc. A move goes a fixed step in direction φ, or stops at the wall
//! that blocks it (reward `R_wall`); a move that ends inside the goal disc reaches the goal
//! (reward `R_goal`), even when it also touched a wall.

use crate::config::TaskConfig;
use rand::Rng;
use std::f64::consts::TAU;

/// What one move did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveOutcome {
    /// Position after the move (cm).
    pub position: [f64; 2],
    /// Reward R of this move: R_goal, R_wall or 0.
    pub reward: f64,
    /// The move ended inside the goal disc (the trial ends).
    pub reached_goal: bool,
    /// A wall stopped the move.
    pub hit_wall: bool,
}

#[derive(Debug, Clone)]
pub struct Arena {
    cfg: TaskConfig,
}

impl Arena {
    pub fn new(cfg: &TaskConfig) -> Self {
        Self { cfg: cfg.clone() }
    }

    pub fn config(&self) -> &TaskConfig {
        &self.cfg
    }

    pub fn goal(&self) -> [f64; 2] {
        [self.cfg.goal_x_cm, self.cfg.goal_y_cm]
    }

    /// Whether `p` lies inside the goal disc.
    pub fn in_goal(&self, p: [f64; 2]) -> bool {
        let g = self.goal();
        (p[0] - g[0]).hypot(p[1] - g[1]) <= self.cfg.goal_radius_cm
    }

    /// A uniformly random start position outside the goal (rejection sampling).
    pub fn random_start<R: Rng>(&self, rng: &mut R) -> [f64; 2] {
        loop {
            let p = [rng.gen::<f64>() * self.cfg.arena_cm, rng.gen::<f64>() * self.cfg.arena_cm];
            if !self.in_goal(p) {
                return p;
            }
        }
    }

    /// The straight-line latency: ceil((|start − goal centre| − goal radius) / step), ≥ 1.
    pub fn optimal_latency(&self, start: [f64; 2]) -> usize {
        let g = self.goal();
        let d = (start[0] - g[0]).hypot(start[1] - g[1]) - self.cfg.goal_radius_cm;
        ((d / self.cfg.step_cm).ceil() as usize).max(1)
    }

    /// Move from `from` in direction `phi` (rad) by one step, stopping at a wall.
    pub fn step(&self, from: [f64; 2], phi: f64) -> MoveOutcome {
        let (dx, dy) = (self.cfg.step_cm * phi.cos(), self.cfg.step_cm * phi.sin());
        // Fraction of the step that fits inside the arena along each axis.
        let l = self.cfg.arena_cm;
        let frac = |x: f64, d: f64| -> f64 {
            if d > 0.0 && x + d > l {
                ((l - x) / d).max(0.0)
            } else if d < 0.0 && x + d < 0.0 {
                (x / -d).max(0.0)
            } else {
                1.0
            }
        };
        let s = frac(from[0], dx).min(frac(from[1], dy));
        let hit_wall = s < 1.0;
        let position = [(from[0] + s * dx).clamp(0.0, l), (from[1] + s * dy).clamp(0.0, l)];
        let reached_goal = self.in_goal(position);
        let reward = if reached_goal {
            self.cfg.reward_goal
        } else if hit_wall {
            self.cfg.reward_wall
        } else {
            0.0
        };
        MoveOutcome { position, reward, reached_goal, hit_wall }
    }

    /// Direction of the straight line from `p` to the goal centre (the optimal policy).
    pub fn direction_to_goal(&self, p: [f64; 2]) -> f64 {
        let g = self.goal();
        (g[1] - p[1]).atan2(g[0] - p[0]).rem_euclid(TAU)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn arena() -> Arena {
        Arena::new(&TaskConfig {
            arena_cm: 80.0,
            goal_x_cm: 60.0,
            goal_y_cm: 60.0,
            goal_radius_cm: 8.0,
            step_cm: 5.0,
            reward_goal: 1.0,
            reward_wall: -0.2,
            max_steps: 2000,
        })
    }

    #[test]
    fn free_move_goes_one_step() {
        let o = arena().step([10.0, 10.0], 0.0);
        assert!((o.position[0] - 15.0).abs() < 1e-12 && (o.position[1] - 10.0).abs() < 1e-12);
        assert_eq!(o.reward, 0.0);
        assert!(!o.hit_wall && !o.reached_goal);
    }

    #[test]
    fn move_into_wall_stops_at_wall_with_r_wall() {
        let o = arena().step([78.0, 10.0], 0.0);
        assert_eq!(o.position, [80.0, 10.0]);
        assert!(o.hit_wall);
        assert_eq!(o.reward, -0.2);
        // Diagonal into the corner region: stops where the first wall is met, on the line.
        let o = arena().step([2.0, 40.0], 3.0 * PI / 4.0);
        assert!((o.position[0] - 0.0).abs() < 1e-12);
        assert!((o.position[1] - 42.0).abs() < 1e-9);
        assert_eq!(o.reward, -0.2);
        // Standing at the wall and pushing into it: no movement, still R_wall.
        let o = arena().step([0.0, 40.0], PI);
        assert_eq!(o.position, [0.0, 40.0]);
        assert!(o.hit_wall);
    }

    #[test]
    fn goal_reached_by_move_ending_inside() {
        let o = arena().step([50.0, 60.0], 0.0);
        assert!(o.reached_goal);
        assert_eq!(o.reward, 1.0);
    }

    #[test]
    fn optimal_latency_is_ceiling_of_distance_to_disc() {
        // 30 cm to the centre, 22 cm to the disc: ceil(22/5) = 5.
        assert_eq!(arena().optimal_latency([30.0, 60.0]), 5);
    }
}
