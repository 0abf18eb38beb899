//! The fail-safe rule and the projection of the estimates.

use super::common::{all_models, coordinate_ranges};
use super::{get, joint_reference, measurement, put, states};
use vdcgen::sampling::Rng;
use vdcgen_codegen::control::checks::{ControlError, Refusal};
use vdcgen_codegen::control::layout::{Group, Mode};
use vdcgen_codegen::control::step::{self, ControlScratch, StepInput, StepOutput};
use vdcgen_codegen::eval::control::GenericController;
use vdcgen_runtime::ControlGroup;

/// Bit-identical slices.
fn same(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// A NaN coordinate, a pressure outside [0, 2 pS], a coordinate outside its range: the typed
/// error naming the field and index, the state unchanged, the safe command all zeros. Then
/// random garbage (huge, infinite, NaN values sprinkled into valid inputs): every tick either
/// succeeds with a finite command or fails with the state unchanged. Negative control: the raw
/// step on a NaN coordinate does give a NaN command (the checks are what keep it out).
#[test]
fn bad_inputs_give_the_safe_command() {
    for named in all_models() {
        let model = &named.model;
        let mut c = GenericController::new(model, Mode::Joint);
        let l = c.layout().clone();
        let s = &states(model, 3)[0];
        let good_m = measurement(&l, model, &s.theta, &s.theta_dot);
        let good_r = joint_reference(&l, &s.theta, &s.theta_dot, &s.theta_ddot);
        c.step(&good_m, &good_r).expect("a valid tick");
        let before = c.state().to_vec();
        let refuse = |c: &mut GenericController, m: &[f64], r: &[f64]| -> ControlError {
            let e = c.step(m, r).expect_err("refused");
            assert!(same(c.state(), &before), "{}: state changed by {e}", named.name);
            assert!(c.safe_command().iter().all(|&u| u == 0.0));
            e
        };
        let mut m = good_m.clone();
        put(&l, Group::Measurement, &mut m, "theta", &{
            let mut t = s.theta.clone();
            t[0] = f64::NAN;
            t
        });
        let e = refuse(&mut c, &m, &good_r);
        assert!(
            matches!(e, ControlError::Refused(Refusal::NonFinite { field: "theta", index: 0, .. })),
            "{e}"
        );
        // Negative control: the unchecked step lets the NaN through.
        let mut scratch = ControlScratch::new(c.plan());
        let (mut next, mut cmd) = (c.state().to_vec(), vec![0.0; l.len(Group::Command)]);
        let input = StepInput { config: c.config(), state: c.state(), measurement: &m, reference: &good_r };
        step::step(c.plan(), &mut scratch, &input, &mut StepOutput { state: &mut next, command: &mut cmd });
        assert!(cmd.iter().any(|x| x.is_nan()), "{}: negative control", named.name);

        let ranges = coordinate_ranges(model);
        let mut m = good_m.clone();
        let mut t = s.theta.clone();
        t[0] = ranges[0].1 + 1e-3;
        put(&l, Group::Measurement, &mut m, "theta", &t);
        let e = refuse(&mut c, &m, &good_r);
        assert!(
            matches!(e, ControlError::Refused(Refusal::OutOfRange { field: "theta", index: 0, .. })),
            "{e}"
        );
        if let Some(h) = model.hydraulics.filter(|_| l.hydraulic > 0) {
            let mut m = good_m.clone();
            let mut p = get(&l, Group::Measurement, &good_m, "pressure_b").to_vec();
            p[l.hydraulic - 1] = 2.0 * h.supply_pressure * (1.0 + 1e-9);
            put(&l, Group::Measurement, &mut m, "pressure_b", &p);
            let e = refuse(&mut c, &m, &good_r);
            assert!(
                matches!(e, ControlError::Refused(Refusal::OutOfRange { field: "pressure_b", .. })),
                "{e}"
            );
            assert!(e.to_string().contains("pressure_b"), "{e}");
            put(&l, Group::Measurement, &mut m, "pressure_b", &[-1.0; 1].repeat(l.hydraulic));
            refuse(&mut c, &m, &good_r);
        }
        let mut r = good_r.clone();
        r[l.len(Group::Reference) - 1] = f64::INFINITY;
        let e = refuse(&mut c, &good_m, &r);
        assert!(
            matches!(e, ControlError::Refused(Refusal::NonFinite { group: ControlGroup::Reference, .. })),
            "{e}"
        );

        // The model functions' rule and slack: twice the slack beyond either end of the first
        // coordinate's range is refused, naming the range itself; half the slack beyond is
        // not refused for its coordinate (the step may still fail for another reason).
        let (lo, hi) = vdcgen_codegen::vdc::domain::accepted_ranges(model)[0];
        let slack = vdcgen_codegen::domain_rule::COORDINATE_TOLERANCE;
        for (end, dir) in [(lo, -1.0), (hi, 1.0)] {
            let mut m = good_m.clone();
            let mut t = s.theta.clone();
            t[0] = end + dir * 2.0 * slack;
            put(&l, Group::Measurement, &mut m, "theta", &t);
            let e = refuse(&mut c, &m, &good_r);
            let want = ControlError::Refused(Refusal::OutOfRange {
                group: ControlGroup::Measurement,
                field: "theta",
                index: 0,
                value: t[0],
                min: lo,
                max: hi,
            });
            assert_eq!(e, want, "{}", named.name);
        }
        for (end, dir) in [(lo, -1.0), (hi, 1.0)] {
            let mut m = good_m.clone();
            let mut t = s.theta.clone();
            t[0] = end + dir * 0.5 * slack;
            put(&l, Group::Measurement, &mut m, "theta", &t);
            if let Err(e) = c.step(&m, &good_r) {
                assert!(
                    !matches!(e, ControlError::Refused(Refusal::OutOfRange { field: "theta", .. })),
                    "{}: {e}",
                    named.name
                );
            }
        }

        // Random garbage.
        let mut rng = Rng::new(99);
        let junk = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300, 1e30, 0.0];
        let (mut ok, mut refused) = (0, 0);
        for _ in 0..300 {
            let (mut m, mut r) = (good_m.clone(), good_r.clone());
            for v in m.iter_mut().chain(r.iter_mut()) {
                if rng.next_f64() < 0.1 {
                    *v = junk[(rng.next_u64() % junk.len() as u64) as usize];
                }
            }
            let before = c.state().to_vec();
            match c.step(&m, &r) {
                Ok(cmd) => {
                    assert!(cmd.iter().all(|x| x.is_finite()), "{}: a non-finite command", named.name);
                    assert!(c.state().iter().all(|x| x.is_finite()), "{}: a non-finite state", named.name);
                    ok += 1;
                }
                Err(_) => {
                    assert!(same(c.state(), &before));
                    refused += 1;
                }
            }
        }
        assert!(ok > 0 && refused > 0, "{}: {ok} ok, {refused} refused", named.name);
    }
}

