//! Where everything of the drawing goes: the manipulator's parts in world coordinates
//! ([`Geometry`]: links, cylinders, pins, centres of mass, frames), their scale to drawing
//! units ([`Scale`]) and the greedy placement of labels ([`Labels`]). Pure functions of the
//! model and the frames' poses; `svg.rs` writes what they compute.

use std::collections::BTreeMap;

use crate::codegen::model::{Joint, Model};

/// A point in drawing units (px, y down).
pub(super) type P2 = [f64; 2];

/// Length of the drawn frame axes, px.
pub(super) const AXIS_LEN: f64 = 26.0;
/// Font size of frame labels, px.
pub(super) const LABEL_FONT: f64 = 11.0;
/// Radius of the centre-of-mass symbol, px.
pub(super) const COM_R: f64 = 6.5;
/// Radius of a joint pin, px.
pub(super) const PIN_R: f64 = 4.5;
/// Radius of the end-effector ring, px.
pub(super) const EE_R: f64 = 13.0;
/// Drawn cylinder widths are this many times the real diameters.
pub(super) const CYL_WIDTH_FACTOR: f64 = 2.0;
/// Thickness of a link plate, m (clamped to a readable number of px).
pub(super) const LINK_WIDTH: f64 = 0.07;
/// Largest extent of the mechanism in the drawing, px.
pub(super) const TARGET_EXTENT: f64 = 1100.0;
/// Margin around everything, px.
pub(super) const MARGIN: f64 = 18.0;

/// The ground line under the base, metres.
pub(super) struct Ground {
    /// Height of the line.
    pub(super) y: f64,
    /// Left end.
    pub(super) x0: f64,
    /// Right end.
    pub(super) x1: f64,
}

/// A moving rigid link: its name, the frames it carries and the points its plate spans (m).
pub(super) struct Link {
    /// `lift link`, `telescope`, … (from the structures' names).
    pub(super) name: String,
    /// Indices of the frames rigidly attached to it.
    pub(super) frames: Vec<usize>,
    /// Indices of the bodies it carries.
    pub(super) bodies: Vec<usize>,
    /// World x–y points its plate covers (the ends of its segments).
    pub(super) points: Vec<[f64; 2]>,
}

/// One cylinder: barrel and rod as world segments.
pub(super) struct CylinderDraw {
    /// Index of the cylinder in the model.
    pub(super) cylinder: usize,
    /// Swings on pins at both ends (a triangle cylinder): the rod is drawn with an eye.
    pub(super) pinned: bool,
    /// From the cylinder frame along its x axis to the barrel's end, world, m.
    pub(super) barrel: ([f64; 3], [f64; 3]),
    /// From the rod frame to the frame the rod pushes, world, m.
    pub(super) rod: ([f64; 3], [f64; 3]),
}

/// Everything drawn, in world coordinates (m).
pub(super) struct Geometry {
    /// Indices of the bodies fixed to the base.
    pub(super) base_bodies: Vec<usize>,
    /// The ground line under the base.
    pub(super) ground: Ground,
    /// World x–y points the base plate covers.
    pub(super) base_plate: Vec<[f64; 2]>,
    /// The moving links, in the order of their first frame.
    pub(super) links: Vec<Link>,
    /// Every cylinder, structure by structure (revolute segment, then prismatic ones).
    pub(super) cylinders: Vec<CylinderDraw>,
    /// Frames drawn as a joint pin: revolute joints and triangle tips, one per place.
    pub(super) pins: Vec<usize>,
    /// Every body's centre of mass, world, m (model order).
    pub(super) coms: Vec<[f64; 3]>,
    /// Every frame's origin and projected axes (model order).
    pub(super) frames: Vec<FrameMark>,
}

/// One frame as drawn: its origin and the world x–y components of its x and y axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct FrameMark {
    /// World x–y of the origin, m.
    pub(super) origin: [f64; 2],
    /// World x–y components of the frame's x axis and of its y axis (unit vectors projected).
    pub(super) axes: [[f64; 2]; 2],
}

/// World metres to drawing units: the mechanism's largest extent becomes [`TARGET_EXTENT`] px,
/// x right, y down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Scale {
    /// Drawing units per metre.
    pub(super) px_per_m: f64,
    /// The mechanism's largest extent, m (1 when it has none).
    pub(super) extent: f64,
}

