//! PNG plots: control surfaces and time series. Text needs a TrueType font, loaded at run time
//! (nothing is bundled): `$CELLCTL_FONT`, else the first DejaVu/Liberation sans font found.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;

use crate::{Error, Result};

const FONT_CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/Library/Fonts/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

static FONT: OnceLock<std::result::Result<(), String>> = OnceLock::new();

fn ensure_font(png: &Path) -> Result<()> {
    let r = FONT.get_or_init(|| {
        let mut tried: Vec<PathBuf> = Vec::new();
        let env = std::env::var_os("CELLCTL_FONT").map(PathBuf::from);
        for p in env
            .into_iter()
            .chain(FONT_CANDIDATES.iter().map(PathBuf::from))
        {
            if let Ok(bytes) = std::fs::read(&p) {
                let leaked: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, leaked).is_ok()
                {
                    return Ok(());
                }
            }
            tried.push(p);
        }
        Err(format!(
            "no usable TrueType font for plot text (tried {tried:?}); set CELLCTL_FONT to a .ttf file"
        ))
    });
    r.clone().map_err(|message| Error::Plot {
        path: png.to_path_buf(),
        message,
    })
}

fn plot_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Maps v ∈ [-1, 1] to a blue–white–red diverging colour.
fn diverging(v: f64) -> RGBColor {
    let v = v.clamp(-1.0, 1.0);
    let lerp = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
    if v < 0.0 {
        let t = -v;
        RGBColor(
            lerp(255.0, 33.0, t),
            lerp(255.0, 102.0, t),
            lerp(255.0, 172.0, t),
        )
    } else {
        RGBColor(
            lerp(255.0, 178.0, v),
            lerp(255.0, 24.0, v),
            lerp(255.0, 43.0, v),
        )
    }
}

/// Draws a control surface Δu(ē, dē) on an n × n grid as a heat map. `du[i][j]` is at
/// e = grid[j], de = grid[i].
pub fn surface_heatmap(path: &Path, title: &str, grid: &[f64], du: &[Vec<f64>]) -> Result<()> {
    ensure_font(path)?;
    let root = BitMapBackend::new(path, (720, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
    let n = grid.len().max(2);
    let half = 1.0 / (n - 1) as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(-1.0 - half..1.0 + half, -1.0 - half..1.0 + half)
        .map_err(|e| plot_err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("normalised error e")
        .y_desc("normalised change of error de")
        .disable_mesh()
        .draw()
        .map_err(|e| plot_err(path, e))?;
    let mut cells = Vec::with_capacity(n * n);
    for (i, row) in du.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            let (x, y) = (grid[j], grid[i]);
            cells.push(Rectangle::new(
                [(x - half, y - half), (x + half, y + half)],
                diverging(v).filled(),
            ));
        }
    }
    chart.draw_series(cells).map_err(|e| plot_err(path, e))?;
    root.present().map_err(|e| plot_err(path, e))?;
    Ok(())
}

/// One line of a time-series panel.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// (t, y) points.
    pub points: Vec<(f64, f64)>,
}

/// One panel (subplot) of a time-series figure.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Y-axis description with unit, e.g. "Fz [N]".
    pub y_desc: String,
    /// Lines to draw.
    pub series: Vec<Series>,
    /// A setpoint drawn as a dashed line.
    pub setpoint: Option<f64>,
    /// A tolerance band (lo, hi) shaded around the setpoint.
    pub band: Option<(f64, f64)>,
}

