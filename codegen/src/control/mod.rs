//! The VDC controller (temporary module list until the core helper's `control/mod.rs` lands).

pub mod actuator;
pub mod adapt;
pub mod filter;
