//! Generates `$OUT_DIR/model.rs` from `../model.yaml`, or from the file named by the
//! `VDCGEN_MODEL` environment variable (relative to this crate's directory).

use std::path::PathBuf;
use vdcgen_codegen::emit::{Config, Math};
use vdcgen_codegen::model::Model;

fn main() {
    println!("cargo:rerun-if-env-changed=VDCGEN_MODEL");
    let dir = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let model = match std::env::var("VDCGEN_MODEL") {
        Ok(p) => dir.join(p),
        Err(_) => dir.join("../model.yaml"),
    };
    println!("cargo:rerun-if-changed={}", model.display());
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    let math = if std::env::var_os("CARGO_FEATURE_STD").is_some() { Math::Std } else { Math::Libm };
    let unchecked = std::env::var_os("CARGO_FEATURE_UNCHECKED").is_some();
    // Warnings (implausible magnitudes, no bodies) are shown by cargo; the model builds anyway.
    if let Ok(m) = Model::from_path(&model) {
        for w in &m.warnings {
            for line in w.to_string().lines() {
                println!("cargo:warning={line}");
            }
        }
    }
    if let Err(e) = Config::new().math(math).unchecked(unchecked).compile(&model, out) {
        // A build script reports by failing: the message is the model error, file and line.
        eprintln!("{e}");
        std::process::exit(1);
    }
}
