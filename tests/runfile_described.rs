//! Run files describe themselves: every dataset of a run with everything switched on (spiking,
//! shadow, spikes, synapse monitors, maps after trials) carries the `units`, `description` and
//! `dimensions` of its entry in `record::schema::DATASETS`, the `/cells` geometry is the one the
//! model uses, the root names the source revision, the large datasets are compressed, and
//! docs/file-layout.md holds the table generated from the schema (`spikenav layout`).

mod common;

use common::scratch;
use hdf5::types::VarLenUnicode;
use spikenav::api::{self, Control, Model, RunOptions, SpikeTrials};
use spikenav::record::schema::{self, attr};
use std::path::{Path, PathBuf};

fn everything_run(name: &str) -> PathBuf {
    let path = scratch(name).join("run.h5");
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("models/spiking.toml")).unwrap();
    let model = Model::from_toml(&text, &["recording.map_trials=[1]".into(), "task.max_steps=60".into()]).unwrap();
    let monitors =
        spikenav::api::run::parse_synapse_monitors(None, "strongest:3,field", None).expect("a valid monitor spec");
    let opts = RunOptions {
        seed: 3,
        run_index: 0,
        trials: 2,
        shadow: true,
        record_spikes: Some(SpikeTrials::All),
        record_synapses: Some(monitors),
    };
    api::run_to_file(&model, &opts, &path, false, |_| Control::Continue).unwrap();
    path
}

/// A short run of the second model kind (Brzosko et al. 2017), spikes and positions recorded:
/// its datasets are in the same schema.
fn brzosko_run(name: &str) -> PathBuf {
    let path = scratch(name).join("brzosko.h5");
    let model_file = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/brzosko2017.toml");
    let model = Model::load(&model_file, &["brzosko.task.timeout_ms=400".into()]).unwrap();
    let opts = RunOptions { seed: 3, trials: 2, record_spikes: Some(SpikeTrials::All), ..Default::default() };
    api::run_to_file(&model, &opts, &path, false, |_| Control::Continue).unwrap();
    path
}

fn str_attr(d: &hdf5::Dataset, name: &str) -> String {
    d.attr(name)
        .unwrap_or_else(|_| panic!("{}: no attribute {name}", d.name()))
        .read_scalar::<VarLenUnicode>()
        .unwrap()
        .to_string()
}

fn datasets(g: &hdf5::Group, out: &mut Vec<hdf5::Dataset>) {
    out.extend(g.datasets().unwrap());
    for sub in g.groups().unwrap() {
        datasets(&sub, out);
    }
}

#[test]
fn every_dataset_carries_the_units_description_and_axes_of_its_schema_entry() {
    let path = everything_run("described-everything");
    let f = hdf5::File::open(&path).unwrap();
    let mut all = Vec::new();
    datasets(&f, &mut all);
    let second = hdf5::File::open(brzosko_run("described-brzosko")).unwrap();
    datasets(&second, &mut all);
    let mut seen = std::collections::BTreeSet::new();
    for d in &all {
        let doc = schema::dataset_doc(&d.name()).unwrap_or_else(|| panic!("{} is not in the schema", d.name()));
        seen.insert(doc.path);
        assert_eq!(str_attr(d, attr::UNITS), doc.units, "{}", d.name());
        assert_eq!(str_attr(d, attr::DESCRIPTION), doc.description, "{}", d.name());
        assert!(doc.description.is_ascii(), "{}: h5dump shows non-ASCII as octal escapes", d.name());
        let dims: Vec<VarLenUnicode> = d.attr(attr::DIMENSIONS).unwrap().read_raw().unwrap();
        let dims: Vec<&str> = dims.iter().map(|s| s.as_str()).collect();
        assert_eq!(dims, doc.dimensions, "{}", d.name());
        assert_eq!(dims.len(), d.ndim(), "{}", d.name());
    }
    // The run switched everything on, so every entry of the schema was written: the list
    // describes no dataset that no longer exists.
    let unseen: Vec<&str> = schema::DATASETS.iter().map(|d| d.path).filter(|p| !seen.contains(p)).collect();
    assert!(unseen.is_empty(), "schema entries no run file holds: {unseen:?}");

    let revision = f.attr(attr::GIT_REVISION).unwrap().read_scalar::<VarLenUnicode>().unwrap().to_string();
    assert_eq!(revision, env!("SPIKENAV_GIT_REVISION"));
    assert!(!revision.is_empty());
}

