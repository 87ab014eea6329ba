//! The navigation task (docs/model.md §1), shared by both models and ignorant of either: the arena with
//! its walls and goal disc, the trial loop, the navigation map with its error, and the two
//! interfaces the loop works through: the [`Agent`] it drives and the [`Recorder`] it and the
//! models report to (typed records; no storage format).

pub mod agent;
pub mod arena;
pub mod driven;
pub mod edit;
pub mod map;
pub mod memory;
pub mod record;
pub mod summary;
pub mod trial;

pub use agent::{Agent, Outcome, SelfDriven};
pub use arena::{Arena, MoveOutcome};
pub use map::NavigationMap;
pub use memory::{MemoryRecorder, TablesInMemory};
pub use record::{NullRecorder, Recorder, WeightsView};
pub use trial::{run_trials, run_trials_until, Control, Stopped, TrialSummary};
