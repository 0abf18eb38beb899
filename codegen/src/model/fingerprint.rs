//! The model's fingerprint: a stable hash of everything that affects the numbers, which
//! generated code carries so that it can be matched to the model it came from.

use super::{Joint, Model};

/// FNV-1a over everything numeric and every name: equal for files that differ only in
/// comments, layout or how a number is written.
pub(super) fn fingerprint(m: &Model) -> u64 {
    struct H(u64);
    impl H {
        fn bytes(&mut self, b: &[u8]) {
            for &x in b {
                self.0 ^= u64::from(x);
                self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
            }
        }
        fn f(&mut self, v: f64) {
            self.bytes(&v.to_bits().to_le_bytes());
        }
        fn s(&mut self, s: &str) {
            self.bytes(&(s.len() as u64).to_le_bytes());
            self.bytes(s.as_bytes());
        }
        fn n(&mut self, v: usize) {
            self.bytes(&(v as u64).to_le_bytes());
        }
    }
    let mut h = H(0xcbf2_9ce4_8422_2325);
    h.s(&m.name);
    m.gravity.iter().for_each(|&v| h.f(v));
    for f in &m.frames {
        h.s(&f.name);
        h.n(f.parent.map_or(usize::MAX, |p| p.0));
        f.translation.iter().chain(f.rotation.iter()).for_each(|&v| h.f(v));
        match f.joint {
            Joint::Fixed => h.n(0),
            Joint::Revolute(v) => h.n(1 + 2 * v.0),
            Joint::Prismatic(v) => h.n(2 + 2 * v.0),
        }
    }
    for b in &m.bodies {
        h.s(&b.name);
        h.n(b.frame.0);
        h.f(b.mass);
        b.com.iter().chain(b.inertia.iter()).for_each(|&v| h.f(v));
    }
    for c in &m.cylinders {
        h.s(&c.name);
        [c.bore, c.rod, c.stroke].iter().for_each(|&v| h.f(v));
    }
    for s in &m.structures {
        let r = &s.revolute;
        h.n(r.coordinate);
        h.n(r.cylinder);
        [r.offset, r.sign, r.pivot_to_joint, r.joint_to_tip, r.dead_length, r.rod_offset]
            .iter()
            .for_each(|&v| h.f(v));
        for p in &s.prismatic {
            h.n(p.coordinate);
            h.n(p.cylinder);
        }
        // Only when declared, so that models without linkages keep their fingerprints.
        if let Some(fb) = &r.four_bar {
            h.bytes(b"four_bar");
            fb.output_joint.iter().chain(&fb.output_pin).for_each(|&v| h.f(v));
            [fb.coupler_length, fb.branch].iter().for_each(|&v| h.f(v));
            [fb.output_frame.0, fb.coupler_frame.0, fb.q_output.0, fb.q_coupler.0]
                .iter()
                .for_each(|&v| h.n(v));
        }
    }
    // Only when more than one, so that models of single cylinders keep their fingerprints.
    for (i, c) in m.cylinders.iter().enumerate() {
        if c.count > 1 {
            h.bytes(b"count");
            h.n(i);
            h.n(c.count as usize);
        }
    }
    for c in &m.coordinates {
        h.s(&c.name);
        h.f(c.home);
        // Only when declared, so that models without ranges keep their fingerprints.
        if let Some((lo, hi)) = c.range {
            h.n(1);
            h.f(lo);
            h.f(hi);
        }
    }
    h.n(m.end_effector.0);
    // Only when declared, so that models without drives keep their fingerprints.
    for d in &m.drives {
        h.bytes(b"drive");
        h.s(&d.name);
        h.n(d.coordinate);
        h.n(d.frame.0);
        h.f(d.offset);
        h.f(d.sign);
    }
    // Only when declared, so that models without runtime parameters keep their fingerprints.
    if !m.runtime_bodies.is_empty() {
        h.bytes(b"runtime");
        m.runtime_bodies.iter().for_each(|&k| h.n(k));
    }
    // Only when given, so that models without them keep their fingerprints.
    for (i, c) in m.cylinders.iter().enumerate() {
        if let Some(l) = c.leakage {
            h.bytes(b"leakage");
            h.n(i);
            h.f(l);
        }
        if let Some(f) = &c.friction {
            h.bytes(b"friction");
            h.n(i);
            f.parameters.iter().for_each(|&v| h.f(v));
            [f.bristle, f.standstill, f.softening, f.viscous_scale, f.standstill_filter]
                .iter()
                .for_each(|&v| h.f(v));
        }
    }
    // Only when it differs from the defaults (which follow from the numbers above), so that
    // models without a `controller:` section keep their fingerprints.
    if m.controller != super::ControllerSpec::defaults(m) {
        h.bytes(b"controller");
        controller_numbers(&m.controller, &mut |v| h.f(v));
    }
    // Only when given, so that models without it keep their fingerprints.
    if let Some(d) = &m.joint_damping {
        h.bytes(b"joint_damping");
        d.coordinates.iter().chain(d.passive.iter().flatten()).for_each(|&v| h.f(v));
    }
    h.0
}

