//! Exports of a model to other tools' formats.
//!
//! - [`mjcf`]: MuJoCo's MJCF, the crane as a multibody with its loops closed by equality
//!   constraints, for an independent physics engine and its viewer.
//! - [`fmu`]: the FMI 2.0 co-simulation FMU's variables and `modelDescription.xml` (the binary
//!   is the `vdcgen-fmu` crate), for Simulink, Hopsan, OpenModelica and FMPy.
//!
//! Both write XML through [`xml`]'s one escaping rule.

pub mod fmu;
pub mod mjcf;
pub mod xml;
