//! Results as named columns: each [`Dataset`] carries the path it has in the run file
//! (`trials/latency`, `steps/delta`, `weights/final`, `spikes/action_cells/timestamps`, …), its
//! shape and its values, so a front end (numpy arrays in Python) can hand out a run held in
//! memory and a run read from a file alike.

/// The values of one dataset, flat in row-major order, in the type the run file stores.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    F64(Vec<f64>),
    U64(Vec<u64>),
    U32(Vec<u32>),
    U8(Vec<u8>),
    Bool(Vec<bool>),
}

/// One named column (or matrix) of a result.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// The path in the run file, without the leading `/`.
    pub path: String,
    /// `[n]` for a column, `[rows, cols]` for a matrix.
    pub shape: Vec<usize>,
    pub values: Values,
}

impl Dataset {
    /// A column of `n` values.
    pub fn column(path: impl Into<String>, values: Values) -> Self {
        let n = values.len();
        Self { path: path.into(), shape: vec![n], values }
    }

    /// A `rows × cols` matrix (row-major values).
    pub fn matrix(path: impl Into<String>, rows: usize, cols: usize, values: Values) -> Self {
        debug_assert_eq!(values.len(), rows * cols);
        Self { path: path.into(), shape: vec![rows, cols], values }
    }

    /// An `n × 2` matrix of pairs.
    pub fn pairs<T: Copy>(path: impl Into<String>, pairs: &[[T; 2]], wrap: fn(Vec<T>) -> Values) -> Self {
        let flat: Vec<T> = pairs.iter().flat_map(|p| [p[0], p[1]]).collect();
        Self::matrix(path, pairs.len(), 2, wrap(flat))
    }
}

impl Values {
    pub fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::U64(v) => v.len(),
            Values::U32(v) => v.len(),
            Values::U8(v) => v.len(),
            Values::Bool(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
