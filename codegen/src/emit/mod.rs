//! The emitter: from a traced model to formatted, straight-line Rust.
//!
//! [`Config::generate`] runs, in order:
//! 1. the trace of the recursion ([`crate::trace`]) and its [`plan`]: the commented blocks of the
//!    generated code and the names of what they compute;
//! 2. the outputs of the generated functions, one named structure (`outputs.rs`);
//! 3. each function's schedule and names (`function.rs`), with the domain's `if`s
//!    (`checks.rs`);
//! 4. the fixed API around them (`template.rs`), parsed back with `syn` (so malformed output is
//!    an error here, not in the user's build), formatted with `prettyplease`, its comment markers
//!    made comments (`tokens.rs`).
//!
//! The output is deterministic: it depends only on the model's numbers and names.

mod analysis;
mod checks;
pub mod control;
mod docs;
mod function;
mod outputs;
pub mod plan;
mod precision;
pub mod sanitize;
mod template;
mod tokens;

use crate::model::Model;
use crate::trace;
use function::Context;
use outputs::Outputs;
use plan::Names;
use std::fmt;

pub use precision::Precision;

/// Which math the generated code calls for `sin`, `cos`, `sqrt`, `atan2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Math {
    /// `vdcgen_runtime::math`: libm (works in `no_std`, and computes what the generic evaluator
    /// computes, to the bit), or the standard library's functions when `vdcgen-runtime` is
    /// built with its `std` feature.
    #[default]
    Libm,
    /// The standard library's `f64` methods, called directly (the crate that includes the
    /// code must link `std`).
    Std,
}

/// Why code could not be generated.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GenerateError {
    /// The model file is invalid.
    #[error("{0}")]
    Model(#[from] crate::model::ModelErrors),
    /// The model is too large to generate code for ([`crate::limits`]).
    #[error("{0}")]
    TooLarge(#[from] crate::limits::TooLarge),
    /// A model number is not finite, so it has no Rust literal.
    #[error("the model produces a non-finite constant ({0}); check its values")]
    NonFinite(f64),
    /// The emitted tokens did not parse (a bug in vdcgen: please report it).
    #[error("internal error: generated code does not parse: {0}")]
    Parse(String),
    /// Generation was started inside a symbolic trace on the same thread (a caller's bug).
    #[error("{0}")]
    NestedTrace(#[from] crate::symbolic::NestedTrace),
    /// Writing the output failed.
    #[error("cannot write {path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The reason.
        message: String,
    },
}

/// Operation counts of one generated function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OpCounts {
    /// Additions and subtractions.
    pub add: usize,
    /// Multiplications.
    pub mul: usize,
    /// Divisions.
    pub div: usize,
    /// Negations.
    pub neg: usize,
    /// Square roots.
    pub sqrt: usize,
    /// `sin`, `cos`, `atan2` (a `sin_cos` pair counts as two).
    pub trig: usize,
    /// Choices: `abs`, `max`, `min` and `if c > 0 { a } else { b }` (the controller's
    /// saturations and sign switches).
    pub choice: usize,
    /// Longest chain of dependent operations: a lower bound on latency, whatever the core's
    /// width.
    pub critical_path: usize,
}

impl OpCounts {
    /// All operations.
    pub fn total(&self) -> usize {
        self.add + self.mul + self.div + self.neg + self.sqrt + self.trig + self.choice
    }
}

impl fmt::Display for OpCounts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} add, {} mul, {} div, {} neg, {} sqrt, {} trig",
            self.add, self.mul, self.div, self.neg, self.sqrt, self.trig
        )?;
        // Only the controller chooses; the model's functions keep their one-line summary.
        if self.choice > 0 {
            write!(f, ", {} choice", self.choice)?;
        }
        write!(f, " ({} in all; longest dependent chain {})", self.total(), self.critical_path)
    }
}

