//! Reading the numbers of the model file: scalars (numbers or expressions over the constants),
//! vectors, matrices, ranges and rotations.
//!
//! A value that cannot be read is reported and becomes NaN, so resolution goes on and every
//! later check that needs it stays silent (checks only look at finite numbers).

use super::context::Ctx;
use super::error::ModelError;
use super::expr::{Expr, ExprError};
use super::schema::{self, Num, Rotation};
use super::show::expr_message;
use super::suggest::one_of;
use super::warning::implausible;
use nalgebra::{Matrix3, Vector3};

/// Smallest segment length accepted, m.
const MIN_LENGTH: f64 = 1e-6;

impl Ctx {
    /// Evaluates a scalar; on error records it and returns NaN so resolution can go on.
    pub(super) fn num(&mut self, n: &Num, path: &str) -> f64 {
        // A field written as just a constant's name keeps that name for the generated code.
        if let Num::Expr(src) = n {
            if self.constants.contains_key(src.trim()) {
                self.named_fields.insert(path.to_string(), src.trim().to_string());
            }
        }
        let (value, src) = match n {
            Num::Value(v) => (Ok(*v), None),
            Num::Expr(src) => match Expr::parse(src) {
                Ok(e) if e.identifiers().iter().any(|k| self.failed.contains(*k)) => return f64::NAN,
                parsed => (parsed.and_then(|e| e.eval(&|k| self.constants.get(k).copied())), Some(src)),
            },
        };
        match value {
            Ok(v) if v.is_finite() => {
                if let Some(w) = implausible(path, v) {
                    self.warn(w);
                }
                v
            }
            Ok(v) => {
                self.error(ModelError::at(path, format!("value is {v}")).expected("a finite number"));
                f64::NAN
            }
            Err(e) => {
                let expected = match &e {
                    ExprError::UndefinedConstant { name, .. } => {
                        let mut known: Vec<&str> = self.constants.keys().map(String::as_str).collect();
                        known.sort_unstable();
                        format!("a constant defined under `constants:`: {}", one_of(name, &known))
                    }
                    _ => "a number or an expression such as `atan2(374.261, 935)`".into(),
                };
                self.error(
                    ModelError::at(path, expr_message(&e, src.map_or("", String::as_str))).expected(expected),
                );
                f64::NAN
            }
        }
    }

    /// A scalar that must be > 0; `what` names it in the message ("bore").
    pub(super) fn positive(&mut self, n: &Num, path: &str, what: &str) -> f64 {
        let v = self.num(n, path);
        if v.is_finite() && v <= 0.0 {
            self.error(
                ModelError::at(path, format!("{what} must be positive, found {v}"))
                    .expected(format!("a {what} > 0")),
            );
        } else if what == "length" && v.is_finite() && v < MIN_LENGTH {
            // A sub-micrometre lever arm would divide forces by almost nothing.
            self.error(
                ModelError::at(path, format!("length {v} m is too small to be a lever arm"))
                    .expected("a length of at least 1 µm"),
            );
        }
        v
    }

    /// A 3-vector `[x, y, z]`; the elements are at `path[0]` … `path[2]`.
    pub(super) fn vec3(&mut self, v: &schema::Vec3, path: &str) -> Vector3<f64> {
        Vector3::new(
            self.num(&v[0], &format!("{path}[0]")),
            self.num(&v[1], &format!("{path}[1]")),
            self.num(&v[2], &format!("{path}[2]")),
        )
    }

    /// The constant names of a vector read by [`Ctx::vec3`] at `path` (see
    /// [`super::Model::named_fields`]).
    pub(super) fn vec3_names(&self, path: &str) -> [Option<String>; 3] {
        std::array::from_fn(|i| self.named_fields.get(&format!("{path}[{i}]")).cloned())
    }

    /// A 3×3 matrix given by rows; element (i, j) is at `path[i][j]`.
    pub(super) fn mat3(&mut self, m: &[schema::Vec3; 3], path: &str) -> Matrix3<f64> {
        let rows: Vec<Vector3<f64>> = (0..3).map(|i| self.vec3(&m[i], &format!("{path}[{i}]"))).collect();
        Matrix3::from_rows(&[rows[0].transpose(), rows[1].transpose(), rows[2].transpose()])
    }

    /// An optional `[min, max]`: both finite and `min < max`, else `None` (reported).
    pub(super) fn range(&mut self, r: &Option<[Num; 2]>, path: &str, unit: &str) -> Option<(f64, f64)> {
        let [a, b] = r.as_ref()?;
        let (lo, hi) = (self.num(a, &format!("{path}[0]")), self.num(b, &format!("{path}[1]")));
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        if lo >= hi {
            self.error(
                ModelError::at(
                    path,
                    format!("range [{lo}, {hi}] {unit} is empty: its minimum is not below its maximum"),
                )
                .expected("`[min, max]` with min < max"),
            );
            return None;
        }
        Some((lo, hi))
    }

    /// A rotation parent→frame (the identity when not given): a proper orthonormal matrix, or
    /// an angle about one axis.
    pub(super) fn rotation(&mut self, r: &Option<Rotation>, path: &str) -> Matrix3<f64> {
        match r {
            None => Matrix3::identity(),
            Some(Rotation::Matrix(m)) => {
                let m = self.mat3(m, path);
                if m.iter().all(|v| v.is_finite()) {
                    let err = (m.transpose() * m - Matrix3::identity()).abs().max();
                    if err > 1e-6 {
                        self.error(
                            ModelError::at(
                                path,
                                format!("rotation matrix is not orthonormal (largest |RᵀR − I| = {err:.2e})"),
                            )
                            .expected("rows of a rotation matrix, orthonormal within 1e-6"),
                        );
                    } else if m.determinant() < 0.0 {
                        self.error(
                            ModelError::at(
                                path,
                                format!(
                                    "rotation matrix has determinant {:.6}: a reflection, not a rotation",
                                    m.determinant()
                                ),
                            )
                            .expected("a proper rotation, determinant +1 (flip the sign of one row)"),
                        );
                    }
                }
                m
            }
            Some(Rotation::Axis(a)) => {
                let given = [(&a.x, 'x'), (&a.y, 'y'), (&a.z, 'z')];
                let set: Vec<_> = given.iter().filter(|(v, _)| v.is_some()).collect();
                if set.len() != 1 {
                    self.error(
                        ModelError::at(
                            path,
                            format!("an axis rotation names exactly one axis, this one names {}", set.len()),
                        )
                        .expected("`{ z: angle }` (or x or y), or a 3×3 matrix"),
                    );
                    return Matrix3::identity();
                }
                let (value, axis) = set[0];
                let angle = match value {
                    Some(v) => self.num(v, &format!("{path}.{axis}")),
                    None => 0.0,
                };
                let unit = match axis {
                    'x' => Vector3::x_axis(),
                    'y' => Vector3::y_axis(),
                    _ => Vector3::z_axis(),
                };
                *nalgebra::Rotation3::from_axis_angle(&unit, angle).matrix()
            }
        }
    }
}
