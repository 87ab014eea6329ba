//! Cell populations and their geometry, shared by both models: place cells (state), the
//! action-cell ring (action), and the ε schedule that decides between them.

pub mod action;
pub mod epsilon;
pub mod place;

pub use action::ActionRing;
pub use epsilon::EpsilonSchedule;
pub use place::PlaceCells;