impl Scale {
    /// The scale that fits everything of `geo`.
    pub(super) fn fit(geo: &Geometry) -> Scale {
        let mut ext = BBox::default();
        for p in geo.all_points() {
            ext.add(p);
        }
        let extent = (ext.max[0] - ext.min[0]).max(ext.max[1] - ext.min[1]);
        let extent = if extent.is_finite() && extent > 1e-9 { extent } else { 1.0 };
        Scale { px_per_m: TARGET_EXTENT / extent, extent }
    }

    /// A world x–y point in drawing units (y flipped).
    pub(super) fn px(&self, p: [f64; 2]) -> P2 {
        [p[0] * self.px_per_m, -p[1] * self.px_per_m]
    }
}

impl Geometry {
    pub(super) fn collect(model: &Model, pos: &[[f64; 3]], rot: &[[[f64; 3]; 3]]) -> Geometry {
        let n = model.frames.len();
        let xy = |f: usize| [pos[f][0], pos[f][1]];
        // A point given in frame `f`, in world coordinates.
        let world = |f: usize, l: [f64; 3]| -> [f64; 3] {
            let (p, r) = (pos[f], rot[f]);
            std::array::from_fn(|k| p[k] + r[k][0] * l[0] + r[k][1] * l[1] + r[k][2] * l[2])
        };
        let along_x = |f: usize, len: f64| world(f, [len, 0.0, 0.0]);

        // Rigid groups: a frame fixed to its parent belongs to its parent's link.
        let mut group: Vec<usize> = (0..n).collect();
        for (i, f) in model.frames.iter().enumerate() {
            if let (Joint::Fixed, Some(p)) = (f.joint, f.parent) {
                group[i] = group[p.0];
            }
        }
        let base_frame = model.frames.iter().position(|f| f.parent.is_none()).unwrap_or(0);

        // Link names, from the structures.
        let telescopes: usize = model.structures.iter().map(|s| s.prismatic.len()).sum();
        let mut names: BTreeMap<usize, String> = BTreeMap::new();
        for st in &model.structures {
            // A four-bar's cylinder turns a rocker; the structure's link is the output link.
            if let Some(fb) = &st.revolute.four_bar {
                names.insert(group[fb.output_frame.0], format!("{} link", st.name));
                names.insert(group[st.revolute.joint.0], format!("{} rocker", st.name));
                names.insert(group[fb.coupler_frame.0], format!("{} coupler", st.name));
            }
            names.entry(group[st.revolute.joint.0]).or_insert_with(|| format!("{} link", st.name));
            for (j, p) in st.prismatic.iter().enumerate() {
                names.entry(group[p.rod_frame.0]).or_insert_with(|| match (telescopes, st.prismatic.len()) {
                    (1, _) => "telescope".to_string(),
                    (_, 1) => format!("{} telescope", st.name),
                    _ => format!("{} telescope {}", st.name, j + 1),
                });
            }
        }

        // Cylinder frames that swing on a pin and all rod frames are drawn as cylinders; a
        // cylinder frame fixed to a link (a telescope barrel) is part of that link.
        let mut rod = vec![false; n];
        let mut swinging = vec![false; n];
        for st in &model.structures {
            rod[st.revolute.rod_frame.0] = true;
            swinging[st.revolute.cylinder_frame.0] =
                !matches!(model.frames[st.revolute.cylinder_frame.0].joint, Joint::Fixed);
            for p in &st.prismatic {
                rod[p.rod_frame.0] = true;
                swinging[p.cylinder_frame.0] =
                    !matches!(model.frames[p.cylinder_frame.0].joint, Joint::Fixed);
            }
        }

        // Link segments (from, to); each is rigid in the link of `from`.
        let mut segments: Vec<(usize, usize)> = Vec::new();
        for st in &model.structures {
            let r = &st.revolute;
            segments.push((r.base.0, r.joint.0));
            segments.push((r.joint.0, r.tip.0));
        }
        for (i, f) in model.frames.iter().enumerate() {
            match f.parent {
                Some(p) if !rod[i] && !swinging[i] && !rod[p.0] => segments.push((p.0, i)),
                _ => {}
            }
        }
        // A four-bar's coupler (shared pin to output pin) and its output link's arm (output
        // joint to output pin): world points, the output pin being no frame.
        let mut bars: Vec<(usize, [f64; 2], [f64; 2])> = Vec::new();
        for st in &model.structures {
            if let Some(fb) = &st.revolute.four_bar {
                let (o, c) = (fb.output_frame.0, fb.coupler_frame.0);
                let pin = world(o, [fb.output_pin[0], fb.output_pin[1], 0.0]);
                bars.push((o, xy(o), [pin[0], pin[1]]));
                let end = along_x(c, fb.coupler_length);
                bars.push((c, xy(c), [end[0], end[1]]));
            }
        }
        let new_link = |g: usize| Link {
            name: names.get(&g).cloned().unwrap_or_else(|| format!("link of {}", model.frames[g].name)),
            frames: Vec::new(),
            bodies: Vec::new(),
            points: Vec::new(),
        };
        let mut seen = std::collections::BTreeSet::new();
        let mut links: BTreeMap<usize, Link> = BTreeMap::new();
        let mut base_points: Vec<[f64; 2]> = vec![xy(base_frame)];
        for (a, b) in segments {
            if !seen.insert((a, b)) {
                continue;
            }
            let g = group[a];
            if g == group[base_frame] {
                base_points.extend([xy(a), xy(b)]);
                continue;
            }
            let link = links.entry(g).or_insert_with(|| new_link(g));
            link.points.extend([xy(a), xy(b)]);
        }
        for (f, a, b) in bars {
            let g = group[f];
            let link = links.entry(g).or_insert_with(|| new_link(g));
            link.points.extend([a, b]);
        }
        for (i, &g) in group.iter().enumerate() {
            if let Some(link) = links.get_mut(&g) {
                link.frames.push(i);
            }
        }
        let mut base_bodies = Vec::new();
        for (k, b) in model.bodies.iter().enumerate() {
            let g = group[b.frame.0];
            if g == group[base_frame] {
                base_bodies.push(k);
            } else if let Some(link) = links.get_mut(&g) {
                link.bodies.push(k);
            }
        }
        let links: Vec<Link> = links.into_values().collect();

        // Ground at the base frame (or under the lowest base point); the base plate on it.
        let (mut lo, mut hi, mut gy) = (f64::INFINITY, f64::NEG_INFINITY, pos[base_frame][1]);
        for p in &base_points {
            lo = lo.min(p[0]);
            hi = hi.max(p[0]);
            gy = gy.min(p[1]);
        }
        let foot = 0.2 * (hi - lo).max(0.3);
        let mut base_plate = base_points;
        base_plate.extend([[lo - foot, gy], [hi + foot, gy]]);
        let ground = Ground { y: gy, x0: lo - 2.5 * foot, x1: hi + 2.5 * foot };

        // Cylinders.
        let mut cylinders = Vec::new();
        for st in &model.structures {
            let r = &st.revolute;
            let barrel = r.rod_offset + model.cylinders[r.cylinder].stroke;
            cylinders.push(CylinderDraw {
                cylinder: r.cylinder,
                pinned: true,
                barrel: (pos[r.cylinder_frame.0], along_x(r.cylinder_frame.0, barrel)),
                rod: (pos[r.rod_frame.0], pos[r.tip.0]),
            });
            for p in &st.prismatic {
                let stroke = model.cylinders[p.cylinder].stroke;
                let offset = model.frames[p.rod_frame.0].translation.x.max(0.0);
                let rod = p.rod_frame.0;
                let carried = model.frames.iter().position(|f| f.parent.map(|q| q.0) == Some(rod));
                cylinders.push(CylinderDraw {
                    cylinder: p.cylinder,
                    pinned: false,
                    barrel: (pos[p.cylinder_frame.0], along_x(p.cylinder_frame.0, offset + stroke)),
                    rod: (pos[rod], carried.map_or_else(|| along_x(rod, stroke), |c| pos[c])),
                });
            }
        }

        // Pins: revolute joints and the rod-end pivots, one per place.
        let tips: Vec<usize> = model.structures.iter().map(|s| s.revolute.tip.0).collect();
        let mut pins: Vec<usize> = Vec::new();
        for (i, f) in model.frames.iter().enumerate() {
            if matches!(f.joint, Joint::Revolute(_)) || tips.contains(&i) {
                let p = xy(i);
                if !pins.iter().any(|&q| (xy(q)[0] - p[0]).abs() < 1e-6 && (xy(q)[1] - p[1]).abs() < 1e-6) {
                    pins.push(i);
                }
            }
        }

        let coms = model.bodies.iter().map(|b| world(b.frame.0, [b.com.x, b.com.y, b.com.z])).collect();
        // Each frame's origin and the world x–y components of its x and y axes.
        let frames = (0..n)
            .map(|f| FrameMark {
                origin: xy(f),
                axes: [[rot[f][0][0], rot[f][1][0]], [rot[f][0][1], rot[f][1][1]]],
            })
            .collect();
        Geometry { base_bodies, ground, base_plate, links, cylinders, pins, coms, frames }
    }

