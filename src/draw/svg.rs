//! The SVG text of a drawing: colours, fonts and elements around what `geometry.rs` computes.
//! Every text from the model or the title is XML-escaped; every coordinate has two decimals.

// Text for XML content and attribute values: the exports' one rule.
use crate::export::xml::attr as esc;
use std::fmt::Write as _;

use super::geometry::{
    centroid, convex_hull, link_width, nice_length, strip, text_width, unit, BBox, Geometry, Labels, Scale,
    AXIS_LEN, COM_R, CYL_WIDTH_FACTOR, EE_R, LABEL_FONT, MARGIN, P2, PIN_R,
};
use crate::codegen::model::Model;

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
/// Font size of the bodies' names beside their centres of mass, px (smaller than frame labels).
const COM_FONT: f64 = 9.5;

/// The drawing of `model` with the parts `geo` computed at the configuration whose cylinder
/// strokes are `strokes` (see [`super::svg`]).
pub(super) fn document(model: &Model, geo: &Geometry, strokes: &[f64], title: &str) -> String {
    let scale = Scale::fit(geo);
    let (s, extent) = (scale.px_per_m, scale.extent);
    let px = |p: [f64; 2]| scale.px(p);
    let px3 = |p: [f64; 3]| scale.px([p[0], p[1]]);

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
        let stroke = strokes.get(c.cylinder).map_or(String::new(), |x| format!(", stroke {x:.3} m"));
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
        let p = px(geo.frames[f].origin);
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
    let ee_p = px(geo.frames[ee].origin);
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
    for (f, mark) in geo.frames.iter().enumerate() {
        let o = px(mark.origin);
        let mut el = format!("<g class=\"frame\"><title>frame {}</title>", esc(&model.frames[f].name));
        for (axis, color, marker) in [(mark.axes[0], X_COLOR, "ax"), (mark.axes[1], Y_COLOR, "ay")] {
            let d = [axis[0] * AXIS_LEN, -axis[1] * AXIS_LEN];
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
        let tl = labels.place(px(geo.frames[f].origin), w, h, 3.0);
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

    // Body names beside their centre-of-mass symbols, last: they give way to everything else.
    for (b, &c) in model.bodies.iter().zip(&geo.coms) {
        let (w, h) = (text_width(&b.name, COM_FONT), COM_FONT);
        let tl = labels.place(px3(c), w, h, COM_R + 1.5);
        out.text(tl, &b.name, COM_FONT, MUTED, r#" font-style="italic""#);
    }

    // Title above; scale bar and legend below.
    let drawing = out.bbox;
    let left = drawing.min[0];
    let mut header = Canvas::default();
    let mut sub = format!("model {} · world x–y (x right, y up)", model.name);
    for (i, (c, x)) in model.cylinders.iter().zip(strokes).enumerate() {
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
        footer.text([tx, row(1)], "centre of mass of a body, with its name", fs, INK, "");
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

/// SVG elements and the box they cover.
#[derive(Default)]
struct Canvas {
    /// The elements, one a line.
    body: String,
    /// The box they cover, drawing units.
    bbox: BBox,
}

impl Canvas {
    /// Appends one element.
    fn el(&mut self, s: String) {
        self.body.push_str(&s);
        self.body.push('\n');
    }

    /// A filled, outlined polygon.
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

/// An arrow-head marker for the axes.
fn marker(id: &str, color: &str) -> String {
    format!(
        r#"<marker id="{id}" viewBox="0 0 10 10" refX="8" refY="5" markerWidth="5" markerHeight="5" orient="auto"><path d="M0,1 L9,5 L0,9 Z" fill="{color}"/></marker>"#
    )
}

/// A length with as few digits as it needs (at most four decimals).
fn fmt_len(v: f64) -> String {
    let s = format!("{v:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codegen::model::CoordinateKind;
    use crate::draw::geometry::Scale;
    use crate::engine::{Engine, GeneratedEngine, GenericEngine};

    use super::super::svg;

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
            if !tag.matches('"').count().is_multiple_of(2) {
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
        let (geo, _) = geometry_at(&model, &home);
        assert_eq!(geo.links.len(), 3, "lift link, tilt link, telescope");
        for link in geo.links.iter().map(|l| l.name.as_str()).chain(["base (fixed)"]) {
            assert!(svg.contains(&format!("<title>{link}")), "{link} not drawn");
        }
        // The default model spans about 2.4 m: the scale bar is the largest of 1, 2, 5 × 10ⁿ m
        // under a quarter of that.
        assert!(svg.contains(">0.5 m</text>"), "scale bar label");
        assert!(svg.contains("2× the bore and rod diameters"), "legend on cylinder widths");
        let ee = &model.frames[model.end_effector.0].name;
        assert!(svg.contains(&format!("<title>end effector {ee}</title>")));
        let title = title_at(&model, &home);
        assert!(
            svg.contains(&format!("<title>{title}</title>")) && svg.contains(&format!(">{title}</text>"))
        );
        assert!(svg.contains(r#"fill="white"/>"#), "background");
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "non-finite numbers");
        assert!(!svg.contains("-0.00"));
    }

    /// The boxes of the drawing's upright labels: `(text, x0, y0, x1, y1)` from each `<text>`'s
    /// position, font size and the width estimate the placement used.
    fn label_boxes(svg: &str) -> Vec<(String, f64, f64, f64, f64)> {
        let attr = |el: &str, name: &str| -> Option<f64> {
            let k = el.find(&format!(" {name}=\""))? + name.len() + 3;
            el[k..].split('"').next()?.parse().ok()
        };
        svg.split("<text ")
            .skip(1)
            .filter(|el| !el.starts_with("x=\"0\""))
            .filter_map(|el| {
                let (head, rest) = el.split_once('>')?;
                let head = format!(" {head}");
                let text = rest.split("</text>").next()?.to_string();
                let (x, y, size) = (attr(&head, "x")?, attr(&head, "y")?, attr(&head, "font-size")?);
                let w = text_width(&text, size) * if head.contains("bold") { 1.1 } else { 1.0 };
                let top = y - size * 0.82;
                Some((text, x, top, x + w, top + size))
            })
            .collect()
    }

    /// Every body's name is written beside its centre of mass, and no two labels of the drawing
    /// overlap (the default model had Bc2/B32/Tc1 and Bc1/B31 on top of each other once). The
    /// negative control: the same check finds the overlap of two labels put at one place.
    #[test]
    fn bodies_are_named_and_labels_do_not_overlap() {
        let model = model();
        let home = model.home();
        for q in [home.clone(), model.coordinate_ranges().iter().map(|r| r.0 + 0.7 * (r.1 - r.0)).collect()] {
            let svg = drawing_at(&model, &q, "t");
            let boxes = label_boxes(&svg);
            assert!(boxes.len() >= model.frames.len() + model.bodies.len(), "{} labels", boxes.len());
            for b in &model.bodies {
                assert!(boxes.iter().any(|l| l.0 == b.name), "body {} not named in the drawing", b.name);
            }
            let overlap = |a: &(String, f64, f64, f64, f64), b: &(String, f64, f64, f64, f64)| {
                a.1 < b.3 && b.1 < a.3 && a.2 < b.4 && b.2 < a.4
            };
            for (i, a) in boxes.iter().enumerate() {
                for b in &boxes[i + 1..] {
                    assert!(!overlap(a, b), "labels {:?} and {:?} overlap", a.0, b.0);
                }
            }
            let twice = label_boxes(&format!(
                "{svg}<text x=\"10\" y=\"10\" font-size=\"11\">Bc2</text><text x=\"14\" y=\"12\" font-size=\"11\">B32</text>"
            ));
            let n = twice.len();
            assert!(overlap(&twice[n - 2], &twice[n - 1]));
        }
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

    /// The parts of the drawing at `q`, and the engine's frame positions there.
    fn geometry_at(model: &Model, q: &[f64]) -> (Geometry, Vec<[f64; 3]>) {
        let mut engine = GenericEngine::new(model.clone());
        evaluate(&mut engine, q);
        let n = model.frames.len();
        let pos: Vec<[f64; 3]> = (0..n).map(|f| engine.position(f)).collect();
        let rot: Vec<[[f64; 3]; 3]> = (0..n).map(|f| engine.rotation(f)).collect();
        (Geometry::collect(model, &pos, &rot), pos)
    }

    /// Every frame's origin dot sits at the engine's position of that frame, scaled; so does
    /// the end-effector ring, at home and away from it.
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
        let at_home = drawing_at(&model, &home, &title_at(&model, &q));
        let dot = |p: P2| format!(r#"<circle cx="{}" cy="{}" r="1.80""#, num(p[0]), num(p[1]));
        let ring = |p: P2| format!(r#"<circle cx="{}" cy="{}" r="{}""#, num(p[0]), num(p[1]), num(EE_R));
        let ee = model.end_effector.0;
        let mut ee_at = Vec::new();
        for (config, drawing) in [(&home, &at_home), (&q, &moved)] {
            let (geo, pos) = geometry_at(&model, config);
            let scale = Scale::fit(&geo);
            for (f, p) in pos.iter().enumerate() {
                let d = dot(scale.px([p[0], p[1]]));
                assert!(drawing.contains(&d), "frame {}: no `{d}`", model.frames[f].name);
            }
            ee_at.push(ring(scale.px([pos[ee][0], pos[ee][1]])));
            assert!(drawing.contains(&ee_at[ee_at.len() - 1]), "end effector ring");
        }
        assert!(!at_home.contains(&ee_at[1]) && !moved.contains(&ee_at[0]), "the end effector moved");
    }

    #[test]
    fn number_formats() {
        assert_eq!(fmt_len(0.5), "0.5");
        assert_eq!(fmt_len(2.0), "2");
        assert_eq!(fmt_len(0.00012), "0.0001");
        assert_eq!(num(-0.001), "0.00");
        assert_eq!(num(1.005), "1.00");
        assert_eq!(num(-2.5), "-2.50");
        assert_eq!(points_attr(&[[1.0, -2.0], [0.125, 3.0]]), "1.00,-2.00 0.12,3.00");
    }
}