const PALETTE: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// Draws panels stacked in a grid of `cols` columns sharing the time axis.
pub fn time_series(path: &Path, title: &str, panels: &[Panel], cols: usize) -> Result<()> {
    ensure_font(path)?;
    let cols = cols.max(1);
    let rows = panels.len().div_ceil(cols).max(1);
    let root =
        BitMapBackend::new(path, (560 * cols as u32, 260 * rows as u32 + 40)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
    let root = root
        .titled(title, ("sans-serif", 24))
        .map_err(|e| plot_err(path, e))?;
    let areas = root.split_evenly((rows, cols));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let mut t_min = f64::INFINITY;
        let mut t_max = f64::NEG_INFINITY;
        let mut y_min = f64::INFINITY;
        let mut y_max = f64::NEG_INFINITY;
        for s in &panel.series {
            for &(t, y) in &s.points {
                if t.is_finite() && y.is_finite() {
                    t_min = t_min.min(t);
                    t_max = t_max.max(t);
                    y_min = y_min.min(y);
                    y_max = y_max.max(y);
                }
            }
        }
        for v in panel
            .setpoint
            .into_iter()
            .chain(panel.band.into_iter().flat_map(|(a, b)| [a, b]))
        {
            y_min = y_min.min(v);
            y_max = y_max.max(v);
        }
        if !t_min.is_finite() {
            (t_min, t_max, y_min, y_max) = (0.0, 1.0, -1.0, 1.0);
        }
        if t_max <= t_min {
            t_max = t_min + 1.0;
        }
        let pad = ((y_max - y_min) * 0.08).max(1e-3);
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(32)
            .y_label_area_size(56)
            .build_cartesian_2d(t_min..t_max, (y_min - pad)..(y_max + pad))
            .map_err(|e| plot_err(path, e))?;
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .y_desc(panel.y_desc.as_str())
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| plot_err(path, e))?;
        if let Some((lo, hi)) = panel.band {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(t_min, lo), (t_max, hi)],
                    RGBColor(255, 220, 150).mix(0.5).filled(),
                )))
                .map_err(|e| plot_err(path, e))?;
        }
        if let Some(sp) = panel.setpoint {
            chart
                .draw_series(DashedLineSeries::new(
                    [(t_min, sp), (t_max, sp)],
                    6,
                    4,
                    BLACK.stroke_width(1),
                ))
                .map_err(|e| plot_err(path, e))?
                .label("setpoint")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK));
        }
        for (k, s) in panel.series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    colour.stroke_width(2),
                ))
                .map_err(|e| plot_err(path, e))?
                .label(s.label.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], colour));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(RGBColor(200, 200, 200))
            .draw()
            .map_err(|e| plot_err(path, e))?;
    }
    root.present().map_err(|e| plot_err(path, e))?;
    Ok(())
}

/// A categorical heat map: `values[r][c]` at row label `rows[r]`, column label `cols[c]`, each cell
/// coloured on white → red between `lo` and `hi` and labelled with its value (`—` for none).
pub fn category_heatmap(
    path: &Path,
    title: &str,
    rows: &[String],
    cols: &[String],
    values: &[Vec<Option<f64>>],
    (lo, hi): (f64, f64),
) -> Result<()> {
    ensure_font(path)?;
    let root = BitMapBackend::new(
        path,
        (160 + 150 * cols.len() as u32, 120 + 70 * rows.len() as u32),
    )
    .into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
    let root = root
        .titled(title, ("sans-serif", 20))
        .map_err(|e| plot_err(path, e))?;
    let (nr, nc) = (rows.len().max(1), cols.len().max(1));
    let (w, h) = root.dim_in_pixel();
    let (x0, y0) = (130i32, 30i32);
    let cw = ((w as i32 - x0 - 10) / nc as i32).max(1);
    let ch = ((h as i32 - y0 - 10) / nr as i32).max(1);
    let font = ("sans-serif", 15).into_font();
    for (c, label) in cols.iter().enumerate() {
        root.draw(&Text::new(
            label.clone(),
            (x0 + c as i32 * cw + 8, y0 - 22),
            font.clone(),
        ))
        .map_err(|e| plot_err(path, e))?;
    }
    for (r, label) in rows.iter().enumerate() {
        let y = y0 + r as i32 * ch;
        root.draw(&Text::new(label.clone(), (6, y + ch / 2 - 8), font.clone()))
            .map_err(|e| plot_err(path, e))?;
        for c in 0..nc {
            let x = x0 + c as i32 * cw;
            let v = values.get(r).and_then(|row| row.get(c)).copied().flatten();
            let colour = match v {
                Some(v) if hi > lo => diverging(((v - lo) / (hi - lo)).clamp(0.0, 1.0)),
                Some(_) => diverging(0.0),
                None => RGBColor(200, 200, 200),
            };
            root.draw(&Rectangle::new(
                [(x, y), (x + cw - 2, y + ch - 2)],
                colour.filled(),
            ))
            .map_err(|e| plot_err(path, e))?;
            let text = v.map_or("—".to_string(), |v| format!("{v:.3}"));
            root.draw(&Text::new(text, (x + 10, y + ch / 2 - 8), font.clone()))
                .map_err(|e| plot_err(path, e))?;
        }
    }
    root.present().map_err(|e| plot_err(path, e))?;
    Ok(())
}