    /// Every point the drawing must contain, m.
    pub(super) fn all_points(&self) -> Vec<[f64; 2]> {
        let mut v: Vec<[f64; 2]> = self.frames.iter().map(|f| f.origin).collect();
        v.extend(self.base_plate.iter().copied());
        v.extend([[self.ground.x0, self.ground.y], [self.ground.x1, self.ground.y]]);
        for l in &self.links {
            v.extend(l.points.iter().copied());
        }
        for c in &self.cylinders {
            v.extend([c.barrel.0, c.barrel.1, c.rod.0, c.rod.1].map(|p| [p[0], p[1]]));
        }
        v.extend(self.coms.iter().map(|c| [c[0], c[1]]));
        v
    }
}

/// An axis-aligned box, drawing units; empty when `min > max`.
#[derive(Debug, Clone, Copy)]
pub(super) struct BBox {
    /// Smallest x and y.
    pub(super) min: P2,
    /// Largest x and y.
    pub(super) max: P2,
}

impl Default for BBox {
    fn default() -> Self {
        BBox { min: [f64::INFINITY; 2], max: [f64::NEG_INFINITY; 2] }
    }
}

impl BBox {
    /// Grows the box to hold `p` (non-finite points are ignored).
    pub(super) fn add(&mut self, p: P2) {
        if p[0].is_finite() && p[1].is_finite() {
            self.min = [self.min[0].min(p[0]), self.min[1].min(p[1])];
            self.max = [self.max[0].max(p[0]), self.max[1].max(p[1])];
        }
    }