/// Every number of a controller's data, in a fixed order (flags as 0/1, `None` as NaN).
fn controller_numbers(c: &super::ControllerSpec, f: &mut impl FnMut(f64)) {
    let flag = |b: bool| if b { 1.0 } else { 0.0 };
    f(c.sample_time);
    f(c.joint_gain.len() as f64);
    c.joint_gain.iter().for_each(|&v| f(v));
    c.cartesian.gain.iter().for_each(|&v| f(v));
    c.cartesian.axes.iter().for_each(|&a| f(flag(a)));
    f(c.cartesian.damping);
    f(c.input_filter.unwrap_or(f64::NAN));
    match c.required_acceleration {
        super::RequiredAcceleration::Analytic => f(0.0),
        super::RequiredAcceleration::Difference { cutoff } => {
            f(1.0);
            f(cutoff);
        }
    }
    f(c.force_rate_filter);
    f(flag(c.adapt));
    fn adaptive<const N: usize>(a: &super::Adaptive<N>, f: &mut impl FnMut(f64)) {
        [a.initial, a.lower, a.upper, a.rate].iter().flatten().for_each(|&v| f(v));
    }
    f(c.bodies.len() as f64);
    for b in &c.bodies {
        b.gain.iter().for_each(|&v| f(v));
        adaptive(&b.parameters, f);
    }
    f(c.cylinders.len() as f64);
    for k in &c.cylinders {
        f(k.position_gain);
        f(k.force_gain);
        adaptive(&k.hydraulic, f);
        adaptive(&k.valve, f);
        adaptive(&k.friction, f);
        f(flag(k.friction_compensation));
    }
}

#[cfg(test)]
mod tests {
    use crate::model::Model;

    fn text() -> String {
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../model.yaml")).unwrap()
    }

    fn fingerprint(text: &str) -> u64 {
        Model::from_str_named(text, "model.yaml").unwrap().fingerprint
    }

    #[test]
    fn comments_layout_and_number_spelling_do_not_count() {
        let text = text();
        let mass = Model::from_str_named(&text, "model.yaml").unwrap().bodies[1].mass;
        let respelt = text.replacen(&format!("mass: {mass}"), &format!("mass: {:e}  # same number", mass), 1);
        assert_ne!(respelt, text);
        let spaced: Vec<String> = text.lines().map(|l| format!("{l}   ")).collect();
        let reindented = format!("# a comment\n\n{}\n\n", spaced.join("\n"));
        let fp = fingerprint(&text);
        assert_eq!(fingerprint(&respelt), fp);
        assert_eq!(fingerprint(&reindented), fp);
    }

    #[test]
    fn every_number_counts() {
        let text = text();
        let model = Model::from_str_named(&text, "model.yaml").unwrap();
        let mass = model.bodies[1].mass;
        let heavier =
            text.replacen(&format!("mass: {mass}"), &format!("mass: {}", mass * (1.0 + f64::EPSILON)), 1);
        let changed = Model::from_str_named(&heavier, "model.yaml").unwrap();
        // The models differ in that one number only, and so do their fingerprints.
        assert_eq!(changed.bodies[1].mass, mass * (1.0 + f64::EPSILON));
        assert_ne!(changed.fingerprint, model.fingerprint);
    }
}
