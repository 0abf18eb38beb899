//! PNG figures of the hydraulic cylinders' forces and strokes over time.
//!
//! [`forces_png`] lays the figure out as a hydraulics paper does: one row per cylinder, the force
//! in kN on the left and the stroke in mm on the right, both against time in s, with a title on
//! top. The text is set in DejaVu Sans, embedded in the binary (the `dejavu` crate) and handed to
//! plotters' `ab_glyph` renderer, so drawing needs no system font, fontconfig or freetype.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use image::ImageEncoder;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Width of the figure in pixels.
const WIDTH: u32 = 1400;
/// Height of one cylinder's row in pixels.
const ROW_HEIGHT: u32 = 350;
/// Height of the band that holds the title, in pixels.
const TITLE_HEIGHT: u32 = 50;
/// Most cylinders one figure takes (the pixel buffer grows by 1.5 MB a row).
pub const MAX_CYLINDERS: usize = 64;

/// The family name the embedded font is registered under; plotters' own defaults use it too.
const FONT: &str = "sans-serif";
/// Line colour of the forces (Okabe–Ito blue, distinct for colour-blind readers).
const FORCE_COLOR: RGBColor = RGBColor(0, 114, 178);
/// Line colour of the strokes (Okabe–Ito vermillion).
const STROKE_COLOR: RGBColor = RGBColor(213, 94, 0);

/// Line colour of the capacity and stroke-limit lines (Okabe–Ito reddish purple, dashed).
const LIMIT_COLOR: RGBColor = RGBColor(204, 121, 167);
/// Largest and smallest font sizes of the title: a long title shrinks to fit the width.
const TITLE_FONT: (u32, u32) = (28, 12);

/// One cylinder's time series, sampled at the times passed to [`forces_png`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// The cylinder's name, shown in the caption of both its panels.
    pub name: String,
    /// The force the cylinder exerts, in N (plotted in kN).
    pub force_n: Vec<f64>,
    /// The cylinder's stroke, in m (plotted in mm).
    pub stroke_m: Vec<f64>,
    /// What the cylinder can do, drawn as dashed lines so the margin shows; `None` draws none.
    pub limits: Option<Limits>,
}

/// A cylinder's force capacity and stroke, the dashed lines of its panels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest push, N (positive): supply pressure on the piston side, return pressure on the
    /// rod side.
    pub push_n: f64,
    /// Largest pull, N (negative): supply pressure on the rod side, return on the piston side.
    pub pull_n: f64,
    /// Stroke, m: the stroke stays in `[0, stroke_m]`.
    pub stroke_m: f64,
}

impl Limits {
    /// The limits of a cylinder with `piston_area` and `annulus_area` (m²) and `stroke` (m)
    /// between `supply` and `return_` pressures (Pa): `push = pS·A_a − pR·A_b`,
    /// `pull = −(pS·A_b − pR·A_a)`.
    pub fn new(piston_area: f64, annulus_area: f64, stroke: f64, supply: f64, return_: f64) -> Self {
        Limits {
            push_n: supply * piston_area - return_ * annulus_area,
            pull_n: -(supply * annulus_area - return_ * piston_area),
            stroke_m: stroke,
        }
    }
}

/// Why a figure could not be made; every message names the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The data cannot be plotted (no samples, mismatched lengths, non-finite values, ...).
    #[error("cannot plot {}: {reason}", path.display())]
    InvalidInput {
        /// The PNG file that was asked for.
        path: PathBuf,
        /// What is wrong with the data.
        reason: String,
    },
    /// plotters failed while drawing into the pixel buffer.
    #[error("cannot draw {}: {message}", path.display())]
    Draw {
        /// The PNG file that was asked for.
        path: PathBuf,
        /// plotters' description of the failure.
        message: String,
    },
    /// The pixels could not be encoded as PNG.
    #[error("cannot encode {} as PNG: {message}", path.display())]
    Encode {
        /// The PNG file that was asked for.
        path: PathBuf,
        /// The encoder's description of the failure.
        message: String,
    },
    /// The PNG file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The PNG file that was asked for.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

/// The size in pixels, `(width, height)`, of the figure [`forces_png`] draws for `n_cylinders`.
pub fn figure_size(n_cylinders: usize) -> (u32, u32) {
    let rows = u32::try_from(n_cylinders).unwrap_or(u32::MAX);
    (WIDTH, TITLE_HEIGHT.saturating_add(ROW_HEIGHT.saturating_mul(rows)))
}