    /// Grows the box to hold the box from `lo` to `hi`.
    pub(super) fn add_box(&mut self, lo: P2, hi: P2) {
        self.add(lo);
        self.add(hi);
    }

    /// Grows the box to hold `o` (unless `o` is empty).
    pub(super) fn merge(&mut self, o: &BBox) {
        if o.min[0] <= o.max[0] {
            self.add_box(o.min, o.max);
        }
    }

    /// Whether the two boxes overlap (touching is not overlapping).
    pub(super) fn overlaps(&self, o: &BBox) -> bool {
        self.min[0] < o.max[0] && o.min[0] < self.max[0] && self.min[1] < o.max[1] && o.min[1] < self.max[1]
    }
}

/// Greedy label placement: the first candidate box around an anchor that overlaps nothing
/// taken so far (labels and obstacles).
#[derive(Default)]
pub(super) struct Labels {
    taken: Vec<BBox>,
}

impl Labels {
    /// Keeps labels off the square of half-side `r` around `p`.
    pub(super) fn obstacle_around(&mut self, p: P2, r: f64) {
        self.taken.push(BBox { min: [p[0] - r, p[1] - r], max: [p[0] + r, p[1] + r] });
    }

    /// Top-left corner of a `w × h` box near `anchor`, at least `r0` from it.
    pub(super) fn place(&mut self, anchor: P2, w: f64, h: f64, r0: f64) -> P2 {
        // Preferred sides: up-right, down-right, up-left, down-left, right, left, up, down.
        const DIRS: [(i8, i8); 8] = [(1, -1), (1, 1), (-1, -1), (-1, 1), (1, 0), (-1, 0), (0, -1), (0, 1)];
        let mut first = None;
        for step in 0..10 {
            let r = r0 + step as f64 * 6.0;
            for &(dx, dy) in &DIRS {
                let d = if dx != 0 && dy != 0 { r * std::f64::consts::FRAC_1_SQRT_2 } else { r };
                let x = match dx {
                    1 => anchor[0] + d,
                    -1 => anchor[0] - d - w,
                    _ => anchor[0] - w * 0.5,
                };
                let y = match dy {
                    1 => anchor[1] + d,
                    -1 => anchor[1] - d - h,
                    _ => anchor[1] - h * 0.5,
                };
                let b = BBox { min: [x, y], max: [x + w, y + h] };
                first.get_or_insert(b);
                if !self.taken.iter().any(|t| t.overlaps(&b)) {
                    self.taken.push(b);
                    return b.min;
                }
            }
        }
        let b = first.unwrap_or(BBox { min: anchor, max: [anchor[0] + w, anchor[1] + h] });
        self.taken.push(b);
        b.min
    }
}

