//! What a run file of a `brzosko2017` model says about its task and cells (the 2003 model's
//! `/task` and `/cells` are in cm and its own geometry): `/task` attributes in the model's
//! arbitrary units and ms, `/cells/place_cells/centre_au`, `/cells/action_cells/heading_rad`.
//! The goal schedule is per trial in `/trials/goal_*` ([`super::schema::DRIVEN_TRIAL`]).

use super::h5::{ensure_group, write_attr, write_pairs, write_vec};
use super::schema::{self, cells, driven_cells};
use crate::brzosko::place::GridPlaceCells;
use crate::brzosko::ring::headings;
use crate::config::brzosko::BrzoskoConfig;
use anyhow::Result;
use hdf5::File;

/// `/task` and `/cells` of a brzosko2017 run.
pub fn write_description(f: &File, b: &BrzoskoConfig) -> Result<()> {
    let t = &b.task;
    let task = f.create_group(schema::TASK)?;
    for (name, v) in [
        ("half_side_au", t.half_side_au),
        ("start_x_au", t.start_x_au),
        ("start_y_au", t.start_y_au),
        ("wall_push_au", t.wall_push_au),
        ("timeout_ms", t.timeout_ms as f64),
        ("post_reward_ms", t.post_reward_ms as f64),
    ] {
        write_attr(&task, name, v)?;
    }
    let place = GridPlaceCells::new(b);
    write_pairs(&ensure_group(f, cells::PLACE_CELLS)?, driven_cells::CENTRE_AU, &place.centres)?;
    write_vec(&ensure_group(f, cells::ACTION_CELLS)?, driven_cells::HEADING_RAD, &headings(b.action_neurons.n))
}
