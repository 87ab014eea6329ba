//! The navigation task (SPEC §1), shared by both models and ignorant of either: the arena with
//! its walls and goal disc, the trial loop that drives any [`Agent`](crate::agent::Agent), and
//! the navigation map with its error.

pub mod arena;
pub mod map;
pub mod trial;

pub use arena::{Arena, MoveOutcome};
pub use map::NavigationMap;
pub use trial::{run_trials, TrialSummary};
