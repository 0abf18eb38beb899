//! [`ClosedLoop::snapshot`] and [`ClosedLoop::restore`], which the FMU's `fmi2GetFMUstate` and
//! `fmi2SetFMUstate` are: a run restored goes on bit for bit as it went on after the snapshot,
//! noise included (the generator is part of the state).

use super::*;
use vdcgen::simulate::closed_loop::ClosedLoop;

/// The joint demo with the published sensor noise.
fn noisy(seed: u64) -> LoopOptions {
    let model = model();
    let mut o = LoopOptions::published(&model, Motion::Joint);
    (o.noise, o.seed, o.duration) = (true, seed, 1.0);
    o
}

/// `ticks` ticks from where the loop is: every row.
fn rows(c: &mut ClosedLoop, ticks: usize) -> Vec<Vec<f64>> {
    (0..ticks)
        .map(|_| {
            c.observe().unwrap();
            let r = c.row().to_vec();
            c.advance().unwrap();
            r
        })
        .collect()
}

/// A snapshot taken between a tick's observation and its period (the command held), restored
/// into the same run and into a run of another noise seed: both go on as the original did, bit
/// for bit, over 200 ticks. Negative controls: the run not restored, and the other seed's own
/// run, differ.
#[test]
fn a_restored_loop_goes_on_bit_for_bit() {
    let model = model();
    let mut a = ClosedLoop::new(&model, &noisy(23341)).unwrap();
    rows(&mut a, 300);
    a.observe().unwrap();
    let saved = a.snapshot();
    a.advance().unwrap();
    let first = rows(&mut a, 200);
    a.restore(&saved).unwrap();
    a.advance().unwrap();
    let again = rows(&mut a, 200);
    assert_eq!(difference(&first, &again), 0.0);
    let later = rows(&mut a, 200);
    assert!(difference(&first, &later) > 1e-3, "the negative control");
    // Another seed's run takes the whole state, the noise generator's included.
    let mut b = ClosedLoop::new(&model, &noisy(7)).unwrap();
    rows(&mut b, 300);
    let own = rows(&mut b, 201)[1..].to_vec();
    assert!(difference(&first, &own) > 1e-6, "the other seed's own run");
    b.restore(&saved).unwrap();
    b.advance().unwrap();
    assert_eq!(difference(&first, &rows(&mut b, 200)), 0.0);
}

/// A snapshot of another model's run is refused with a message, not restored in part.
#[test]
fn a_snapshot_of_another_run_is_refused() {
    let model = model();
    let saved = ClosedLoop::new(&model, &noisy(1)).unwrap().snapshot();
    let other =
        Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models/excavator.yaml")).unwrap();
    let mut o = LoopOptions::published(&other, Motion::Joint);
    o.duration = 1.0;
    let mut c = ClosedLoop::new(&other, &o).unwrap();
    let e = c.restore(&saved).expect_err("refused");
    assert!(e.to_string().contains("the snapshot is of another run"), "{e}");
}

use super::pairs::difference;
