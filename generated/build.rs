//! Generates `$OUT_DIR/model.rs` from `model.yaml` (a link to the repository's), or from the file named by the
//! `VDCGEN_MODEL` environment variable, and copies the model text to `$OUT_DIR/model.yaml`
//! (the crate's `MODEL_SOURCE`, which lets the `vdcgen` program run without a model file).
//! The features `analysis` and `controller` choose the function families
//! ([`Config::analysis`], [`Config::controller`]).
//!
//! `VDCGEN_PRECISION=f32` generates single-precision code (`f32` throughout, for
//! single-precision FPUs; the constants folded in `f64` and rounded once); `f64`, the default,
//! is the other value. A precision is a switch, not a feature: features are additive, and two
//! crates asking for different precisions of one `vdcgen-generated` could not both be served.
//! The `vdcgen` program itself needs the `f64` crate.
//!
//! A relative `VDCGEN_MODEL` is read from this crate's directory (`generated/`): cargo runs
//! build scripts there and does not tell them where it was invoked. A file not found there is
//! an error that names the absolute path to set instead.

use std::path::PathBuf;
use vdcgen_codegen::emit::{Config, Precision};
use vdcgen_codegen::model::Model;

fn main() {
    println!("cargo:rerun-if-env-changed=VDCGEN_MODEL");
    // `Config::compile` also gives this crate's rustc a larger stack (`emit::RUSTC_STACK`), so
    // that full debug info of the long generated functions compiles without a profile setting.
    println!("cargo:rerun-if-env-changed=VDCGEN_PRECISION");
    let precision = match std::env::var("VDCGEN_PRECISION").as_deref() {
        Err(_) | Ok("" | "f64") => Precision::F64,
        Ok("f32") => {
            // Said once per build: a workspace build with it set fails in `vdcgen`, not here.
            println!(
                "cargo:warning=VDCGEN_PRECISION=f32: generating single-precision code (the vdcgen program \
                 and its generated engine need the f64 crate and do not build against it)"
            );
            Precision::F32
        }
        Ok(other) => {
            eprintln!("error: VDCGEN_PRECISION={other}: expected `f64` (the default) or `f32`");
            std::process::exit(1);
        }
    };
    let dir = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let model = match std::env::var("VDCGEN_MODEL") {
        Ok(p) => {
            let path = dir.join(&p);
            if !path.is_file() {
                eprintln!(
                    "error: VDCGEN_MODEL={p}: no model file at {} (a relative VDCGEN_MODEL is read from \
                     {}, the generated crate's directory, not from where cargo was invoked); set it \
                     to an absolute path, e.g. VDCGEN_MODEL=\"$PWD/{p}\"",
                    path.display(),
                    dir.display()
                );
                std::process::exit(1);
            }
            path
        }
        // The repository's model.yaml (a link to it, so that the published package holds the
        // file: the `vdcgen` program's default model is this crate's `MODEL_SOURCE`).
        Err(_) => dir.join("model.yaml"),
    };
    println!("cargo:rerun-if-changed={}", model.display());
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    // The math goes through vdcgen-runtime, whose own `std` feature (forwarded by this crate's)
    // picks libm or std.
    let feature = |name: &str| std::env::var_os(format!("CARGO_FEATURE_{name}")).is_some();
    let (unchecked, analysis, controller) =
        (feature("UNCHECKED"), feature("ANALYSIS"), feature("CONTROLLER"));
    // Warnings (implausible magnitudes, no bodies) are shown by cargo; the model builds anyway.
    if let Ok(m) = Model::from_path(&model) {
        for w in &m.warnings {
            for line in w.to_string().lines() {
                println!("cargo:warning={line}");
            }
        }
    }
    if let Err(e) = Config::new()
        .unchecked(unchecked)
        .analysis(analysis)
        .controller(controller)
        .precision(precision)
        .compile(&model, &out)
    {
        // A build script reports by failing: the message is the model error, file and line.
        eprintln!("{e}");
        std::process::exit(1);
    }
    // The text the code was generated from (it parsed above, so it is readable).
    if let Err(e) = std::fs::copy(&model, out.join("model.yaml")) {
        eprintln!("error: cannot copy {} to {}: {e}", model.display(), out.display());
        std::process::exit(1);
    }
}