/// Draws the forces and strokes of `cylinders` against `time` (s) and writes them to `path` as PNG.
///
/// The figure is [`figure_size`]`(cylinders.len())` pixels: `title` on top, then one row per
/// cylinder with two panels, force in kN (left) and stroke in mm (right) against time in s, each
/// captioned with the cylinder's name, with labelled axes and a light grid.
///
/// Every series must have as many samples as `time`, all values must be finite, and there must
/// be 1 to [`MAX_CYLINDERS`] cylinders; otherwise [`PlotError::InvalidInput`] is returned and no
/// file is written.
pub fn forces_png(path: &Path, title: &str, time: &[f64], cylinders: &[Series]) -> Result<(), PlotError> {
    let invalid = |reason: String| PlotError::InvalidInput { path: path.to_path_buf(), reason };
    validate(time, cylinders).map_err(invalid)?;

    let (width, height) = figure_size(cylinders.len());
    let mut pixels = vec![0u8; width as usize * height as usize * 3];
    draw(&mut pixels, (width, height), title, time, cylinders)
        .map_err(|message| PlotError::Draw { path: path.to_path_buf(), message })?;

    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&pixels, width, height, image::ColorType::Rgb8)
        .map_err(|e| PlotError::Encode { path: path.to_path_buf(), message: e.to_string() })?;
    crate::output::write_atomic(path, &png)
        .map_err(|source| PlotError::Write { path: path.to_path_buf(), source })
}

/// Checks that the data can be plotted, or says why not.
fn validate(time: &[f64], cylinders: &[Series]) -> Result<(), String> {
    if time.is_empty() {
        return Err("no time samples".into());
    }
    if cylinders.is_empty() {
        return Err("no cylinders".into());
    }
    if cylinders.len() > MAX_CYLINDERS {
        return Err(format!("{} cylinders, at most {MAX_CYLINDERS} fit in one figure", cylinders.len()));
    }
    if let Some(i) = time.iter().position(|t| !t.is_finite()) {
        return Err(format!("time[{i}] is {}", time[i]));
    }
    for c in cylinders {
        if let Some(l) = &c.limits {
            if ![l.push_n, l.pull_n, l.stroke_m].iter().all(|v| v.is_finite()) || l.pull_n > l.push_n {
                return Err(format!("cylinder {:?}: limits {l:?} are not finite with pull ≤ push", c.name));
            }
        }
        for (what, values) in [("force_n", &c.force_n), ("stroke_m", &c.stroke_m)] {
            if values.len() != time.len() {
                return Err(format!(
                    "cylinder {:?} has {} {what} samples for {} times",
                    c.name,
                    values.len(),
                    time.len()
                ));
            }
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(format!("cylinder {:?}: {what}[{i}] is {}", c.name, values[i]));
            }
        }
    }
    Ok(())
}

/// Registers the embedded DejaVu Sans as plotters' sans-serif font, once per process.
pub(crate) fn register_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
                .map_err(|_| "the embedded DejaVu Sans font could not be parsed".to_string())
        })
        .clone()
}

