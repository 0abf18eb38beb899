//! The continuous state's layout ([`Layout`]) and the energy integrals it carries ([`Work`]).

#[cfg(doc)]
use super::{Plant, PressureLimit};

/// Indices of the energy integrals in the continuous state, after the physical states; each is
/// `∫ power dt`, J, integrated by the same steps as the state (so their sum is exact to the
/// integrator's order, vdc-control.md §3 has no such bookkeeping: this is vdcgen's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(usize)]
pub enum Work {
    /// Hydraulic energy in: `Σ pS Q_supply − pR Q_return` over the valves.
    HydraulicIn,
    /// Orifice (valve) losses: `Σ Δp Q` over the metering edges.
    Valve,
    /// Internal leakage loss `Σ c_l (pa − pb)²`.
    Leakage,
    /// Energy put into compressing the oil, `Σ p V ṗ / β` over the chambers (ṗ of the
    /// continuity equations, before any pressure limit).
    Compression,
    /// Work of the piston forces on the pistons, `Σ f_p ẋ`.
    Piston,
    /// Friction loss `Σ f_f ẋ`.
    Friction,
    /// Work absorbed by the end stops, `−Σ f_stop ẋ`.
    EndStop,
    /// Joint damping loss `Σ c q̇²` over the damped joints (`= −Q·θ̇`, [`Plant::damping_force`]).
    Damping,
    /// Mechanical work delivered to the mechanism, `Σ F ẋ` with `F = f_p − f_f + f_stop`,
    /// plus the drives' `Σ τ q̇`.
    Delivered,
    /// What the pressure limit (a stand-in for relief and cavitation, vdc-control.md §3.3) did
    /// to the oil's energy of [`Plant::compression_energy`], with the opposite sign: `Σ Δp V`
    /// over the clamps (`Δp` = clamped minus integrated pressure), and for
    /// [`PressureLimit::Smooth`] `Σ (ṗ_limited − ṗ) V` over time.
    Limit,
    /// Net oil volume pumped into the chambers, `Σ (Qa + Qb)`, m³ (not J): the closed-form
    /// compression energy of [`Plant::compression_energy`] needs it.
    Volume,
}

/// Number of [`Work`] integrals.
pub const WORK_COUNT: usize = 11;

/// Where each part of the continuous state lives in the flat vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Coordinates n.
    pub coordinates: usize,
    /// Cylinders c.
    pub cylinders: usize,
}

impl Layout {
    /// θ.
    pub fn theta(&self) -> std::ops::Range<usize> {
        0..self.coordinates
    }
    /// θ̇.
    pub fn theta_dot(&self) -> std::ops::Range<usize> {
        self.coordinates..2 * self.coordinates
    }
    /// Start of cylinder block `k` (0 pa, 1 pb, 2 spool, 3 spool rate).
    fn block(&self, k: usize) -> usize {
        2 * self.coordinates + k * self.cylinders
    }
    /// pa per cylinder.
    pub fn pa(&self) -> std::ops::Range<usize> {
        self.block(0)..self.block(1)
    }
    /// pb per cylinder.
    pub fn pb(&self) -> std::ops::Range<usize> {
        self.block(1)..self.block(2)
    }
    /// Spool position u_v per cylinder.
    pub fn spool(&self) -> std::ops::Range<usize> {
        self.block(2)..self.block(3)
    }
    /// Spool rate per cylinder.
    pub fn spool_rate(&self) -> std::ops::Range<usize> {
        self.block(3)..self.block(4)
    }
    /// Index of an energy integral.
    pub fn work(&self, w: Work) -> usize {
        self.block(4) + w as usize
    }
    /// Length of the physical state (without the energy integrals).
    pub fn physical(&self) -> usize {
        self.block(4)
    }
    /// Length of the whole continuous state.
    pub fn len(&self) -> usize {
        self.block(4) + WORK_COUNT
    }
    /// Never empty (the energy integrals are always there).
    pub fn is_empty(&self) -> bool {
        false
    }
}
