//! The PNG figure of a closed-loop run (issue 12 item 3): panels of time series stacked in a
//! grid, each with its own y axis and legend (plotters, the embedded DejaVu Sans of
//! [`crate::plot`]).

use image::ImageEncoder;
use plotters::prelude::*;
use std::path::Path;

/// One panel: a caption, a y-axis label and named series over the shared time axis.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Caption above the panel.
    pub caption: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// `(name, values)`, one value per time sample (non-finite values are skipped).
    pub series: Vec<(String, Vec<f64>)>,
}

/// Okabe–Ito colours, distinct for colour-blind readers.
const COLORS: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// Writes `panels` (two columns, as many rows as needed) against `time` (s) as a PNG.
pub fn write_png(path: &Path, title: &str, time: &[f64], panels: &[Panel]) -> Result<(), String> {
    crate::plot::register_font()?;
    let rows = panels.len().div_ceil(2).max(1) as u32;
    let (w, h) = (1600u32, 60 + 380 * rows);
    let mut pixels = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root.titled(title, ("sans-serif", 26)).map_err(|e| e.to_string())?;
        let areas = root.split_evenly((rows as usize, 2));
        let (t0, t1) = (time.first().copied().unwrap_or(0.0), time.last().copied().unwrap_or(1.0).max(1e-9));
        for (panel, area) in panels.iter().zip(&areas) {
            let finite = panel.series.iter().flat_map(|(_, v)| v.iter().copied()).filter(|v| v.is_finite());
            let (lo, hi) = finite.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
            let (lo, hi) = if lo > hi { (-1.0, 1.0) } else { (lo, hi) };
            let pad = ((hi - lo) * 0.05).max(1e-12 * hi.abs().max(1.0));
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.caption, ("sans-serif", 20))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc("Time [s]")
                .y_desc(panel.y_label.as_str())
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(|e| e.to_string())?;
            for (k, (name, values)) in panel.series.iter().enumerate() {
                let color = COLORS[k % COLORS.len()];
                let points = time.iter().zip(values).filter(|(_, v)| v.is_finite()).map(|(&t, &v)| (t, v));
                chart
                    .draw_series(LineSeries::new(points, color.stroke_width(2)))
                    .map_err(|e| e.to_string())?
                    .label(name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&pixels, w, h, image::ColorType::Rgb8)
        .map_err(|e| e.to_string())?;
    crate::output::write_atomic(path, &png).map_err(|e| format!("cannot write {}: {e}", path.display()))
}
