/// The online payload weigher on this model's generated code: per tick one evaluation without
/// the payload (`a₀` and the end effector's motion) and six force evaluations with unit wrenches
/// (the wrench-to-actuator map `B`, exact: the forces are affine in the wrench), fed to
/// [`vdcgen_runtime::weigh::Weigher`] (recursive least squares with forgetting). Fixed size, no
/// allocation.
#[derive(Debug, Clone)]
pub struct Weigher {
    inner: vdcgen_runtime::weigh::Weigher,
    solution: Solution,
}

/// Why a tick of the [`Weigher`] failed (its estimate is then left as it was).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WeighError {
    /// The state is outside the model's domain or not finite.
    Domain(DomainError),
    /// The weigher refused an option or an input.
    Weigher(vdcgen_runtime::weigh::WeighError),
}

impl core::fmt::Display for WeighError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            WeighError::Domain(e) => e.fmt(f),
            WeighError::Weigher(e) => e.fmt(f),
        }
    }
}

impl core::error::Error for WeighError {}

/// Unit of the wrench columns of `B`, N and N·m: the differences keep their digits beside
/// forces of 1e5 N (the forces are exactly affine in the wrench, so the size is free).
const WRENCH_UNIT: f64 = 1e3;

impl Weigher {
    /// A weigher that knows nothing yet.
    ///
    /// # Errors
    /// An option out of its range.
    pub fn new(options: vdcgen_runtime::weigh::WeigherOptions) -> Result<Self, WeighError> {
        let inner = vdcgen_runtime::weigh::Weigher::new(options).map_err(WeighError::Weigher)?;
        Ok(Weigher { inner, solution: Solution::ZERO })
    }

    /// One tick: `state`'s measured coordinates, rates and accelerations (its wrench is
    /// ignored: the payload's is what is weighed) and the actuators' measured outputs on the
    /// mechanism (cylinder forces, the piston force less friction, then drive torques).
    ///
    /// Returns `(m, h = m c)`; [`Weigher::estimate`] gives them with their standard deviations.
    ///
    /// # Errors
    /// A state outside the domain, a non-finite input.
    // `f64::from` widens the f32 build's numbers and is the identity in the f64 build.
    #[allow(clippy::useless_conversion)]
    pub fn update(
        &mut self,
        state: &State,
        actuators: &[f64; CYLINDERS + DRIVES],
    ) -> Result<[f64; 4], WeighError> {
        let mut s = *state;
        s.wrench = [0.0; 6];
        evaluate_into(&s, &mut self.solution).map_err(WeighError::Domain)?;
        let sol = &self.solution;
        let mut a0 = [0.0f64; CYLINDERS + DRIVES];
        for (a, x) in a0.iter_mut().zip(sol.actuator_forces.iter().chain(&sol.actuator_torques)) {
            *a = f64::from(*x);
        }
        let mut b = [[0.0f64; 6]; CYLINDERS + DRIVES];
        // Column k of B: the wrench's k-th component set, the others zero.
        #[allow(clippy::needless_range_loop)]
        for k in 0..6 {
            let mut w = s;
            w.wrench[k] = WRENCH_UNIT as _;
            let f = cylinder_forces(&w).map_err(WeighError::Domain)?;
            let t = drive_torques(&w).map_err(WeighError::Domain)?;
            for (i, x) in f.iter().chain(&t).enumerate() {
                b[i][k] = (f64::from(*x) - a0[i]) / WRENCH_UNIT;
            }
        }
        let y: [f64; CYLINDERS + DRIVES] = core::array::from_fn(|i| actuators[i] - a0[i]);
        let wide3 = |v: &[_; 3]| [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])];
        let wide6 = |v: &[_; 6]| core::array::from_fn(|k| f64::from(v[k]));
        let ee = vdcgen_runtime::weigh::EndEffector {
            velocity: wide6(&sol.velocity[END_EFFECTOR]),
            acceleration: wide6(&sol.acceleration[END_EFFECTOR]),
            rotation: sol.rotation[END_EFFECTOR].map(|r| wide3(&r)),
            gravity: wide3(&GRAVITY),
        };
        self.inner.update(&ee, &b, &y).map_err(WeighError::Weigher)
    }

    /// The estimate after the last update, with its standard deviations (a 4 × 4 inverse).
    pub fn estimate(&self) -> vdcgen_runtime::weigh::Estimate {
        self.inner.estimate()
    }

    /// Starts over (a new load).
    pub fn reset(&mut self) {
        self.inner.reset();
    }
}