/// Thickness of a link plate at `s` px/m, px.
pub(super) fn link_width(s: f64) -> f64 {
    (LINK_WIDTH * s).clamp(8.0, 40.0)
}

/// Centroid of a convex polygon (of its vertices when it has no area).
pub(super) fn centroid(poly: &[P2]) -> P2 {
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for (i, p) in poly.iter().enumerate() {
        let q = poly[(i + 1) % poly.len()];
        let c = p[0] * q[1] - q[0] * p[1];
        a += c;
        cx += (p[0] + q[0]) * c;
        cy += (p[1] + q[1]) * c;
    }
    if a.abs() > 1e-6 {
        [cx / (3.0 * a), cy / (3.0 * a)]
    } else {
        let k = poly.len() as f64;
        [poly.iter().map(|p| p[0]).sum::<f64>() / k, poly.iter().map(|p| p[1]).sum::<f64>() / k]
    }
}

/// The rectangle of width `w` along `a → b`, or `None` when the segment is degenerate.
pub(super) fn strip(a: P2, b: P2, w: f64) -> Option<[P2; 4]> {
    let u = unit(a, b)?;
    let h = [-u[1] * w * 0.5, u[0] * w * 0.5];
    Some([
        [a[0] + h[0], a[1] + h[1]],
        [b[0] + h[0], b[1] + h[1]],
        [b[0] - h[0], b[1] - h[1]],
        [a[0] - h[0], a[1] - h[1]],
    ])
}

/// The unit vector from `a` to `b`, unless they (nearly) coincide.
pub(super) fn unit(a: P2, b: P2) -> Option<P2> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
    (l > 1e-6).then(|| [d[0] / l, d[1] / l])
}

