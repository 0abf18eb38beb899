//! One cylinder of the plant: how its stroke follows the coordinates (seed eqs. 1–7) and its data
//! from the model file.

use vdcgen_codegen::hydraulics::{Chambers, FrictionConstants, Oil};
use vdcgen_codegen::model::four_bar::{self, FourBarGeometry};

/// How a cylinder's stroke follows the coordinates: the triangle's law of cosines (seed eq. 1),
/// the same on a four-bar's rocker, or a prismatic stroke equal to its coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum StrokeMap {
    Triangle {
        coordinate: usize,
        offset: f64,
        sign: f64,
        l: f64,
        lt: f64,
        x0: f64,
    },
    /// A triangle on the rocker of a four-bar whose output joint is at `offset + sign θ`.
    FourBar {
        coordinate: usize,
        offset: f64,
        sign: f64,
        x0: f64,
        linkage: FourBarGeometry<f64>,
    },
    Prismatic {
        coordinate: usize,
    },
}

impl StrokeMap {
    /// A four-bar's rocker angle φ and `dφ/dθ` at θ (the linkage's closure,
    /// [`four_bar::close`], with a unit coordinate rate).
    fn rocker(
        coordinate: usize,
        offset: f64,
        sign: f64,
        linkage: &FourBarGeometry<f64>,
        theta: &[f64],
    ) -> (f64, f64) {
        let r = four_bar::close(linkage, offset + sign * theta[coordinate], sign, 0.0).rocker;
        (r.pos, r.vel)
    }

    /// `(x, dx/dθ_coordinate)`: `x = √(L² + Lt² + 2 L Lt cos q) − x0` with `q = offset + sign θ`,
    /// `dx/dθ = −sign L Lt sin q/(x + x0)` (seed eqs. 1, 5).
    pub(super) fn at(&self, theta: &[f64]) -> (f64, f64) {
        match *self {
            StrokeMap::Triangle { coordinate, offset, sign, l, lt, x0 } => {
                let (s, c) = (offset + sign * theta[coordinate]).sin_cos();
                let len = (l * l + lt * lt + 2.0 * l * lt * c).sqrt();
                (len - x0, -sign * l * lt * s / len)
            }
            StrokeMap::FourBar { coordinate, offset, sign, x0, linkage } => {
                let (phi, rate) = Self::rocker(coordinate, offset, sign, &linkage, theta);
                let (l, lt) = (linkage.pivot_to_hinge, linkage.rocker_length);
                let (s, c) = phi.sin_cos();
                let len = (l * l + lt * lt + 2.0 * l * lt * c).sqrt();
                (len - x0, -l * lt * s / len * rate)
            }
            StrokeMap::Prismatic { coordinate } => (theta[coordinate], 1.0),
        }
    }

    /// The passive joints' rates per unit coordinate rate, `(dq1/dθ, dq2/dθ)`, of a triangle
    /// (zero for a prismatic stroke). The cylinder's angle at its pivot is the direction of the
    /// tip `p = (L + Lt cos q, Lt sin q)`, `q1 = atan2(py, px)`, so `dq1/dq = Lt (L cos q + Lt)/|p|²`;
    /// the rod's angle at the tip closes the triangle, `q2 = q − q1` (seed eqs. 2, 3, 6, 7), and
    /// `dq/dθ = sign`.
    pub(super) fn passive_rates(&self, theta: &[f64]) -> (f64, f64) {
        match *self {
            StrokeMap::Triangle { coordinate, offset, sign, l, lt, .. } => {
                let c = (offset + sign * theta[coordinate]).cos();
                let d2 = l * l + lt * lt + 2.0 * l * lt * c;
                let a1 = sign * lt * (l * c + lt) / d2;
                (a1, sign - a1)
            }
            // The triangle's passive joints on the rocker, per unit rocker rate times dφ/dθ.
            StrokeMap::FourBar { coordinate, offset, sign, linkage, .. } => {
                let (phi, rate) = Self::rocker(coordinate, offset, sign, &linkage, theta);
                let (l, lt) = (linkage.pivot_to_hinge, linkage.rocker_length);
                let c = phi.cos();
                let d2 = l * l + lt * lt + 2.0 * l * lt * c;
                let a1 = rate * lt * (l * c + lt) / d2;
                (a1, rate - a1)
            }
            StrokeMap::Prismatic { .. } => (0.0, 0.0),
        }
    }

    pub(super) fn coordinate(&self) -> usize {
        match *self {
            StrokeMap::Triangle { coordinate, .. }
            | StrokeMap::FourBar { coordinate, .. }
            | StrokeMap::Prismatic { coordinate } => coordinate,
        }
    }
}

/// One cylinder's data, from the model file.
#[derive(Debug, Clone)]
pub(super) struct CylinderData {
    pub(super) chambers: Chambers<f64>,
    pub(super) valve: [f64; 4],
    pub(super) oil: Oil<f64>,
    pub(super) friction: Option<(FrictionConstants<f64>, [f64; 7])>,
    pub(super) map: StrokeMap,
}
