//! `include/vdcgen.h` is what cbindgen makes of the crate today: regenerate it into a string
//! and compare with the committed file (`VDCGEN_BLESS=1` rewrites the file instead).

use std::path::Path;

#[test]
fn header_is_fresh() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    // `with_src` parses the sources (following `mod`) without running `cargo metadata`.
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen parses the crate");
    let mut fresh = Vec::new();
    bindings.write(&mut fresh);
    let fresh = String::from_utf8(fresh).expect("UTF-8 header");
    // The header declares every exported function (a check that parsing followed the modules).
    for name in ["vdcgen_cylinder_forces", "vdcgen_controller_step", "vdcgen_error_message"] {
        assert!(fresh.contains(name), "{name} missing from the generated header");
    }
    let path = dir.join("include/vdcgen.h");
    if std::env::var_os("VDCGEN_BLESS").is_some() {
        std::fs::write(&path, &fresh).expect("write include/vdcgen.h");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "ffi/include/vdcgen.h is stale (or missing): regenerate it with \
         `VDCGEN_BLESS=1 cargo test -p vdcgen-ffi --test header` and commit it"
    );
}
