//! An SVG sketch of a manipulator at one configuration: links, cylinders, frames, centres of
//! mass and the end effector, projected onto the world x–y plane.
//!
//! The drawing reads only the resolved [`Model`] and an [`Engine`]'s world positions,
//! rotations and strokes, so it works for any model and either engine. Output is
//! deterministic: elements follow the model's order and every coordinate is printed with two
//! decimals.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use crate::codegen::model::{Joint, Model};
use crate::engine::Engine;

/// A point in drawing units (px, y down).
type P2 = [f64; 2];

/// Length of the drawn frame axes, px.
const AXIS_LEN: f64 = 26.0;
/// Font size of frame labels, px.
const LABEL_FONT: f64 = 11.0;
/// Radius of the centre-of-mass symbol, px.
const COM_R: f64 = 6.5;
/// Radius of a joint pin, px.
const PIN_R: f64 = 4.5;
/// Radius of the end-effector ring, px.
const EE_R: f64 = 13.0;
/// Drawn cylinder widths are this many times the real diameters.
const CYL_WIDTH_FACTOR: f64 = 2.0;
/// Thickness of a link plate, m (clamped to a readable number of px).
const LINK_WIDTH: f64 = 0.07;
/// Largest extent of the mechanism in the drawing, px.
const TARGET_EXTENT: f64 = 1100.0;
/// Margin around everything, px.
const MARGIN: f64 = 18.0;
/// Text font stack.
const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";

/// Fills of the moving links (in the order their first frame appears), and their outlines.
const LINK_FILL: [&str; 6] = ["#f3c74f", "#f0a050", "#a9cbe8", "#b5d99c", "#d7b5e0", "#e8d0a9"];
const LINK_EDGE: [&str; 6] = ["#8c6a12", "#8e4f12", "#3f6f99", "#4f7d3a", "#7b4f8a", "#85693c"];
const BASE_FILL: &str = "#d4d4d4";
const BASE_EDGE: &str = "#555555";
const BARREL_FILL: &str = "#5b7fae";
const BARREL_EDGE: &str = "#24395a";
const ROD_FILL: &str = "#e9edf0";
const ROD_EDGE: &str = "#4a4f55";
const X_COLOR: &str = "#d62728";
const Y_COLOR: &str = "#2ca02c";
const EE_COLOR: &str = "#ff6a00";
const INK: &str = "#222222";
const MUTED: &str = "#555555";