/// Generated source and what it costs.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The formatted Rust source (items only, suitable for `include!`).
    pub code: String,
    /// Operations of `cylinder_forces`.
    pub forces_ops: OpCounts,
    /// Operations of `evaluate`.
    pub evaluate_ops: OpCounts,
    /// Operations of `derivatives` (the three derivative matrices, `J`, `M` and `h`).
    pub derivatives_ops: OpCounts,
    /// Operations of `forward_dynamics`.
    pub forward_ops: OpCounts,
    /// Operations of `regressor`.
    pub regressor_ops: OpCounts,
    /// Operations of `control_step_joint` (`None` when the controller is left out).
    pub control_joint_ops: Option<OpCounts>,
    /// Operations of `control_step_cartesian` (`None` when the controller is left out).
    pub control_cartesian_ops: Option<OpCounts>,
    /// Nodes in the traced graph before pruning.
    pub graph_nodes: usize,
}

/// Stack size, bytes, for the threads of the rustc that compiles generated code: 256 MiB.
///
/// A generated function is a long straight line of `let`s; with full debug info (the default
/// dev profile) rustc nests one lexical scope per `let` and LLVM's DWARF writer recurses through
/// them, which overflowed rustc's default stack (SIGSEGV) on the forestry crane's `derivatives`
/// (11 000 lets). [`Config::compile`] prints `cargo:rustc-env=RUST_MIN_STACK=` this size when it
/// runs in a build script, so the crate that includes the code compiles without any profile
/// setting: cargo passes the variable to that crate's rustc only, and rustc and std size their
/// threads by it (measured: 256 MiB compiles the forestry crane with every function in a dev
/// build; the memory is reserved, not touched, unless the recursion needs it).
pub const RUSTC_STACK: usize = 256 << 20;

/// Options of the generator, in the spirit of `prost_build::Config`.
///
/// ```no_run
/// // In a build.rs:
/// vdcgen_codegen::emit::Config::new()
///     .compile("model.yaml", std::env::var("OUT_DIR").unwrap())
///     .unwrap();
/// ```
#[derive(Debug, Clone, Default)]
pub struct Config {
    math: Math,
    file_name: Option<String>,
    unchecked: bool,
    no_controller: bool,
    no_analysis: bool,
    precision: Precision,
}

impl Config {
    /// Defaults: libm through `vdcgen_runtime::math`, every function (model functions,
    /// analysis, controller), `f64`, output file `model.rs`.
    pub fn new() -> Self {
        Config::default()
    }

    /// Chooses the math library.
    pub fn math(&mut self, math: Math) -> &mut Self {
        self.math = math;
        self
    }

    /// Also emit `cylinder_forces_unchecked` and `evaluate_into_unchecked`, without the domain
    /// checks (about 10 % faster on the default model; outside the domain they return
    /// meaningless numbers instead of an error).
    pub fn unchecked(&mut self, yes: bool) -> &mut Self {
        self.unchecked = yes;
        self
    }

    /// Whether to emit the VDC controller (`Controller`, `control_step_joint`,
    /// `control_step_cartesian` and their structures; default yes). Leaving it out saves most
    /// of the generated code's compile time when only the model's functions are needed.
    pub fn controller(&mut self, yes: bool) -> &mut Self {
        self.no_controller = !yes;
        self
    }

    /// Whether to emit the analysis functions (`derivatives`, `forward_dynamics`, `regressor`
    /// and their structures; default yes). The model functions (`cylinder_forces`, `evaluate`,
    /// `drive_torques`) are always emitted.
    pub fn analysis(&mut self, yes: bool) -> &mut Self {
        self.no_analysis = !yes;
        self
    }

    /// The number type of the generated code (default [`Precision::F64`]). In
    /// [`Precision::F32`] every `f64` of the output is `f32`: types, literals (folded in `f64`,
    /// rounded once), libm's single-precision functions (`sinf`, `sqrtf`, …) or `f32`'s methods,
    /// and domain tolerances sized for `f32` rounding. The controller, when emitted, is `f32`
    /// too.
    pub fn precision(&mut self, precision: Precision) -> &mut Self {
        self.precision = precision;
        self
    }