/// Over long runs of random measurements and references with the adaptation rates raised
/// 10⁴-fold (so the bounds are hit), every estimate stays in `[lower, upper]` at every tick.
/// Negative control: the unclamped trapezoid from the same signals leaves the bounds.
#[test]
fn estimates_never_leave_their_bounds() {
    for named in all_models() {
        let model = &named.model;
        let c = GenericController::new(model, Mode::Joint);
        let l = c.layout().clone();
        let mut config = c.config().to_vec();
        for part in ["body", "hydraulic", "valve", "friction"] {
            for i in l.range(Group::Config, &format!("{part}_rate")) {
                config[i] *= 1e4;
            }
        }
        let mut c = c.with_values(config).expect("config");
        let ranges = coordinate_ranges(model);
        let mut rng = Rng::new(1234);
        let (mut escapes, mut ticks) = (0usize, 0usize);
        for s in states(model, 4).iter().take(4) {
            c.reset();
            for _ in 0..250 {
                let theta: Vec<f64> = ranges.iter().map(|&(lo, hi)| rng.range(lo, hi)).collect();
                let theta_dot: Vec<f64> = theta.iter().map(|_| rng.symmetric(3.0)).collect();
                let desired: Vec<f64> = theta.iter().map(|x| x + rng.symmetric(0.2)).collect();
                let mut m = measurement(&l, model, &theta, &theta_dot);
                if let Some(h) = model.hydraulics.filter(|_| l.hydraulic > 0) {
                    let p: Vec<f64> = (0..l.hydraulic).map(|_| rng.range(0.0, h.supply_pressure)).collect();
                    put(&l, Group::Measurement, &mut m, "pressure_a", &p);
                }
                let r = joint_reference(&l, &desired, &s.theta_dot, &s.theta_ddot);
                let before = c.state().to_vec();
                if c.step(&m, &r).is_err() {
                    continue;
                }
                ticks += 1;
                let (cfg, st) = (c.config(), c.state());
                for part in ["body", "hydraulic", "valve", "friction"] {
                    let est = get(&l, Group::State, st, &format!("{part}_estimate"));
                    let sig = get(&l, Group::State, st, &format!("{part}_signal"));
                    let prev = get(&l, Group::State, &before, &format!("{part}_estimate"));
                    let prev_sig = get(&l, Group::State, &before, &format!("{part}_signal"));
                    let lo = get(&l, Group::Config, cfg, &format!("{part}_lower"));
                    let hi = get(&l, Group::Config, cfg, &format!("{part}_upper"));
                    let rate = get(&l, Group::Config, cfg, &format!("{part}_rate"));
                    let half = 0.5 * get(&l, Group::Config, cfg, "sample_time")[0];
                    for i in 0..est.len() {
                        assert!(
                            est[i] >= lo[i] && est[i] <= hi[i],
                            "{}: {part}[{i}] = {} left [{}, {}]",
                            named.name,
                            est[i],
                            lo[i],
                            hi[i]
                        );
                        let free = prev[i] + rate[i] * half * (sig[i] + prev_sig[i]);
                        if free < lo[i] || free > hi[i] {
                            escapes += 1;
                        }
                    }
                }
            }
        }
        eprintln!("{}: {ticks} ticks, unclamped escapes {escapes}", named.name);
        assert!(ticks > 500, "{}: only {ticks} ticks", named.name);
        assert!(escapes > 0, "{}: the bounds were never active", named.name);
    }
}
