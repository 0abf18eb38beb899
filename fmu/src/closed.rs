//! The closed-loop FMU: [`ClosedLoop`], the loop of `vdcgen simulate`, with the model's
//! demonstration motion or the reference inputs (`demo_reference` false).

use vdcgen::codegen::control::layout::Mode;
use vdcgen::export::fmu::{closed_loop_outputs, Settings};
use vdcgen::simulate::closed_loop::{ClosedLoop, LoopSnapshot, Motion};
use vdcgen::simulate::words::Words;

/// A closed-loop run. With the reference inputs, the tick at a communication point depends on
/// them: the loop's state before the point's tick is kept, so that inputs set again at the same
/// point run the tick again from there (as the controller FMU does).
pub struct ClosedRun {
    run: ClosedLoop,
    /// The loop before the current point's tick (when it was observed with given inputs).
    before: LoopSnapshot,
    /// The reference inputs are read (`demo_reference` false).
    given: bool,
    mode: Mode,
    /// The CSV row's columns that are the FMU's outputs.
    outputs: Vec<usize>,
    n: usize,
}

/// A [`ClosedRun`]'s state: the loop's, and the one before the current point's tick.
pub struct ClosedSnapshot {
    run: LoopSnapshot,
    before: LoopSnapshot,
}

impl ClosedSnapshot {
    /// Appends the snapshot as words.
    pub fn write(&self, out: &mut Vec<u64>) {
        self.run.write(out);
        self.before.write(out);
    }

    /// Reads words written by [`ClosedSnapshot::write`] into this snapshot (of the same run).
    pub fn read(&mut self, w: &mut Words<'_>) -> Result<(), String> {
        self.run.read(w).map_err(|e| e.to_string())?;
        self.before.read(w).map_err(|e| e.to_string())
    }
}

impl ClosedRun {
    /// The closed loop of the settings, at time 0.
    pub fn new(s: &Settings) -> Result<ClosedRun, String> {
        let run = ClosedLoop::new(&s.model, &s.options).map_err(|e| e.to_string())?;
        let mode = if s.options.motion == Motion::Cartesian { Mode::Cartesian } else { Mode::Joint };
        Ok(ClosedRun {
            before: run.snapshot(),
            run,
            given: !s.demo_reference,
            mode,
            outputs: closed_loop_outputs(&s.model),
            n: s.model.coordinates.len(),
        })
    }

    /// The outputs at the current point for `inputs` (the reference inputs,
    /// [`vdcgen::export::fmu::variables`]' order), into `out`.
    pub fn outputs(&mut self, inputs: &[f64], out: &mut [f64]) -> Result<(), String> {
        if self.given {
            // The point's tick runs again from its start with the inputs now set.
            if self.run.observed() {
                self.run.restore(&self.before).map_err(|e| e.to_string())?;
            } else {
                self.run.save_into(&mut self.before);
            }
            let n = self.n;
            let r = match self.mode {
                Mode::Joint => [&inputs[..n], &inputs[n..2 * n], &inputs[2 * n..3 * n]],
                Mode::Cartesian => {
                    let c = &inputs[3 * n..];
                    [&c[..3], &c[3..6], &c[6..9]]
                }
            };
            self.run.set_reference(r).map_err(|e| e.to_string())?;
        }
        self.run.observe().map_err(|e| e.to_string())?;
        let row = self.run.row();
        for (o, &k) in out.iter_mut().zip(&self.outputs) {
            *o = row[k];
        }
        Ok(())
    }

    /// Integrates the current point's period and moves to the next point.
    pub fn tick(&mut self) -> Result<(), String> {
        self.run.advance().map_err(|e| e.to_string())
    }

    /// The run's state (allocates).
    pub fn snapshot(&self) -> ClosedSnapshot {
        ClosedSnapshot { run: self.run.snapshot(), before: self.before.clone() }
    }

    /// Back to the state of `s` (a snapshot of this run).
    pub fn restore(&mut self, s: &ClosedSnapshot) -> Result<(), String> {
        self.run.restore(&s.run).map_err(|e| e.to_string())?;
        self.before.clone_from(&s.before);
        Ok(())
    }
}