    /// Name of the file written by [`Config::compile`] (default `model.rs`).
    pub fn file_name(&mut self, name: impl Into<String>) -> &mut Self {
        self.file_name = Some(name.into());
        self
    }

    /// Reads `model`, generates its code and writes it to `out_dir/model.rs`, returning the
    /// path written. Nothing is written unless generation succeeds completely.
    pub fn compile(
        &self,
        model: impl AsRef<std::path::Path>,
        out_dir: impl AsRef<std::path::Path>,
    ) -> Result<std::path::PathBuf, GenerateError> {
        let m = Model::from_path(model)?;
        let g = self.generate(&m)?;
        // In a build script (cargo sets OUT_DIR and TARGET only there), give the rustc of the
        // crate that includes the code a stack its debug info fits in (see [`RUSTC_STACK`]).
        if std::env::var_os("OUT_DIR").is_some() && std::env::var_os("TARGET").is_some() {
            println!("cargo:rustc-env=RUST_MIN_STACK={RUSTC_STACK}");
        }
        let path = out_dir.as_ref().join(self.file_name.as_deref().unwrap_or("model.rs"));
        std::fs::write(&path, g.code)
            .map_err(|e| GenerateError::Io { path: path.display().to_string(), message: e.to_string() })?;
        Ok(path)
    }

    /// Generates the code of a resolved model.
    ///
    /// ```
    /// use vdcgen_codegen::{emit::Config, model::Model};
    /// let model = Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap();
    /// let g = Config::new().generate(&model).unwrap();
    /// assert!(g.code.starts_with("// @generated by vdcgen"));
    /// assert!(g.code.contains("pub fn cylinder_forces(state: &State)"));
    /// assert!(g.forces_ops.total() < g.evaluate_ops.total());
    /// ```
    pub fn generate(&self, model: &Model) -> Result<Generated, GenerateError> {
        crate::limits::check_generation(model)?;
        let traced = trace::trace(model)?;
        let names = Names::new(model);
        let plan = plan::plan(model, &traced, &names);
        let constants = function::constants(&traced.graph);
        let cx = Context {
            model,
            traced: &traced,
            names: &names,
            plan: &plan,
            math: self.math,
            precision: self.precision,
            constants,
        };
        let outputs = Outputs::of(&traced);
        let all: Vec<_> = outputs.iter().copied().collect();
        let emit = |roots: &[_], checked| function::function(&cx, roots, checked);
        let functions = template::Functions {
            forces: emit(&outputs.actuator_forces, true)?,
            evaluate: emit(&all, true)?,
            // Without drives there is nothing to compute (and nothing to check) for the torques.
            torques: emit(&outputs.actuator_torques, !outputs.actuator_torques.is_empty())?,
            derivatives: function::analysis_function(&cx, &analysis::derivative_roots(&traced.analysis))?,
            forward: function::analysis_function(&cx, &traced.analysis.forward)?,
            regressor: function::analysis_function(&cx, &analysis::regressor_roots(&traced.analysis))?,
            analysis: !self.no_analysis,
            unchecked: match self.unchecked {
                true => Some((emit(&outputs.actuator_forces, false)?, emit(&all, false)?)),
                false => None,
            },
        };
        let control = match self.no_controller {
            false => Some(control::items(model, self.math)?),
            true => None,
        };
        let extra = control.as_ref().map(|c| c.tokens.clone()).unwrap_or_default();
        Ok(Generated {
            code: template::file(&cx, &outputs, &functions, extra)?,
            control_joint_ops: control.as_ref().map(|c| c.joint_ops),
            control_cartesian_ops: control.as_ref().map(|c| c.cartesian_ops),
            forces_ops: functions.forces.ops(),
            evaluate_ops: functions.evaluate.ops(),
            derivatives_ops: functions.derivatives.ops(),
            forward_ops: functions.forward.ops(),
            regressor_ops: functions.regressor.ops(),
            graph_nodes: traced.graph.nodes().len(),
        })
    }
}
