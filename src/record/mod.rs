//! The HDF5 run file: models report typed records to a [`Recorder`](crate::task::Recorder)
//! and never see HDF5. [`schema`] holds every name of the layout, [`RunFile`] writes it (a
//! recorder), [`RunFileReader`] reads it back, [`h5`] is the writing all output files share.

pub mod brzosko;
pub mod h5;
pub mod lock;
pub mod output;
pub mod reader;
pub mod rename;
pub mod runfile;
pub mod schema;
pub mod sonata;
pub mod synapses;

pub use reader::RunFileReader;
pub use runfile::RunFile;