/// An SVG drawing of `model` at the configuration `engine` was last evaluated at.
///
/// The view is the world x–y plane (x right, y up); out-of-plane parts are projected onto it.
/// The drawing shows
/// - the base as a grounded plate over a hatched ground line at the base frame;
/// - each rigid link as a rounded plate through its frames (each structure's base → joint →
///   tip, and the chains of fixed frames such as `Tc1 → Bc2` and `Tc2 → P22`);
/// - each cylinder's barrel from its cylinder frame along its x axis (revolute segment: rod
///   offset + stroke long; prismatic segment: stroke offset + stroke) and its rod from the rod
///   frame to the frame it pushes (the tip frame, or the frame the telescope carries), both
///   drawn twice as wide as the real bore and rod diameters, with the piston marked;
/// - every frame's x (red) and y (green) axes at a fixed length with its name, every body's
///   centre of mass (body name and mass on hover), joint pins, and the end effector ringed;
/// - `title` on top, the model name and cylinder strokes below it, a scale bar and a legend.
///
/// Every text taken from the model or `title` is XML-escaped. Call [`Engine::evaluate`]
/// first: the output depends only on the model, the engine's last positions, rotations and
/// strokes, and `title`, and is the same string for the same inputs.
pub fn svg(model: &Model, engine: &dyn Engine, title: &str) -> String {
    let n = model.frames.len();
    let pos: Vec<[f64; 3]> = (0..n).map(|i| engine.position(i)).collect();
    let rot: Vec<[[f64; 3]; 3]> = (0..n).map(|i| engine.rotation(i)).collect();
    let geo = Geometry::collect(model, &pos, &rot);

    // Scale: the mechanism's largest extent becomes TARGET_EXTENT px.
    let mut ext = BBox::default();
    for p in geo.all_points() {
        ext.add(p);
    }
    let extent = (ext.max[0] - ext.min[0]).max(ext.max[1] - ext.min[1]);
    let extent = if extent.is_finite() && extent > 1e-9 { extent } else { 1.0 };
    let s = TARGET_EXTENT / extent;
    let px = |p: [f64; 2]| -> P2 { [p[0] * s, -p[1] * s] };
    let px3 = |p: [f64; 3]| -> P2 { [p[0] * s, -p[1] * s] };

    let mut out = Canvas::default();
    let mut labels = Labels::default();
    // Link names, placed after the frame labels: (anchor, text, colour).
    let mut link_names: Vec<(P2, String, &str)> = Vec::new();

    // The base plate standing on the ground line, hatched below (the plate's rounded rim
    // below the line is masked white).
    {
        let pts: Vec<P2> = geo.base_plate.iter().map(|&p| px(p)).collect();
        let hover = format!("base (fixed){}", bodies_on(model, &geo.base_bodies));
        if let Some(c) = link_plate(&mut out, &pts, s, BASE_FILL, BASE_EDGE, &hover) {
            link_names.push((c, "base".to_string(), BASE_EDGE));
        }
        let g = &geo.ground;
        let (a, b) = (px([g.x0, g.y]), px([g.x1, g.y]));
        let hatch = 10.0;
        let mut el = String::from("<g class=\"ground\">");
        let _ = write!(
            el,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="white"/>"#,
            num(a[0]),
            num(a[1]),
            num(b[0] - a[0]),
            num(link_width(s))
        );
        el.push_str(&line(a, b, &format!(r#"stroke="{INK}" stroke-width="2""#)));
        let mut x = a[0];
        while x + hatch <= b[0] + 1e-6 {
            el.push_str(&line([x + hatch, a[1]], [x, a[1] + hatch], &format!(r#"stroke="{INK}""#)));
            x += hatch;
        }
        el.push_str("</g>");
        out.el(el);
        out.bbox.add_box(a, [b[0], b[1] + hatch]);
    }

    // Moving links.
    for (k, link) in geo.links.iter().enumerate() {
        let pts: Vec<P2> = link.points.iter().map(|&p| px(p)).collect();
        let names: Vec<&str> = link.frames.iter().map(|&f| model.frames[f].name.as_str()).collect();
        let hover = format!("{}: frames {}{}", link.name, names.join(", "), bodies_on(model, &link.bodies));
        let (fill, edge) = (LINK_FILL[k % LINK_FILL.len()], LINK_EDGE[k % LINK_EDGE.len()]);
        if let Some(c) = link_plate(&mut out, &pts, s, fill, edge, &hover) {
            link_names.push((c, link.name.clone(), edge));
        }
    }

    // Cylinders: the rod, the barrel over it, the piston across the barrel at the rod frame.
    for c in &geo.cylinders {
        let cyl = &model.cylinders[c.cylinder];
        let (b0, b1) = (px3(c.barrel.0), px3(c.barrel.1));
        let (r0, r1) = (px3(c.rod.0), px3(c.rod.1));
        let (bw, rw) = (cyl.bore * CYL_WIDTH_FACTOR * s, cyl.rod * CYL_WIDTH_FACTOR * s);
        let stroke = engine.strokes().get(c.cylinder).map_or(String::new(), |x| format!(", stroke {x:.3} m"));
        out.el(format!(
            "<g class=\"cylinder\"><title>cylinder {} (bore {:.3} m, rod {:.3} m{stroke} of {:.3} m)</title>",
            esc(&cyl.name),
            cyl.bore,
            cyl.rod,
            cyl.stroke
        ));
        if let Some(poly) = strip(r0, r1, rw) {
            if c.pinned {
                out.el(circle(
                    r1,
                    rw * 0.5,
                    &format!(r#"fill="{ROD_FILL}" stroke="{ROD_EDGE}" stroke-width="1.2""#),
                ));
            }
            out.polygon(&poly, ROD_FILL, ROD_EDGE, 1.2);
        }
        if let Some(poly) = strip(b0, b1, bw) {
            out.polygon(&poly, BARREL_FILL, BARREL_EDGE, 1.5);
        }
        if let Some(u) = unit(b0, b1) {
            let h = [-u[1] * bw * 0.5, u[0] * bw * 0.5];
            let (p, q) = ([r0[0] + h[0], r0[1] + h[1]], [r0[0] - h[0], r0[1] - h[1]]);
            out.el(line(p, q, &format!(r#"stroke="{BARREL_EDGE}" stroke-width="3""#)));
            // The cylinder's name along the barrel, between the base and the piston if it fits.
            let size = (bw * 0.6).min(11.0);
            let len = ((r0[0] - b0[0]).powi(2) + (r0[1] - b0[1]).powi(2)).sqrt();
            let (len, end) = if len > 0.5 * bw { (len, r0) } else { (bw.max(len), b1) };
            if size >= 7.0 && text_width(&cyl.name, size) + 8.0 < len {
                let mid = [(b0[0] + end[0]) * 0.5, (b0[1] + end[1]) * 0.5];
                let mut deg = u[1].atan2(u[0]).to_degrees();
                if deg > 90.0 {
                    deg -= 180.0;
                } else if deg <= -90.0 {
                    deg += 180.0;
                }
                out.el(format!(
                    r#"<text x="0" y="{}" transform="translate({},{}) rotate({})" font-size="{}" font-style="italic" fill="white" text-anchor="middle">{}</text>"#,
                    num(size * 0.35),
                    num(mid[0]),
                    num(mid[1]),
                    num(deg),
                    num(size),
                    esc(&cyl.name)
                ));
            }
        }
        out.el("</g>".to_string());
    }

    // Joint pins.
    for &f in &geo.pins {
        let p = px3(pos[f]);
        out.el(circle(p, PIN_R, &format!(r#"fill="white" stroke="{INK}" stroke-width="1.5""#)));
        labels.obstacle_around(p, PIN_R);
    }

    // Centres of mass.
    for (b, &c) in model.bodies.iter().zip(&geo.coms) {
        let p = px3(c);
        out.el(format!(
            "<g class=\"com\"><title>{} ({:.2} kg, in frame {})</title>{}</g>",
            esc(&b.name),
            b.mass,
            esc(&model.frames[b.frame.0].name),
            com_symbol(p, COM_R)
        ));
        out.bbox.add_box([p[0] - COM_R, p[1] - COM_R], [p[0] + COM_R, p[1] + COM_R]);
        labels.obstacle_around(p, COM_R);
    }

    // End-effector ring, under the axes so they stay visible.
    let ee = model.end_effector.0;
    let ee_p = px3(pos[ee]);
    out.el(format!(
        "<g class=\"end-effector\"><title>end effector {}</title>{}</g>",
        esc(&model.frames[ee].name),
        circle(
            ee_p,
            EE_R,
            &format!(r#"fill="{EE_COLOR}" fill-opacity="0.18" stroke="{EE_COLOR}" stroke-width="3""#)
        )
    ));
    out.bbox.add_box([ee_p[0] - EE_R, ee_p[1] - EE_R], [ee_p[0] + EE_R, ee_p[1] + EE_R]);
    labels.obstacle_around(ee_p, EE_R);

    // Frame axes: world x and y of each frame's axes, projected (y flipped), fixed length.
    for f in 0..n {
        let o = px3(pos[f]);
        let r = rot[f];
        let mut el = format!("<g class=\"frame\"><title>frame {}</title>", esc(&model.frames[f].name));
        for (col, color, marker) in [(0, X_COLOR, "ax"), (1, Y_COLOR, "ay")] {
            let d = [r[0][col] * AXIS_LEN, -r[1][col] * AXIS_LEN];
            let tip = [o[0] + d[0], o[1] + d[1]];
            let attrs = format!(r#"stroke="{color}" stroke-width="1.6" marker-end="url(#{marker})""#);
            el.push_str(&line(o, tip, &attrs));
            out.bbox.add(tip);
            for k in 1..=5 {
                let t = k as f64 / 5.0;
                labels.obstacle_around([o[0] + d[0] * t, o[1] + d[1] * t], 2.0);
            }
        }
        el.push_str(&circle(o, 1.8, &format!(r#"fill="{INK}""#)));
        el.push_str("</g>");
        out.el(el);
        out.bbox.add(o);
    }

    // Frame labels, placed greedily around each origin so that they do not overlap.
    for (f, frame) in model.frames.iter().enumerate() {
        let (w, h) = (text_width(&frame.name, LABEL_FONT), LABEL_FONT);
        let tl = labels.place(px3(pos[f]), w, h, 3.0);
        out.text(tl, &frame.name, LABEL_FONT, INK, "");
    }
    {
        let text = "end effector";
        let (w, h) = (text_width(text, LABEL_FONT) * 1.1, LABEL_FONT);
        let tl = labels.place(ee_p, w, h, EE_R + 2.0);
        out.text(tl, text, LABEL_FONT, EE_COLOR, r#" font-weight="bold""#);
        out.bbox.add([tl[0] + w, tl[1]]);
    }

    // Link names near the middle of each plate.
    for (c, text, color) in &link_names {
        let size = 12.0;
        let (w, h) = (text_width(text, size), size);
        let tl = labels.place(*c, w, h, 0.0);
        out.text(tl, text, size, color, r#" font-style="italic" font-weight="bold""#);
    }

    // Title above; scale bar and legend below.
    let drawing = out.bbox;
    let left = drawing.min[0];
    let mut header = Canvas::default();
    let mut sub = format!("model {} · world x–y (x right, y up)", model.name);
    for (i, (c, x)) in model.cylinders.iter().zip(engine.strokes()).enumerate() {
        let _ = write!(sub, "{} {} {:.3} m", if i == 0 { " · strokes" } else { "," }, c.name, x);
    }
    header.text([left, drawing.min[1] - 50.0], title, 17.0, INK, r#" font-weight="bold""#);
    header.text([left, drawing.min[1] - 26.0], &sub, 12.0, MUTED, "");

    let mut footer = Canvas::default();
    let y0 = drawing.max[1] + 28.0;
    let bar = nice_length(extent * 0.25);
    let bar_px = bar * s;
    {
        let half = bar * 0.5 * s;
        footer.el(format!(
            "<g class=\"scale-bar\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"6\" fill=\"white\" stroke=\"{INK}\"/>\
             <rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"6\" fill=\"{INK}\"/></g>",
            num(left),
            num(y0),
            num(bar_px),
            num(left),
            num(y0),
            num(half)
        ));
        footer.bbox.add_box([left, y0], [left + bar_px, y0 + 6.0]);
        footer.text([left - 3.0, y0 + 9.0], "0", 12.0, INK, "");
        let label = format!("{} m", fmt_len(bar));
        footer.text([left + bar_px - text_width(&label, 12.0) * 0.5, y0 + 9.0], &label, 12.0, INK, "");
    }
    {
        let lx = left + bar_px + 90.0;
        let tx = lx + 34.0;
        let fs = 11.5;
        let row = |i: usize| y0 - 4.0 + i as f64 * 18.0;
        let mid = |i: usize| row(i) + 6.0;
        // Axes.
        let o = [lx, mid(0) + 5.0];
        footer.el(line(
            o,
            [lx + 20.0, o[1]],
            &format!(r#"stroke="{X_COLOR}" stroke-width="1.6" marker-end="url(#ax)""#),
        ));
        footer.el(line(
            o,
            [lx, o[1] - 16.0],
            &format!(r#"stroke="{Y_COLOR}" stroke-width="1.6" marker-end="url(#ay)""#),
        ));
        footer.text([tx, row(0)], "frame axes: x red, y green (fixed length, projected)", fs, INK, "");
        // Centre of mass.
        footer.el(com_symbol([lx + 8.0, mid(1)], COM_R));
        footer.text([tx, row(1)], "centre of mass of a body (hover for its name)", fs, INK, "");
        // Cylinders.
        let y = mid(2);
        footer.polygon(
            &[[lx - 4.0, y - 5.0], [lx + 14.0, y - 5.0], [lx + 14.0, y + 5.0], [lx - 4.0, y + 5.0]],
            BARREL_FILL,
            BARREL_EDGE,
            1.2,
        );
        footer.polygon(
            &[[lx + 14.0, y - 2.5], [lx + 26.0, y - 2.5], [lx + 26.0, y + 2.5], [lx + 14.0, y + 2.5]],
            ROD_FILL,
            ROD_EDGE,
            1.0,
        );
        let text = format!(
            "cylinder barrel and rod, widths {}× the bore and rod diameters",
            fmt_len(CYL_WIDTH_FACTOR)
        );
        footer.text([tx, row(2)], &text, fs, INK, "");
        // End effector.
        let attrs =
            format!(r#"fill="{EE_COLOR}" fill-opacity="0.18" stroke="{EE_COLOR}" stroke-width="2.5""#);
        footer.el(circle([lx + 8.0, mid(3)], 7.0, &attrs));
        footer.text([tx, row(3)], &format!("end effector {}", model.frames[ee].name), fs, INK, "");
        // Pins.
        footer.el(circle(
            [lx + 8.0, mid(4)],
            PIN_R,
            &format!(r#"fill="white" stroke="{INK}" stroke-width="1.5""#),
        ));
        footer.text([tx, row(4)], "joint pin", fs, INK, "");
        footer.bbox.add([lx - 4.0, row(0) - 12.0]);
    }

    // Assemble: white background over the box of everything, plus a margin.
    let mut all = drawing;
    all.merge(&header.bbox);
    all.merge(&footer.bbox);
    let (x0, y0) = (all.min[0] - MARGIN, all.min[1] - MARGIN);
    let (w, h) = (all.max[0] - all.min[0] + 2.0 * MARGIN, all.max[1] - all.min[1] + 2.0 * MARGIN);
    let mut svg = String::with_capacity(out.body.len() + header.body.len() + footer.body.len() + 1024);
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="{} {} {} {}" width="{}" height="{}" font-family="{FONT}">"#,
        num(x0),
        num(y0),
        num(w),
        num(h),
        w.ceil(),
        h.ceil()
    );
    let _ = writeln!(svg, "<title>{}</title>", esc(title));
    let _ = writeln!(svg, "<defs>{}{}</defs>", marker("ax", X_COLOR), marker("ay", Y_COLOR));
    let _ = writeln!(
        svg,
        r#"<rect x="{}" y="{}" width="{}" height="{}" fill="white"/>"#,
        num(x0),
        num(y0),
        num(w),
        num(h)
    );
    for part in [&header.body, &out.body, &footer.body] {
        svg.push_str(part);
    }
    svg.push_str("</svg>\n");
    svg
}

/// The ground line under the base, metres.
struct Ground {
    y: f64,
    x0: f64,
    x1: f64,
}

/// A moving rigid link: its name, the frames it carries and the points its plate spans (m).
struct Link {
    name: String,
    frames: Vec<usize>,
    bodies: Vec<usize>,
    points: Vec<[f64; 2]>,
}

/// One cylinder: barrel and rod as world segments.
struct CylinderDraw {
    cylinder: usize,
    /// Swings on pins at both ends (a triangle cylinder): the rod is drawn with an eye.
    pinned: bool,
    barrel: ([f64; 3], [f64; 3]),
    rod: ([f64; 3], [f64; 3]),
}

/// Everything drawn, in world coordinates (m).
struct Geometry {
    base_bodies: Vec<usize>,
    ground: Ground,
    base_plate: Vec<[f64; 2]>,
    links: Vec<Link>,
    cylinders: Vec<CylinderDraw>,
    pins: Vec<usize>,
    coms: Vec<[f64; 3]>,
    origins: Vec<[f64; 2]>,
}

impl Geometry {
    fn collect(model: &Model, pos: &[[f64; 3]], rot: &[[[f64; 3]; 3]]) -> Geometry {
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
            let link = links.entry(g).or_insert_with(|| Link {
                name: names.get(&g).cloned().unwrap_or_else(|| format!("link of {}", model.frames[g].name)),
                frames: Vec::new(),
                bodies: Vec::new(),
                points: Vec::new(),
            });
            link.points.extend([xy(a), xy(b)]);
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
        let origins = (0..n).map(xy).collect();
        Geometry { base_bodies, ground, base_plate, links, cylinders, pins, coms, origins }
    }

    /// Every point the drawing must contain, m.
    fn all_points(&self) -> Vec<[f64; 2]> {
        let mut v: Vec<[f64; 2]> = self.origins.clone();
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

/// `", bodies a, b"` for the bodies with these indices (empty for none).
fn bodies_on(model: &Model, bodies: &[usize]) -> String {
    if bodies.is_empty() {
        return String::new();
    }
    let names: Vec<&str> = bodies.iter().map(|&b| model.bodies[b].name.as_str()).collect();
    format!("; bodies {}", names.join(", "))
}

/// A link (or the base) as a rounded, outlined plate over the convex hull of its points;
/// returns the plate's centroid.
fn link_plate(out: &mut Canvas, pts: &[P2], s: f64, fill: &str, edge: &str, hover: &str) -> Option<P2> {
    let hull = convex_hull(pts);
    if hull.is_empty() {
        return None;
    }
    let width = link_width(s);
    let points = points_attr(&hull);
    let round = r#"stroke-linejoin="round" stroke-linecap="round""#;
    out.el(format!(
        "<g class=\"link\"><title>{}</title>\
         <polygon points=\"{points}\" fill=\"{edge}\" stroke=\"{edge}\" stroke-width=\"{}\" {round}/>\
         <polygon points=\"{points}\" fill=\"{fill}\" stroke=\"{fill}\" stroke-width=\"{}\" {round}/></g>",
        esc(hover),
        num(width + 3.0),
        num(width)
    ));
    let r = width * 0.5 + 1.5;
    for p in &hull {
        out.bbox.add_box([p[0] - r, p[1] - r], [p[0] + r, p[1] + r]);
    }
    Some(centroid(&hull))
}

/// Thickness of a link plate at `s` px/m, px.
fn link_width(s: f64) -> f64 {
    (LINK_WIDTH * s).clamp(8.0, 40.0)
}

/// Centroid of a convex polygon (of its vertices when it has no area).
fn centroid(poly: &[P2]) -> P2 {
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

/// A `<line>` from `a` to `b` with extra attributes.
fn line(a: P2, b: P2, attrs: &str) -> String {
    format!(r#"<line x1="{}" y1="{}" x2="{}" y2="{}" {attrs}/>"#, num(a[0]), num(a[1]), num(b[0]), num(b[1]))
}

/// A `<circle>` with extra attributes.
fn circle(c: P2, r: f64, attrs: &str) -> String {
    format!(r#"<circle cx="{}" cy="{}" r="{}" {attrs}/>"#, num(c[0]), num(c[1]), num(r))
}

/// The centre-of-mass symbol: a circle with its upper-right and lower-left quarters filled.
fn com_symbol(c: P2, r: f64) -> String {
    let (x, y, rr) = (num(c[0]), num(c[1]), num(r));
    let (xr, xl, yu, yd) = (num(c[0] + r), num(c[0] - r), num(c[1] - r), num(c[1] + r));
    format!(
        "{}<path d=\"M{x},{y} L{xr},{y} A{rr},{rr} 0 0 0 {x},{yu} Z M{x},{y} L{xl},{y} A{rr},{rr} 0 0 0 {x},{yd} Z\" fill=\"{INK}\"/>",
        circle(c, r, &format!(r#"fill="white" stroke="{INK}" stroke-width="1.2""#))
    )
}

/// The rectangle of width `w` along `a → b`, or `None` when the segment is degenerate.
fn strip(a: P2, b: P2, w: f64) -> Option<[P2; 4]> {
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
fn unit(a: P2, b: P2) -> Option<P2> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
    (l > 1e-6).then(|| [d[0] / l, d[1] / l])
}

/// Convex hull (Andrew's monotone chain); one or two points when the input is degenerate.
fn convex_hull(pts: &[P2]) -> Vec<P2> {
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

/// An arrow-head marker for the axes.
fn marker(id: &str, color: &str) -> String {
    format!(
        r#"<marker id="{id}" viewBox="0 0 10 10" refX="8" refY="5" markerWidth="5" markerHeight="5" orient="auto"><path d="M0,1 L9,5 L0,9 Z" fill="{color}"/></marker>"#
    )
}

/// The largest "nice" length (1, 2 or 5 × 10ⁿ) not above `max`.
fn nice_length(max: f64) -> f64 {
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

/// A length with as few digits as it needs (at most four decimals).
fn fmt_len(v: f64) -> String {
    let s = format!("{v:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Estimated width of `text` in the sans-serif font at `size` px.
fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * size * 0.6
}

/// A coordinate of the drawing: two decimals, never `-0.00`.
fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    if s == "-0.00" {
        "0.00".to_string()
    } else {
        s
    }
}

/// `points` attribute of a polygon.
fn points_attr(pts: &[P2]) -> String {
    pts.iter().map(|p| format!("{},{}", num(p[0]), num(p[1]))).collect::<Vec<_>>().join(" ")
}

/// Escapes text for XML content and attribute values.
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

/// An axis-aligned box, drawing units; empty when `min > max`.
#[derive(Debug, Clone, Copy)]
struct BBox {
    min: P2,
    max: P2,
}

impl Default for BBox {
    fn default() -> Self {
        BBox { min: [f64::INFINITY; 2], max: [f64::NEG_INFINITY; 2] }
    }
}

impl BBox {
    fn add(&mut self, p: P2) {
        if p[0].is_finite() && p[1].is_finite() {
            self.min = [self.min[0].min(p[0]), self.min[1].min(p[1])];
            self.max = [self.max[0].max(p[0]), self.max[1].max(p[1])];
        }
    }

    fn add_box(&mut self, lo: P2, hi: P2) {
        self.add(lo);
        self.add(hi);
    }

    fn merge(&mut self, o: &BBox) {
        if o.min[0] <= o.max[0] {
            self.add_box(o.min, o.max);
        }
    }

    fn overlaps(&self, o: &BBox) -> bool {
        self.min[0] < o.max[0] && o.min[0] < self.max[0] && self.min[1] < o.max[1] && o.min[1] < self.max[1]
    }
}

/// SVG elements and the box they cover.
#[derive(Default)]
struct Canvas {
    body: String,
    bbox: BBox,
}

impl Canvas {
    fn el(&mut self, s: String) {
        self.body.push_str(&s);
        self.body.push('\n');
    }

    fn polygon(&mut self, pts: &[P2], fill: &str, edge: &str, width: f64) {
        self.el(format!(
            r#"<polygon points="{}" fill="{fill}" stroke="{edge}" stroke-width="{width}" stroke-linejoin="round"/>"#,
            points_attr(pts)
        ));
        for &p in pts {
            self.bbox.add(p);
        }
    }

    /// Text whose box (one line of `size` px) has its top-left corner at `tl`, on a white halo.
    fn text(&mut self, tl: P2, text: &str, size: f64, color: &str, extra: &str) {
        self.el(format!(
            r#"<text x="{}" y="{}" font-size="{size}" fill="{color}" stroke="white" stroke-width="3" stroke-linejoin="round" paint-order="stroke"{extra}>{}</text>"#,
            num(tl[0]),
            num(tl[1] + size * 0.82),
            esc(text)
        ));
        self.bbox.add_box(tl, [tl[0] + text_width(text, size), tl[1] + size]);
    }
}

/// Greedy label placement: the first candidate box around an anchor that overlaps nothing
/// taken so far (labels and obstacles).
#[derive(Default)]
struct Labels {
    taken: Vec<BBox>,
}

impl Labels {
    fn obstacle_around(&mut self, p: P2, r: f64) {
        self.taken.push(BBox { min: [p[0] - r, p[1] - r], max: [p[0] + r, p[1] + r] });
    }

    /// Top-left corner of a `w × h` box near `anchor`, at least `r0` from it.
    fn place(&mut self, anchor: P2, w: f64, h: f64, r0: f64) -> P2 {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codegen::model::CoordinateKind;
    use crate::engine::{GeneratedEngine, GenericEngine};

    fn model() -> Model {
        Model::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/model.yaml")).unwrap()
    }

    fn evaluate(engine: &mut dyn Engine, q: &[f64]) {
        let zeros = vec![0.0; q.len()];
        engine.evaluate(q, &zeros, &zeros, &[0.0; 6]).unwrap();
    }

    fn drawing_at(model: &Model, q: &[f64], title: &str) -> String {
        let mut engine = GenericEngine::new(model.clone());
        evaluate(&mut engine, q);
        svg(model, &engine, title)
    }

    fn title_at(model: &Model, q: &[f64]) -> String {
        let mut t = format!("{}:", model.name);
        for (i, (c, v)) in model.coordinates.iter().zip(q).enumerate() {
            let sep = if i == 0 { "" } else { "," };
            match c.kind {
                CoordinateKind::Angle => {
                    let _ = write!(t, "{sep} {} = {:.2}°", c.name, v.to_degrees());
                }
                CoordinateKind::Length => {
                    let _ = write!(t, "{sep} {} = {:.3} m", c.name, v);
                }
            }
        }
        t
    }

    /// Light well-formedness check: every opened tag is closed, in order; no stray `<`, `>`
    /// or `&` in text or attributes; quotes balanced.
    fn check_well_formed(svg: &str) -> Result<(), String> {
        let mut stack: Vec<String> = Vec::new();
        let mut rest = svg;
        while let Some(i) = rest.find('<') {
            check_text(&rest[..i])?;
            let j = rest[i..].find('>').ok_or("unterminated tag")? + i;
            let tag = &rest[i + 1..j];
            if tag.contains('<') {
                return Err(format!("`<` inside tag `{tag}`"));
            }
            if tag.matches('"').count() % 2 != 0 {
                return Err(format!("odd quotes in `{tag}`"));
            }
            check_text(tag)?;
            if let Some(name) = tag.strip_prefix('/') {
                let open = stack.pop().ok_or(format!("`</{name}>` with nothing open"))?;
                if open != name.trim() {
                    return Err(format!("`<{open}>` closed by `</{name}>`"));
                }
            } else if !tag.ends_with('/') {
                let name = tag.split_whitespace().next().ok_or("empty tag")?;
                if stack.is_empty() && name != "svg" {
                    return Err(format!("`<{name}>` outside <svg>"));
                }
                stack.push(name.to_string());
            }
            rest = &rest[j + 1..];
        }
        check_text(rest)?;
        if !stack.is_empty() {
            return Err(format!("unclosed: {stack:?}"));
        }
        Ok(())
    }

    fn check_text(text: &str) -> Result<(), String> {
        for (i, _) in text.match_indices('&') {
            if !["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"].iter().any(|e| text[i..].starts_with(e)) {
                return Err(format!("bare `&` in `{text}`"));
            }
        }
        if text.contains('>') {
            return Err(format!("bare `>` in `{text}`"));
        }
        Ok(())
    }

    #[test]
    fn home_drawing_is_well_formed_and_complete() {
        let model = model();
        let home = model.home();
        let svg = drawing_at(&model, &home, &title_at(&model, &home));
        // VDCGEN_DRAW_SVG=/tmp/manipulator.svg cargo test --lib draw:: writes it for a look.
        if let Ok(path) = std::env::var("VDCGEN_DRAW_SVG") {
            std::fs::write(path, &svg).unwrap();
        }
        assert!(svg.starts_with("<svg "), "{}", &svg[..40]);
        assert!(svg.trim_end().ends_with("</svg>"));
        check_well_formed(&svg).unwrap();
        for f in &model.frames {
            assert!(svg.contains(&format!(">{}</text>", f.name)), "frame {} not labelled", f.name);
            assert!(
                svg.contains(&format!("<title>frame {}</title>", f.name)),
                "frame {} has no axes",
                f.name
            );
        }
        for b in &model.bodies {
            assert!(svg.contains(&format!("<title>{} (", b.name)), "body {} has no hover title", b.name);
        }
        for c in &model.cylinders {
            assert!(svg.contains(&format!("<title>cylinder {} ", c.name)), "cylinder {} not drawn", c.name);
        }
        for link in ["lift link", "tilt link", "telescope", "base (fixed)"] {
            assert!(svg.contains(&format!("<title>{link}")), "{link} not drawn");
        }
        assert!(svg.contains(">0.5 m</text>"), "scale bar label");
        assert!(svg.contains("2× the bore and rod diameters"), "legend on cylinder widths");
        assert!(svg.contains("<title>end effector D22</title>"));
        assert!(svg.contains("theta1 = 45.00°, theta2 = -90.00°, x3 = 0.500 m"), "title line");
        assert!(svg.contains(r#"fill="white"/>"#), "background");
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "non-finite numbers");
        assert!(!svg.contains("-0.00"));
    }

    #[test]
    fn drawing_is_deterministic_and_engine_independent() {
        let model = model();
        let home = model.home();
        let a = drawing_at(&model, &home, "t");
        assert_eq!(a, drawing_at(&model, &home, "t"));
        let mut generic = GenericEngine::new(model.clone());
        evaluate(&mut generic, &home);
        assert_eq!(svg(&model, &generic, "t"), svg(&model, &generic, "t"));
        let mut generated = GeneratedEngine::for_model(&model).unwrap();
        evaluate(&mut generated, &home);
        assert_eq!(a, svg(&model, &generated, "t"));
    }

    #[test]
    fn model_text_is_escaped() {
        assert_eq!(esc(r#"a<b>&"c"'d'"#), "a&lt;b&gt;&amp;&quot;c&quot;&apos;d&apos;");
        let mut model = model();
        model.name = "m<&>\"".to_string();
        model.frames[1].name = "B<11>&\"'".to_string();
        model.bodies[0].name = "<base & co>".to_string();
        model.cylinders[0].name = "lift\"<".to_string();
        model.structures[0].name = "<s>".to_string();
        let svg = drawing_at(&model, &model.home(), "title <script>&");
        check_well_formed(&svg).unwrap();
        assert!(svg.contains(">B&lt;11&gt;&amp;&quot;&apos;</text>"));
        assert!(svg.contains("<title>&lt;base &amp; co&gt; ("));
        assert!(svg.contains("<title>title &lt;script&gt;&amp;</title>"));
        assert!(svg.contains("model m&lt;&amp;&gt;&quot;"));
        assert!(svg.contains("<title>cylinder lift&quot;&lt; "));
        assert!(svg.contains("<title>&lt;s&gt; link"));
        assert!(!svg.contains("<script") && !svg.contains("<base") && !svg.contains("<11>"));
    }

    #[test]
    fn drawing_follows_the_configuration() {
        let model = model();
        let home = model.home();
        let q: Vec<f64> = model.coordinate_ranges().iter().map(|r| r.0 + 0.3 * (r.1 - r.0)).collect();
        let moved = drawing_at(&model, &q, &title_at(&model, &q));
        if let Ok(path) = std::env::var("VDCGEN_DRAW_SVG") {
            std::fs::write(format!("{path}.moved.svg"), &moved).unwrap();
        }
        check_well_formed(&moved).unwrap();
        assert_ne!(moved, drawing_at(&model, &home, &title_at(&model, &q)));
    }

    #[test]
    fn helpers() {
        assert_eq!(nice_length(0.8), 0.5);
        assert_eq!(nice_length(0.3), 0.2);
        assert_eq!(nice_length(0.15), 0.1);
        assert_eq!(nice_length(5.0), 5.0);
        assert_eq!(fmt_len(0.5), "0.5");
        assert_eq!(fmt_len(2.0), "2");
        assert_eq!(num(-0.001), "0.00");
        assert_eq!(num(1.005), "1.00");
        let square = convex_hull(&[[0.0, 0.0], [1.0, 0.0], [0.5, 0.2], [1.0, 1.0], [0.0, 1.0]]);
        assert_eq!(square.len(), 4);
        assert_eq!(convex_hull(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]), vec![[0.0, 0.0], [2.0, 2.0]]);
        let mut labels = Labels::default();
        let a = labels.place([0.0, 0.0], 20.0, 10.0, 3.0);
        let b = labels.place([0.0, 0.0], 20.0, 10.0, 3.0);
        assert!(a != b, "coincident labels are offset");
    }
}
