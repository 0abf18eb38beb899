//! Nothing: the package holds the criterion benchmark `engines.rs`
//! (`cargo bench -p vdcgen-benches`).