#[test]
fn cells_hold_the_models_geometry_and_large_datasets_are_compressed() {
    let path = everything_run("described-cells");
    let f = hdf5::File::open(&path).unwrap();
    let centres = f.dataset("cells/place_cells/centre_cm").unwrap();
    assert_eq!(centres.shape(), vec![400, 2]);
    let c: Vec<f64> = centres.read_raw().unwrap();
    // The grid layout of models/spiking.toml: 20 per side, 4 cm apart, the first at (2, 2) cm,
    // x running fastest.
    assert_eq!((c[0], c[1], c[2], c[3]), (2.0, 2.0, 6.0, 2.0));
    assert_eq!((c[798], c[799]), (78.0, 78.0));
    let phi: Vec<f64> = f.dataset("cells/action_cells/preferred_rad").unwrap().read_raw().unwrap();
    assert_eq!(phi.len(), 72);
    assert_eq!(phi[18], std::f64::consts::TAU * 18.0 / 72.0);

    // Large datasets are compressed; small ones, the final weights (learned doubles, which gzip
    // shrinks by 12 %) and (by default, for libsonata) the spikes not.
    assert!(gzipped(&f, "synapses/tag_field"));
    assert!(!gzipped(&f, "weights/final") && !gzipped(&f, "trials/latency"));
    assert!(!gzipped(&f, "spikes/action_cells/timestamps"));
}

/// Whether `name` has the shuffle and gzip filters (and the checksum, which every dataset has).
fn gzipped(f: &hdf5::File, name: &str) -> bool {
    use hdf5::filters::Filter;
    let filters = f.dataset(name).unwrap().filters();
    let has = |x: Filter| filters.iter().any(|f| std::mem::discriminant(f) == std::mem::discriminant(&x));
    assert!(has(Filter::fletcher32()), "{name}: {filters:?}");
    match (has(Filter::shuffle()), has(Filter::deflate(1))) {
        (true, true) => true,
        (false, false) => false,
        _ => panic!("{name}: shuffle without gzip or the reverse: {filters:?}"),
    }
}

#[test]
fn gzip_spikes_compresses_the_spikes_and_keeps_their_values() {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("models/spiking.toml")).unwrap();
    let opts = RunOptions {
        seed: 4,
        run_index: 0,
        trials: 2,
        shadow: false,
        record_spikes: Some(SpikeTrials::All),
        record_synapses: None,
    };
    let mut spikes = Vec::new();
    for gzip in ["false", "true"] {
        let model =
            Model::from_toml(&text, &[format!("recording.gzip_spikes={gzip}"), "task.max_steps=60".into()]).unwrap();
        let path = scratch(&format!("described-gzip-{gzip}")).join("run.h5");
        api::run_to_file(&model, &opts, &path, false, |_| Control::Continue).unwrap();
        let f = hdf5::File::open(&path).unwrap();
        assert_eq!(gzipped(&f, "spikes/place_cells/timestamps"), gzip == "true");
        let t: Vec<f64> = f.dataset("spikes/place_cells/timestamps").unwrap().read_raw().unwrap();
        let ids: Vec<u64> = f.dataset("spikes/place_cells/node_ids").unwrap().read_raw().unwrap();
        assert!(t.len() > 1000);
        spikes.push((t, ids));
    }
    assert!(spikes[0] == spikes[1], "the same spikes, bit for bit");
}

#[test]
fn the_docs_file_layout_table_is_the_one_the_schema_prints() {
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/file-layout.md")).unwrap();
    let (begin, end) = ("<!-- layout:begin (spikenav layout) -->\n", "<!-- layout:end -->");
    let start = doc.find(begin).expect("docs/file-layout.md has the layout markers") + begin.len();
    let stop = doc[start..].find(end).expect("docs/file-layout.md has the end marker") + start;
    assert_eq!(
        &doc[start..stop],
        schema::layout_table(),
        "docs/file-layout.md is behind record::schema: paste `spikenav layout` between its markers"
    );
}
