//! Brzosko, Zannone, Schultz, Clopath & Paulsen (2017), spikenav's second model kind
//! (`model.kind = "brzosko2017"`, docs/brzosko2017.md): place cells on a wall-to-wall grid
//! drive SRM0 escape-noise action neurons on a fixed ring; their filtered population vector
//! moves the agent every 1 ms; a symmetric STDP window feeds an eligibility trace; acetylcholine
//! depresses online, dopamine at a rewarded trial's end turns the trace into weight.
//!
//! The room: `task` (open field, goal schedule, walls), `place` (grid, Bernoulli spikes),
//! `srm0` (action neurons), `ring` (lateral weights), `readout` (motor read-out), `plasticity`
//! (the rule), `draws` (the random-source seam: the run's stream or Octave's generator),
//! `model` (one trial, step by step), `agent` (the model as an agent of the trial loop).

pub mod agent;
pub mod draws;
pub mod model;
pub mod place;
pub mod plasticity;
pub mod readout;
pub mod ring;
pub mod srm0;
pub mod task;

pub use agent::BrzoskoAgent;
pub use model::{BrzoskoModel, StepObserver, StepView, TrialOutcome};