/// Convex hull (Andrew's monotone chain); one or two points when the input is degenerate.
pub(super) fn convex_hull(pts: &[P2]) -> Vec<P2> {
    let mut p: Vec<P2> = pts.iter().copied().filter(|q| q[0].is_finite() && q[1].is_finite()).collect();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup_by(|a, b| (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6);
    if p.len() < 3 {
        return p;
    }
    let cross = |o: P2, a: P2, b: P2| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut hull: Vec<P2> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let order: Vec<P2> = if pass == 0 { p.clone() } else { p.iter().rev().copied().collect() };
        for q in order {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 1e-9 {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// The largest "nice" length (1, 2 or 5 × 10ⁿ) not above `max`.
pub(super) fn nice_length(max: f64) -> f64 {
    if !(max.is_finite() && max > 0.0) {
        return 1.0;
    }
    let base = 10f64.powf(max.log10().floor());
    let m = max / base;
    let f = if m >= 5.0 - 1e-9 {
        5.0
    } else if m >= 2.0 - 1e-9 {
        2.0
    } else {
        1.0
    };
    f * base
}

/// Estimated width of `text` in the sans-serif font at `size` px.
pub(super) fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * size * 0.6
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{Engine, GenericEngine};
    use nalgebra::{Matrix3, Vector3};
    use std::f64::consts::FRAC_1_SQRT_2;

    fn load(path: &str) -> Model {
        Model::from_path(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()
    }

    /// The default model and every test model.
    fn models() -> Vec<Model> {
        let mut paths: Vec<_> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/models"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
            .collect();
        paths.sort();
        let mut out = vec![load("model.yaml")];
        out.extend(paths.iter().map(|p| Model::from_path(p).unwrap()));
        out
    }

    /// World poses of every frame at `q`, from the generic evaluator.
    fn poses(model: &Model, q: &[f64]) -> (Vec<[f64; 3]>, Vec<[[f64; 3]; 3]>) {
        let mut engine = GenericEngine::new(model.clone());
        let z = vec![0.0; q.len()];
        engine.evaluate(q, &z, &z, &[0.0; 6]).unwrap();
        let n = model.frames.len();
        ((0..n).map(|f| engine.position(f)).collect(), (0..n).map(|f| engine.rotation(f)).collect())
    }

    /// `p + R·l`, with nalgebra (not the arithmetic under test).
    fn world(pos: &[f64; 3], rot: &[[f64; 3]; 3], l: Vector3<f64>) -> [f64; 3] {
        let r = Matrix3::from_fn(|i, j| rot[i][j]);
        let w = Vector3::from(*pos) + r * l;
        [w.x, w.y, w.z]
    }

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-12 * (1.0 + y.abs()))
    }

    /// Frames, centres of mass and cylinders sit where the poses put them, on every model at
    /// home and at 30 % of every coordinate's range.
    #[test]
    fn parts_sit_at_the_frames_poses() {
        for model in models() {
            let q: Vec<f64> = model.coordinate_ranges().iter().map(|r| r.0 + 0.3 * (r.1 - r.0)).collect();
            for config in [model.home(), q] {
                let (pos, rot) = poses(&model, &config);
                let geo = Geometry::collect(&model, &pos, &rot);
                let name = &model.name;
                for (f, mark) in geo.frames.iter().enumerate() {
                    assert_eq!(mark.origin, [pos[f][0], pos[f][1]], "{name}: frame {f}");
                    assert_eq!(mark.axes, [[rot[f][0][0], rot[f][1][0]], [rot[f][0][1], rot[f][1][1]]]);
                }
                for (b, com) in model.bodies.iter().zip(&geo.coms) {
                    let want = world(&pos[b.frame.0], &rot[b.frame.0], b.com);
                    assert!(close(com, &want), "{name}: body {}: {com:?} vs {want:?}", b.name);
                }
                // One cylinder per segment, in structure order; barrels along the cylinder
                // frame's x axis, as long as the model says.
                let mut k = 0;
                for st in &model.structures {
                    let r = &st.revolute;
                    let c = &geo.cylinders[k];
                    let len = r.rod_offset + model.cylinders[r.cylinder].stroke;
                    let f = r.cylinder_frame.0;
                    assert_eq!((c.cylinder, c.pinned), (r.cylinder, true), "{name}");
                    assert_eq!(c.barrel.0, pos[f]);
                    assert!(close(&c.barrel.1, &world(&pos[f], &rot[f], Vector3::new(len, 0.0, 0.0))));
                    assert_eq!(c.rod, (pos[r.rod_frame.0], pos[r.tip.0]), "{name}: rod to the tip");
                    k += 1;
                    for p in &st.prismatic {
                        let c = &geo.cylinders[k];
                        assert_eq!((c.cylinder, c.pinned), (p.cylinder, false), "{name}");
                        assert_eq!(c.barrel.0, pos[p.cylinder_frame.0]);
                        assert_eq!(c.rod.0, pos[p.rod_frame.0]);
                        k += 1;
                    }
                }
                assert_eq!(k, geo.cylinders.len(), "{name}: one drawn cylinder per segment");
                // Pins on every revolute joint and every triangle tip (one per place).
                for (f, frame) in model.frames.iter().enumerate() {
                    let pinned = matches!(frame.joint, Joint::Revolute(_))
                        || model.structures.iter().any(|s| s.revolute.tip.0 == f);
                    let o = geo.frames[f].origin;
                    let near = geo.pins.iter().any(|&p| {
                        let q = geo.frames[p].origin;
                        (q[0] - o[0]).abs() < 1e-6 && (q[1] - o[1]).abs() < 1e-6
                    });
                    assert!(!pinned || near, "{name}: frame {} has no pin", frame.name);
                }
                // The ground is under the base frame and spans the base plate.
                let base = model.frames.iter().position(|f| f.parent.is_none()).unwrap();
                assert!(geo.ground.y <= pos[base][1] && geo.ground.x0 < geo.ground.x1, "{name}");
                for p in &geo.base_plate {
                    assert!(p[1] >= geo.ground.y && geo.ground.x0 < p[0] && p[0] < geo.ground.x1, "{name}");
                }
            }
        }
    }

    /// Links are named after the structures and hold their frames; every body is on one link,
    /// the base, or something drawn as a cylinder.
    #[test]
    fn links_follow_the_structures() {
        for model in models() {
            let (pos, rot) = poses(&model, &model.home());
            let geo = Geometry::collect(&model, &pos, &rot);
            let name = &model.name;
            let telescopes: usize = model.structures.iter().map(|s| s.prismatic.len()).sum();
            let link_named = |n: String| {
                geo.links.iter().find(|l| l.name == n).unwrap_or_else(|| panic!("{name}: no link {n}"))
            };
            for st in &model.structures {
                let r = &st.revolute;
                // The link the cylinder turns: the structure's, or a four-bar's rocker.
                let turned = match &r.four_bar {
                    None => link_named(format!("{} link", st.name)),
                    Some(fb) => {
                        let output = link_named(format!("{} link", st.name));
                        assert!(output.frames.contains(&fb.output_frame.0), "{name}");
                        assert!(link_named(format!("{} coupler", st.name))
                            .frames
                            .contains(&fb.coupler_frame.0));
                        // The drawn loop closes: the coupler ends at the output pin.
                        let (o, c) = (&output.points, &link_named(format!("{} coupler", st.name)).points);
                        let gap =
                            (0..2).map(|k| (o[o.len() - 1][k] - c[c.len() - 1][k]).abs()).fold(0.0, f64::max);
                        assert!(gap < 1e-9, "{name}: the coupler misses the output pin by {gap} m");
                        link_named(format!("{} rocker", st.name))
                    }
                };
                assert!(turned.frames.contains(&r.joint.0) && turned.frames.contains(&r.tip.0), "{name}");
                // A telescope whose rod frame carries more frames is a link of its own (a
                // telescope with nothing on it is drawn as its cylinder only).
                for p in &st.prismatic {
                    let Some(link) = geo.links.iter().find(|l| l.frames.contains(&p.rod_frame.0)) else {
                        continue;
                    };
                    if telescopes == 1 {
                        assert_eq!(link.name, "telescope", "{name}");
                    } else {
                        assert!(link.name.starts_with(&format!("{} telescope", st.name)), "{name}");
                    }
                }
            }
            // Bodies of the base and the links, each once; the others ride on a cylinder
            // (barrel or rod frame), which is drawn as a cylinder.
            let mut on: Vec<usize> = geo.base_bodies.clone();
            on.extend(geo.links.iter().flat_map(|l| l.bodies.iter().copied()));
            on.sort_unstable();
            assert!(on.windows(2).all(|w| w[0] < w[1]), "{name}: a body on two links: {on:?}");
            let cylinder_frames: Vec<usize> = model
                .structures
                .iter()
                .flat_map(|s| {
                    let r = &s.revolute;
                    let p = s.prismatic.iter().flat_map(|p| [p.cylinder_frame.0, p.rod_frame.0]);
                    [r.cylinder_frame.0, r.rod_frame.0].into_iter().chain(p)
                })
                .collect();
            // The frame a frame is rigidly fixed to (through fixed joints).
            let rigid = |mut f: usize| {
                while let (Joint::Fixed, Some(p)) = (model.frames[f].joint, model.frames[f].parent) {
                    f = p.0;
                }
                f
            };
            for (k, b) in model.bodies.iter().enumerate() {
                assert!(
                    on.contains(&k) || cylinder_frames.contains(&rigid(b.frame.0)),
                    "{name}: body {} is on no link, the base or a cylinder",
                    b.name
                );
            }
        }
    }

    /// The scale maps the largest extent of everything drawn to `TARGET_EXTENT` and flips y.
    #[test]
    fn the_scale_fits_the_mechanism() {
        let model = load("model.yaml");
        let (pos, rot) = poses(&model, &model.home());
        let geo = Geometry::collect(&model, &pos, &rot);
        let scale = Scale::fit(&geo);
        let pts = geo.all_points();
        let span = |k: usize| {
            let (lo, hi) = pts
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[k]), hi.max(p[k])));
            hi - lo
        };
        assert_eq!(scale.extent, span(0).max(span(1)));
        assert!((scale.extent * scale.px_per_m - TARGET_EXTENT).abs() < 1e-9);
        assert_eq!(scale.px([1.0, 2.0]), [scale.px_per_m, -2.0 * scale.px_per_m]);
        // Nothing to span: one metre.
        let mut flat = geo;
        flat.frames.iter_mut().for_each(|f| f.origin = [0.5, 0.5]);
        flat.base_plate.clear();
        flat.links.clear();
        flat.cylinders.clear();
        flat.coms.clear();
        flat.ground = Ground { y: 0.5, x0: 0.5, x1: 0.5 };
        assert_eq!(Scale::fit(&flat), Scale { px_per_m: TARGET_EXTENT, extent: 1.0 });
    }

    #[test]
    fn labels_take_the_first_free_place_around_their_anchor() {
        let (w, h, r0) = (20.0, 10.0, 3.0);
        let d = r0 * FRAC_1_SQRT_2;
        let mut labels = Labels::default();
        // Up-right first, then down-right for a second label at the same anchor.
        assert_eq!(labels.place([0.0, 0.0], w, h, r0), [d, -d - h]);
        assert_eq!(labels.place([0.0, 0.0], w, h, r0), [d, d]);
        // Then up-left, down-left.
        assert_eq!(labels.place([0.0, 0.0], w, h, r0), [-d - w, -d - h]);
        assert_eq!(labels.place([0.0, 0.0], w, h, r0), [-d - w, d]);
        // An obstacle up-right of another anchor sends its label down-right.
        let mut labels = Labels::default();
        labels.obstacle_around([100.0 + d + 5.0, -d - 5.0], 4.0);
        assert_eq!(labels.place([100.0, 0.0], w, h, r0), [100.0 + d, d]);
        // Placed labels never overlap while there is room.
        let mut labels = Labels::default();
        let boxes: Vec<BBox> = (0..12)
            .map(|_| {
                let tl = labels.place([0.0, 0.0], w, h, r0);
                BBox { min: tl, max: [tl[0] + w, tl[1] + h] }
            })
            .collect();
        for (i, a) in boxes.iter().enumerate() {
            assert!(boxes[i + 1..].iter().all(|b| !a.overlaps(b)), "label {i} overlaps a later one");
        }
    }

    #[test]
    fn plane_geometry_helpers() {
        assert_eq!(nice_length(0.8), 0.5);
        assert_eq!(nice_length(0.3), 0.2);
        assert_eq!(nice_length(0.15), 0.1);
        assert_eq!(nice_length(5.0), 5.0);
        assert_eq!(nice_length(f64::NAN), 1.0);
        let hull = convex_hull(&[[0.0, 0.0], [1.0, 0.0], [0.5, 0.2], [1.0, 1.0], [0.0, 1.0]]);
        assert_eq!(hull, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert_eq!(convex_hull(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]), vec![[0.0, 0.0], [2.0, 2.0]]);
        assert_eq!(centroid(&hull), [0.5, 0.5]);
        assert_eq!(centroid(&[[0.0, 0.0], [2.0, 2.0]]), [1.0, 1.0]);
        assert_eq!(unit([1.0, 1.0], [4.0, 5.0]), Some([0.6, 0.8]));
        assert_eq!(unit([1.0, 1.0], [1.0, 1.0]), None);
        assert_eq!(
            strip([0.0, 0.0], [2.0, 0.0], 1.0),
            Some([[0.0, 0.5], [2.0, 0.5], [2.0, -0.5], [0.0, -0.5]])
        );
        assert_eq!(link_width(100.0), 8.0);
        assert_eq!(link_width(300.0), LINK_WIDTH * 300.0);
        assert_eq!(link_width(1000.0), 40.0);
        assert_eq!(text_width("abcd", 10.0), 24.0);
    }
}
