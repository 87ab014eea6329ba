//! SONATA spike reports (docs/model.md §6): `/spikes/<population>/{timestamps, node_ids}` with
//! `timestamps` float64 in ms (attribute `units` = "ms", written with every dataset's), `node_ids` uint64 and the
//! population's `sorting` attribute as the HDF5 enum {none = 0, by_id = 1, by_time = 2}, which
//! is what libsonata reads. Spikes are appended in chunks to resizable datasets and the file is
//! flushed after every batch, so memory does not grow with the run and a killed process leaves
//! a readable file.

use anyhow::{Context, Result};
use hdf5::{Dataset, Group};

pub use super::schema::Sorting;

/// SONATA root attribute `magic`.
pub const SONATA_MAGIC: u32 = 0x0A7A;
/// SONATA root attribute `version`.
pub const SONATA_VERSION: [u32; 2] = [0, 1];

/// Spikes buffered before they are appended to the file.
const BATCH: usize = 1 << 16;

/// One population's spike datasets, appended to in batches.
pub struct SpikeWriter {
    timestamps: Dataset,
    node_ids: Dataset,
    buf_t: Vec<f64>,
    buf_id: Vec<u64>,
    written: usize,
}

impl SpikeWriter {
    /// Create `/spikes/<population>` under `spikes`, its datasets compressed when `gzip`
    /// (`recording.gzip_spikes`: libsonata's wheels cannot read gzip, so it is not the default).
    pub fn create(spikes: &Group, population: &str, gzip: bool) -> Result<Self> {
        let g = spikes.create_group(population).with_context(|| format!("creating /spikes/{population}"))?;
        g.new_attr::<Sorting>().shape(()).create("sorting")?.write_scalar(&Sorting::by_time)?;
        // Their `units` ("ms") and descriptions come with every other dataset's
        // ([`super::h5::describe_datasets`]).
        let builder = || if gzip { super::h5::compressed(&g) } else { super::h5::checked(&g) };
        let timestamps = builder().empty::<f64>().chunk(BATCH).shape(0..).create("timestamps")?;
        let node_ids = builder().empty::<u64>().chunk(BATCH).shape(0..).create("node_ids")?;
        Ok(Self {
            timestamps,
            node_ids,
            buf_t: Vec::with_capacity(BATCH),
            buf_id: Vec::with_capacity(BATCH),
            written: 0,
        })
    }

    /// Add spikes; returns true when a batch went to the file (the caller flushes it).
    pub fn push(&mut self, times_ms: &[f64], ids: &[u64]) -> Result<bool> {
        self.buf_t.extend_from_slice(times_ms);
        self.buf_id.extend_from_slice(ids);
        if self.buf_t.len() >= BATCH {
            self.write_buffer()?;
            return Ok(true);
        }
        Ok(false)
    }

    /// Append what is buffered.
    pub fn write_buffer(&mut self) -> Result<()> {
        let n = self.buf_t.len();
        if n == 0 {
            return Ok(());
        }
        let end = self.written + n;
        self.timestamps.resize(end)?;
        self.node_ids.resize(end)?;
        self.timestamps.write_slice(&self.buf_t[..], self.written..end)?;
        self.node_ids.write_slice(&self.buf_id[..], self.written..end)?;
        self.written = end;
        self.buf_t.clear();
        self.buf_id.clear();
        Ok(())
    }

    /// Spikes written or buffered so far.
    pub fn len(&self) -> usize {
        self.written + self.buf_t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
