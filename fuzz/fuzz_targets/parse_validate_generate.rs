//! Bytes → `vdcgen_codegen::harness::check_bytes`: parse and validate, generate, interpret the
//! traced graph at home and compare it with the generic evaluator there — the same pipeline
//! `tests/all/properties/` runs its inputs and `tests/fuzz_regressions/` through. Nothing may
//! panic, abort or hang; a rejected model is fine, a disagreement is a finding.

#![no_main]

use libfuzzer_sys::fuzz_target;
use vdcgen_codegen::harness;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = harness::check_bytes(data, "fuzz.yaml") {
        assert!(!e.is_finding(), "{e}");
    }
});
