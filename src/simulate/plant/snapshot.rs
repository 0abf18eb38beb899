//! The plant's discrete state as data ([`PlantSnapshot`]): what a saved simulation needs beside
//! the continuous state, without the engine (a boxed trait object, not cloneable) or the
//! scratch buffers.

use super::{Plant, PlantError};
use crate::simulate::words::{put_slice, Words, WordsError};

/// The plant's discrete state: the held valve command samples, the held drive torques and the
/// friction states (per cylinder `[previous, current]`, per drive, per cylinder `[z, w]`).
#[derive(Debug, Clone, PartialEq)]
pub struct PlantSnapshot {
    command: Vec<[f64; 2]>,
    torque: Vec<f64>,
    friction_state: Vec<[f64; 2]>,
}

impl Plant {
    /// The discrete state now (allocates the snapshot; [`Plant::save_into`] reuses one).
    pub fn snapshot(&self) -> PlantSnapshot {
        PlantSnapshot {
            command: self.command.clone(),
            torque: self.torque.clone(),
            friction_state: self.friction_state.clone(),
        }
    }

    /// The discrete state now, into a snapshot of this plant (no allocation).
    pub fn save_into(&self, s: &mut PlantSnapshot) {
        s.command.clone_from(&self.command);
        s.torque.clone_from(&self.torque);
        s.friction_state.clone_from(&self.friction_state);
    }

    /// Back to the discrete state of `s` (a snapshot of a plant of the same model). The last
    /// forward dynamics' key is dropped, so the next evaluation computes θ̈ afresh: the same
    /// inputs give the same bits either way.
    pub fn restore(&mut self, s: &PlantSnapshot) -> Result<(), PlantError> {
        let l = self.layout;
        for (what, got, expected) in [
            ("snapshot's valve commands", s.command.len(), l.cylinders),
            ("snapshot's drive torques", s.torque.len(), self.drives),
            ("snapshot's friction states", s.friction_state.len(), l.cylinders),
        ] {
            if got != expected {
                return Err(PlantError::Length { what, got, expected });
            }
        }
        self.command.copy_from_slice(&s.command);
        self.torque.copy_from_slice(&s.torque);
        self.friction_state.copy_from_slice(&s.friction_state);
        self.dynamics_key.clear();
        Ok(())
    }
}

impl PlantSnapshot {
    /// Appends the snapshot as words ([`crate::simulate::words`]).
    pub fn write(&self, out: &mut Vec<u64>) {
        put_slice(out, self.command.as_flattened());
        put_slice(out, &self.torque);
        put_slice(out, self.friction_state.as_flattened());
    }

    /// Reads words written by [`PlantSnapshot::write`] into this snapshot (of the same plant).
    pub fn read(&mut self, w: &mut Words<'_>) -> Result<(), WordsError> {
        w.slice(self.command.as_flattened_mut())?;
        w.slice(&mut self.torque)?;
        w.slice(self.friction_state.as_flattened_mut())
    }
}
