//! A pair of identical cylinders (`count: 2`) against the one cylinder of the same areas a user
//! would write by hand: the full excavator's twin boom cylinders, Ø105/75 mm with 2 L of hose per
//! chamber each, against one Ø(√2·105)/(√2·75) mm cylinder with 4 L. The hand-written cylinder
//! shares no code with `count` (it is read like every other cylinder); the two must give the
//! same closed loop, column by column.

use super::*;

fn path() -> &'static str {
    concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models/excavator_full.yaml")
}

/// The boom cylinder's lines in the model file, and what replaces them.
const PAIR: &str = "    count: 2\n    bore: 0.105\n    rod: 0.075\n";
const EQUIVALENT: &str = "    bore: sqrt(2) * 0.105\n    rod: sqrt(2) * 0.075\n";
const PAIR_HOSES: &str = "hose_volumes: [2e-3, 2e-3]";
const EQUIVALENT_HOSES: &str = "hose_volumes: [4e-3, 4e-3]";

/// One second of the joint demo under VDC, exact parameters: every row.
fn run(text: &str) -> (Model, Vec<Vec<f64>>) {
    let model = Model::from_str_named(text, path()).unwrap();
    let mut o = LoopOptions::published(&model, Motion::Joint);
    (o.duration, o.uncertainty) = (1.0, Uncertainty::None);
    let mut rows = Vec::new();
    closed_loop::run(&model, &o, &mut |r, _| {
        rows.push(r.to_vec());
        Ok(())
    })
    .unwrap();
    (model, rows)
}

/// The largest difference of two runs over every column, relative to the column's largest
/// magnitude.
pub(super) fn difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut worst = 0.0f64;
    for c in 0..a[0].len() {
        let scale = a.iter().map(|r| r[c].abs()).fold(0.0, f64::max).max(1e-300);
        for (ra, rb) in a.iter().zip(b) {
            if ra[c].is_finite() || rb[c].is_finite() {
                worst = worst.max((ra[c] - rb[c]).abs() / scale);
            }
        }
    }
    worst
}

/// Measured: the two runs agree to 7.9e-15 relative over 1000 ticks (the areas' rounding,
/// (√2·d)² ≠ 2d²); tolerance 1e-13. Negative control: a single Ø105 mm cylinder (`count` left
/// out) misses by 0.45.
#[test]
fn a_cylinder_pair_runs_as_one_cylinder_of_its_areas() {
    let text = std::fs::read_to_string(path()).unwrap();
    assert!(text.contains(PAIR) && text.contains(PAIR_HOSES), "the model file's boom cylinder changed");
    let equivalent = text.replace(PAIR, EQUIVALENT).replace(PAIR_HOSES, EQUIVALENT_HOSES);
    let single = text.replace("    count: 2\n", "");
    let (model, pair) = run(&text);
    let (_, hand) = run(&equivalent);
    let (_, one) = run(&single);
    let worst = difference(&pair, &hand);
    let control = difference(&pair, &one);
    eprintln!("pair against its equivalent {worst:e}; against one cylinder {control:e}");
    assert!(worst < 1e-13, "{worst:e}");
    assert!(control > 1e-3, "negative control {control:e}");
    // The pair's areas are its two cylinders'.
    let boom = model.cylinders.iter().find(|c| c.name == "boom").unwrap();
    let area = std::f64::consts::FRAC_PI_4 * 0.105 * 0.105;
    assert!((boom.piston_area() - 2.0 * area).abs() < 1e-15, "{}", boom.piston_area());
}