/// Draws the whole figure into `pixels` (RGB, row-major, `size.0 × size.1`).
fn draw(
    pixels: &mut [u8],
    size: (u32, u32),
    title: &str,
    time: &[f64],
    cylinders: &[Series],
) -> Result<(), String> {
    register_font()?;
    let root = BitMapBackend::with_buffer(pixels, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (title_band, body) = root.split_vertically(TITLE_HEIGHT);
    let size = title_size(title, |s| {
        title_band
            .estimate_text_size(title, &(FONT, s).into_font().into())
            .map(|(w, _)| w)
            .unwrap_or(u32::MAX)
    });
    let title = elide(title, |t| {
        title_band.estimate_text_size(t, &(FONT, size).into_font().into()).map(|(w, _)| w).unwrap_or(u32::MAX)
    });
    title_band.titled(&title, (FONT, size).into_font().color(&BLACK)).map_err(|e| e.to_string())?;

    let panels = body.split_evenly((cylinders.len(), 2));
    for (cylinder, row) in cylinders.iter().zip(panels.chunks(2)) {
        let force_kn: Vec<f64> = cylinder.force_n.iter().map(|f| f / 1e3).collect();
        let stroke_mm: Vec<f64> = cylinder.stroke_m.iter().map(|x| x * 1e3).collect();
        let lim = cylinder.limits;
        let left = Panel {
            caption: format!("{}: force", cylinder.name),
            y_desc: "Force [kN]",
            unit: "kN",
            color: FORCE_COLOR,
            lines: lim.map(|l| [(l.push_n / 1e3, "push capacity"), (l.pull_n / 1e3, "pull capacity")]),
        };
        let right = Panel {
            caption: format!("{}: stroke", cylinder.name),
            y_desc: "Stroke [mm]",
            unit: "mm",
            color: STROKE_COLOR,
            lines: lim.map(|l| [(l.stroke_m * 1e3, "stroke end"), (0.0, "stroke start")]),
        };
        left.draw(&row[0], time, &force_kn).map_err(|e| e.to_string())?;
        right.draw(&row[1], time, &stroke_mm).map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

/// The title's font size: the largest in [`TITLE_FONT`] at which `width(size)` (pixels) leaves a
/// margin of 20 pixels each side.
fn title_size(title: &str, width: impl Fn(u32) -> u32) -> u32 {
    let _ = title;
    let (big, small) = TITLE_FONT;
    (small..=big).rev().find(|&s| width(s) + 40 <= WIDTH).unwrap_or(small)
}

/// `title` shortened in its middle with "…" until `width` (pixels) fits, for a title that does not
/// fit even at the smallest size (a long CSV path).
fn elide(title: &str, width: impl Fn(&str) -> u32) -> String {
    let chars: Vec<char> = title.chars().collect();
    let mut keep = chars.len();
    loop {
        let t = if keep == chars.len() {
            title.to_string()
        } else {
            let head: String = chars[..keep / 2].iter().collect();
            let tail: String = chars[chars.len() - (keep - keep / 2)..].iter().collect();
            format!("{head}…{tail}")
        };
        if keep == 0 || width(&t) + 40 <= WIDTH {
            return t;
        }
        keep -= 1;
    }
}

/// What differs between the two panels of a row.
struct Panel {
    caption: String,
    y_desc: &'static str,
    /// The unit of the y axis, for the line labels.
    unit: &'static str,
    color: RGBColor,
    /// Dashed horizontal lines (value in the panel's unit, label), kept inside the y range.
    lines: Option<[(f64, &'static str); 2]>,
}

impl Panel {
    /// Draws `y` against `time` in `area`, with axes, grid and caption.
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        time: &[f64],
        y: &[f64],
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let (t0, t1) = span(time, 0.0);
        // The limit lines belong in the picture: the margin to them is what an engineer reads.
        let limits: Vec<f64> = self.lines.iter().flatten().map(|l| l.0).collect();
        let all: Vec<f64> = y.iter().copied().chain(limits.iter().copied()).collect();
        let (y0, y1) = span(&all, 0.05);
        let mut chart = ChartBuilder::on(area)
            .caption(&self.caption, (FONT, 20))
            .margin_top(4)
            .margin_bottom(8)
            .margin_left(12)
            .margin_right(24)
            .x_label_area_size(48)
            .y_label_area_size(90)
            .build_cartesian_2d(t0..t1, y0..y1)?;
        chart
            .configure_mesh()
            .bold_line_style(RGBColor(205, 205, 205))
            .light_line_style(RGBColor(238, 238, 238))
            .axis_style(BLACK)
            .max_light_lines(4)
            .x_labels(10)
            .y_labels(7)
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .x_desc("Time [s]")
            .y_desc(self.y_desc)
            .draw()?;
        for &(v, label) in self.lines.iter().flatten() {
            chart.draw_series(DashedLineSeries::new(
                [(t0, v), (t1, v)],
                10,
                6,
                LIMIT_COLOR.stroke_width(1),
            ))?;
            // The label sits just inside the line, on the side facing the data.
            let above = v <= (y0 + y1) / 2.0;
            let pos = Pos::new(HPos::Left, if above { VPos::Bottom } else { VPos::Top });
            let text = format!("{label} {} {}", tick(&((v * 10.0).round() / 10.0)), self.unit);
            let offset = if above { -3 } else { 3 };
            let style = (FONT, 14).into_font().color(&LIMIT_COLOR).pos(pos);
            chart.draw_series(std::iter::once(
                EmptyElement::at((t0, v)) + Text::new(text, (6, offset), style),
            ))?;
        }
        chart.draw_series(LineSeries::new(
            time.iter().copied().zip(y.iter().copied()),
            self.color.stroke_width(2),
        ))?;
        Ok(())
    }
}

/// A tick label as a paper prints it: no trailing zeros ("2", not "2.0") and a true minus sign.
fn tick(v: &f64) -> String {
    // Tick values are round numbers up to the float noise of their computation: six decimals keep
    // them, and cut the noise ("0.30000000000000004" becomes "0.3").
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    match s.strip_prefix('-') {
        Some("0") => "0".to_string(),
        Some(magnitude) => format!("\u{2212}{magnitude}"),
        None => s.to_string(),
    }
}

/// The range `values` spans, widened by `pad` of its width on each side; a single value gets a
/// range around it so that the axis still has ticks.
fn span(values: &[f64], pad: f64) -> (f64, f64) {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if hi > lo {
        let d = (hi - lo) * pad;
        (lo - d, hi + d)
    } else {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        (lo - d, lo + d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three cylinders with sinusoidal forces (tens of kN) and strokes (around 0.2 m) over 10 s.
    fn sinusoids() -> (Vec<f64>, Vec<Series>) {
        let time: Vec<f64> = (0..=2000).map(|i| f64::from(i) * 0.005).collect();
        let names = ["lift cylinder", "tilt cylinder", "telescope cylinder"];
        let cylinders = names
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let k = k as f64;
                let w = 2.0 * std::f64::consts::PI * (0.2 + 0.15 * k);
                Series {
                    name: (*name).to_string(),
                    force_n: time.iter().map(|t| 15e3 * (k + 1.0) * (w * t).sin() + 5e3 * k).collect(),
                    stroke_m: time.iter().map(|t| 0.2 + 0.05 * (k + 1.0) * (w * t + k).cos()).collect(),
                    limits: None,
                }
            })
            .collect();
        (time, cylinders)
    }

    /// A path in the temp directory that no other test (or concurrent run) uses.
    fn scratch(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!("vdcgen-plot-{}-{name}", std::process::id()))
    }

    /// How many pixels of `img` inside columns `x0..x1` and rows `y0..y1` have exactly `color`.
    fn count(img: &image::RgbImage, (x0, x1): (u32, u32), (y0, y1): (u32, u32), color: RGBColor) -> usize {
        let want = image::Rgb([color.0, color.1, color.2]);
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| *img.get_pixel(x, y) == want)
            .count()
    }

    #[test]
    fn three_cylinders_make_a_png_with_both_curves_in_every_row() {
        let (time, cylinders) = sinusoids();
        let path = scratch("three.png");
        forces_png(&path, "Cylinder forces and strokes (synthetic)", &time, &cylinders).unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        std::fs::remove_file(&path).unwrap();

        assert_eq!(img.dimensions(), figure_size(3));
        assert_eq!(img.dimensions(), (1400, 50 + 3 * 350));
        let white = image::Rgb([255, 255, 255]);
        let ink = img.pixels().filter(|p| **p != white).count();
        assert!(ink > 20_000, "only {ink} non-white pixels");
        for row in 0..3 {
            let rows = (TITLE_HEIGHT + row * ROW_HEIGHT, TITLE_HEIGHT + (row + 1) * ROW_HEIGHT);
            let (left, right) = ((0, WIDTH / 2), (WIDTH / 2, WIDTH));
            assert!(count(&img, left, rows, FORCE_COLOR) > 500, "no force curve in row {row}");
            assert!(count(&img, right, rows, STROKE_COLOR) > 500, "no stroke curve in row {row}");
            assert_eq!(count(&img, right, rows, FORCE_COLOR), 0, "force drawn in the stroke panel");
            assert_eq!(count(&img, left, rows, STROKE_COLOR), 0, "stroke drawn in the force panel");
        }

        // To look at the figure: VDCGEN_PLOT_OUT=/tmp/forces_test.png cargo test -p vdcgen plot::
        if let Some(out) = std::env::var_os("VDCGEN_PLOT_OUT") {
            forces_png(Path::new(&out), "Cylinder forces and strokes (synthetic)", &time, &cylinders)
                .unwrap();
        }
    }

    #[test]
    fn constant_single_sample_series_still_plot() {
        let cylinders =
            [Series { name: "idle".into(), force_n: vec![0.0], stroke_m: vec![0.1], limits: None }];
        let path = scratch("constant.png");
        forces_png(&path, "constant", &[1.0], &cylinders).unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(img.dimensions(), figure_size(1));
    }

    #[test]
    fn tick_labels_drop_trailing_zeros_and_use_a_minus_sign() {
        assert_eq!(tick(&2.0), "2");
        assert_eq!(tick(&250.0), "250");
        assert_eq!(tick(&0.30000000000000004), "0.3");
        assert_eq!(tick(&-12.5), "\u{2212}12.5");
        assert_eq!(tick(&-1e-12), "0");
        assert_eq!(tick(&0.0), "0");
    }

    #[test]
    fn unwritable_path_is_an_error_naming_the_path() {
        let (time, cylinders) = sinusoids();
        let path = scratch("no-such-dir").join("forces.png");
        let err = forces_png(&path, "t", &time, &cylinders).unwrap_err();
        assert!(matches!(err, PlotError::Write { .. }), "{err:?}");
        let message = err.to_string();
        assert!(message.contains(&path.display().to_string()), "{message}");
        assert!(!path.exists());
    }

    #[test]
    fn bad_input_is_an_error_naming_the_path_and_writes_nothing() {
        let (time, mut cylinders) = sinusoids();
        cylinders[1].stroke_m.pop();
        let path = scratch("bad.png");
        let err = forces_png(&path, "t", &time, &cylinders).unwrap_err();
        assert!(matches!(err, PlotError::InvalidInput { .. }), "{err:?}");
        let message = err.to_string();
        assert!(message.contains(&path.display().to_string()), "{message}");
        assert!(message.contains("tilt cylinder"), "{message}");
        assert!(!path.exists());

        cylinders[1].stroke_m.push(f64::NAN);
        let message = forces_png(&path, "t", &time, &cylinders).unwrap_err().to_string();
        assert!(message.contains("stroke_m[2000] is NaN"), "{message}");
        assert!(forces_png(&path, "t", &[], &[]).is_err());
        assert!(forces_png(&path, "t", &time, &[]).is_err());
        assert!(!path.exists());
    }

    /// The capacity and stroke lines show in both panels of every row, inside the plotted range
    /// (the range grows to hold them); without limits there are none (the negative control).
    #[test]
    fn limits_draw_dashed_lines_in_both_panels() {
        let (time, mut cylinders) = sinusoids();
        let path = scratch("limits.png");
        forces_png(&path, "no limits", &time, &cylinders).unwrap();
        let plain = image::open(&path).unwrap().to_rgb8();
        // 80/45 mm cylinder at 190/10 bar: push 92.1 kN, far above the 15–55 kN of the data.
        let l = Limits::new(5.02655e-3, 3.43612e-3, 0.59, 190e5, 10e5);
        assert!((l.push_n - (190e5 * 5.02655e-3 - 10e5 * 3.43612e-3)).abs() < 1e-9);
        assert!(l.pull_n < 0.0 && l.pull_n > -l.push_n);
        for c in &mut cylinders {
            c.limits = Some(l);
        }
        forces_png(&path, "with limits", &time, &cylinders).unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        std::fs::remove_file(&path).unwrap();
        for row in 0..3 {
            let rows = (TITLE_HEIGHT + row * ROW_HEIGHT, TITLE_HEIGHT + (row + 1) * ROW_HEIGHT);
            for cols in [(0, WIDTH / 2), (WIDTH / 2, WIDTH)] {
                assert_eq!(count(&plain, cols, rows, LIMIT_COLOR), 0, "limit ink without limits");
                assert!(count(&img, cols, rows, LIMIT_COLOR) > 300, "no limit lines in row {row} {cols:?}");
            }
        }
        // Pull above push is refused.
        cylinders[0].limits = Some(Limits { push_n: -1.0, pull_n: 1.0, stroke_m: 0.1 });
        assert!(forces_png(&path, "t", &time, &cylinders).is_err());
    }

    /// A title too long for the figure shrinks, then loses its middle, but always fits.
    #[test]
    fn long_titles_shrink_and_elide_to_fit() {
        let width_at = |s: u32| move |t: &str| (t.chars().count() as u32) * s * 6 / 10;
        let short = "forces";
        assert_eq!(title_size(short, |s| width_at(s)(short)), TITLE_FONT.0);
        let long = "x".repeat(120);
        let size = title_size(&long, |s| width_at(s)(&long));
        assert!(size < TITLE_FONT.0 && size >= TITLE_FONT.1, "{size}");
        assert!(width_at(size)(&long) + 40 <= WIDTH);
        let huge = format!("/very/long/path/{}/motion.csv", "d".repeat(400));
        let size = title_size(&huge, |s| width_at(s)(&huge));
        assert_eq!(size, TITLE_FONT.1);
        let cut = elide(&huge, width_at(size));
        assert!(width_at(size)(&cut) + 40 <= WIDTH && cut.contains('…'), "{cut}");
        assert!(cut.starts_with("/very/long") && cut.ends_with("motion.csv"), "{cut}");
        assert_eq!(elide(short, width_at(size)), short);
    }
}
