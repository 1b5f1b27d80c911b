//! PNG figures on `plotters` (bitmap backend), with no system font libraries needed: text is
//! drawn by plotters' `ab_glyph` renderer from DejaVu Sans embedded in the binary
//! (`assets/fonts/DejaVuSans.ttf`, Bitstream Vera license in `assets/fonts/LICENSE-DejaVu.txt`).
//!
//! - [`LinePlot`]: x–y curves, thin grey vertical lines (e.g. support positions), shaded x ranges
//!   ([`XBand`], e.g. a statistics window), horizontal lines ([`HLine`], e.g. mean ± 3σ), labelled
//!   dots ([`Dot`], e.g. maxima) and markers (e.g. "infeasible"), and a side column right of the
//!   plot with the legend and a box of figures ([`Legend::Side`], `text_box`), off the data;
//! - [`Linkage`]: polylines in metres drawn with equal aspect (pantograph frame positions);
//! - [`PanelGrid`]: several of those in a rows × cols grid.
//!
//! Axis labels are the caller's and should carry units ("position x (m)", "contact force (N)").
//! Every failure is a [`PlotError`]; drawing runs under `catch_unwind`, so even an internal
//! plotters panic comes back as an error.
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

/// An sRGB colour, (red, green, blue).
pub type Rgb = (u8, u8, u8);

/// The colours given to series in order (then repeated): a colour-blind-friendly set (Tableau 10).
pub const PALETTE: [Rgb; 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

const FONT: &str = "sans-serif";
const FONT_BYTES: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
const MAX_SIDE: u32 = 20_000;
const MIN_PANEL: (u32, u32) = (120, 100);

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    #[error("image size {0}×{1} px is not in 1..={MAX_SIDE} per side")]
    BadSize(u32, u32),
    #[error("panel of {0}×{1} px is too small (at least {mw}×{mh} px)", mw = MIN_PANEL.0, mh = MIN_PANEL.1)]
    PanelTooSmall(u32, u32),
    #[error("output path {0} must end in .png")]
    NotPng(String),
    #[error("non-finite coordinate in {0:?}")]
    NonFinite(String),
    #[error("grid {rows}×{cols} cannot hold {panels} panels")]
    BadGrid { rows: usize, cols: usize, panels: usize },
    #[error("the embedded font could not be loaded")]
    Font,
    #[error("drawing failed: {0}")]
    Draw(String),
}

fn draw_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Registers the embedded font with plotters once per process.
fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// One curve of a [`LinePlot`]; an empty label keeps it out of the legend.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Its colour; `None`: the next colour of [`PALETTE`] (by the series' index).
    pub colour: Option<Rgb>,
    /// Line width, px; 0: 2 px.
    pub width: u32,
}

/// A shaded x range from `from` to `to`, drawn under everything else; a non-empty label gives
/// it a legend entry.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct XBand {
    pub from: f64,
    pub to: f64,
    pub label: String,
    pub colour: Rgb,
}

/// A horizontal line across the plot area at `y`, its label written just right of the plot
/// area at the line's height (so it never covers data).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HLine {
    pub y: f64,
    pub label: String,
    pub colour: Rgb,
    pub dashed: bool,
}

/// A dot at (x, y) in `colour` with `text` just above it (e.g. a maximum and its value).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Dot {
    pub x: f64,
    pub y: f64,
    pub text: String,
    pub colour: Rgb,
}

/// Where a [`LinePlot`] puts its legend.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Legend {
    /// In the plot area's upper right corner (the default).
    #[default]
    UpperRight,
    UpperLeft,
    /// In a column right of the plot area, never over the data (with the `text_box` under it).
    Side,
}

/// An x–y line plot. Axis ranges cover all series points, markers, dots and horizontal lines
/// (y with 3 % padding) unless `x_range` / `y_range` fix them (curves are then cut at the
/// plot area's edge). `vlines` inside the x range are drawn as thin dark grey vertical lines under the
/// data (the grid is lighter), `bands` shaded under those. With [`Legend::Side`] or a non-empty `text_box`, a column
/// right of the plot holds the legend and the box.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinePlot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub vlines: Vec<f64>,
    /// Legend entry of the vertical lines (e.g. "supports"); empty: none.
    pub vlines_label: String,
    /// (x, y, text): a red cross at (x, y) with the text beside it
    pub markers: Vec<(f64, f64, String)>,
    pub bands: Vec<XBand>,
    pub hlines: Vec<HLine>,
    pub dots: Vec<Dot>,
    /// Rows (label, value) of a framed box in the side column (values right-aligned); a row
    /// with an empty value is a heading over the whole width.
    pub text_box: Vec<(String, String)>,
    pub legend: Legend,
    pub x_range: Option<Range<f64>>,
    pub y_range: Option<Range<f64>>,
}

/// One polyline of a [`Linkage`] (points in m), drawn with a dot at each point (the hinges).
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    pub label: String,
    pub colour: Rgb,
    pub points: Vec<(f64, f64)>,
}

/// Overlaid polylines (e.g. frame positions of a pantograph) drawn with **equal aspect**: one
/// metre is as many pixels along x as along y. The ranges cover all points with 5 % padding,
/// the shorter one widened to the plot area's aspect.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Linkage {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub polylines: Vec<Polyline>,
}

/// One panel of a [`PanelGrid`].
#[derive(Debug, Clone, PartialEq)]
pub enum Panel {
    Line(Box<LinePlot>),
    Linkage(Linkage),
}

impl From<LinePlot> for Panel {
    fn from(p: LinePlot) -> Self {
        Panel::Line(Box::new(p))
    }
}

impl From<Linkage> for Panel {
    fn from(p: Linkage) -> Self {
        Panel::Linkage(p)
    }
}

/// A multi-panel figure: `panels` fill a `rows × cols` grid row by row (fewer panels than cells
/// leave the last cells blank), under an optional overall `title`.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelGrid {
    pub title: String,
    pub rows: usize,
    pub cols: usize,
    pub panels: Vec<Panel>,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series { label: label.into(), points, ..Default::default() }
    }

    /// The same series in `colour` with lines `width` px wide.
    pub fn styled(mut self, colour: Rgb, width: u32) -> Self {
        self.colour = Some(colour);
        self.width = width;
        self
    }
}

/// At most about `max` points of a curve sampled in x order: each bucket of consecutive points
/// gives its lowest and its highest point (in x order), so peaks survive the thinning — unlike
/// taking every n-th point. Curves of `max` points or fewer come back unchanged.
pub fn decimate(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    if points.len() <= max.max(2) {
        return points.to_vec();
    }
    let bucket = points.len().div_ceil(max.max(2) / 2);
    let mut out = Vec::with_capacity(2 * points.len().div_ceil(bucket));
    for chunk in points.chunks(bucket) {
        let lo = chunk.iter().enumerate().min_by(|a, b| a.1 .1.total_cmp(&b.1 .1)).map_or(0, |m| m.0);
        let hi = chunk.iter().enumerate().max_by(|a, b| a.1 .1.total_cmp(&b.1 .1)).map_or(0, |m| m.0);
        let (a, b) = (lo.min(hi), lo.max(hi));
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out
}

impl LinePlot {
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        LinePlot { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), ..Default::default() }
    }

    /// Errors if any coordinate (points, markers, dots, lines, bands, fixed ranges) is not finite.
    pub fn validate(&self) -> Result<(), PlotError> {
        for s in &self.series {
            check_finite(&s.label, s.points.iter().copied())?;
        }
        check_finite("markers", self.markers.iter().map(|m| (m.0, m.1)))?;
        check_finite("dots", self.dots.iter().map(|d| (d.x, d.y)))?;
        check_finite("vlines", self.vlines.iter().map(|&x| (x, 0.0)))?;
        check_finite("hlines", self.hlines.iter().map(|h| (0.0, h.y)))?;
        check_finite("bands", self.bands.iter().map(|b| (b.from, b.to)))?;
        check_finite("ranges", self.x_range.iter().chain(&self.y_range).map(|r| (r.start, r.end)))
    }

    /// Writes the plot as a PNG of `size` = (width, height) pixels.
    pub fn save_png(&self, path: impl AsRef<Path>, size: (u32, u32)) -> Result<(), PlotError> {
        self.validate()?;
        render(path.as_ref(), size, |root| draw_line_plot(self, root))
    }
}

impl Linkage {
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Linkage { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), polylines: Vec::new() }
    }

    /// Errors if any coordinate is not finite.
    pub fn validate(&self) -> Result<(), PlotError> {
        for l in &self.polylines {
            check_finite(&l.label, l.points.iter().copied())?;
        }
        Ok(())
    }

    /// Writes the drawing as a PNG of `size` = (width, height) pixels.
    pub fn save_png(&self, path: impl AsRef<Path>, size: (u32, u32)) -> Result<(), PlotError> {
        self.validate()?;
        render(path.as_ref(), size, |root| draw_linkage(self, root))
    }
}

impl PanelGrid {
    /// Writes the grid as one PNG of `size` = (width, height) pixels. Errors if the grid has no
    /// cell, fewer cells than panels, or cells smaller than 120 × 100 px.
    pub fn save_png(&self, path: impl AsRef<Path>, size: (u32, u32)) -> Result<(), PlotError> {
        let (rows, cols) = (self.rows, self.cols);
        if rows == 0 || cols == 0 || rows.saturating_mul(cols) < self.panels.len() {
            return Err(PlotError::BadGrid { rows, cols, panels: self.panels.len() });
        }
        let title_px = if self.title.is_empty() { 0 } else { 40 };
        let cell = (
            size.0 / cols.min(u32::MAX as usize) as u32,
            size.1.saturating_sub(title_px) / rows.min(u32::MAX as usize) as u32,
        );
        if cell.0 < MIN_PANEL.0 || cell.1 < MIN_PANEL.1 {
            return Err(PlotError::PanelTooSmall(cell.0, cell.1));
        }
        for panel in &self.panels {
            match panel {
                Panel::Line(p) => p.validate()?,
                Panel::Linkage(p) => p.validate()?,
            }
        }
        render(path.as_ref(), size, |root| {
            let body = if self.title.is_empty() {
                root.clone()
            } else {
                root.titled(&self.title, (FONT, 26)).map_err(draw_err)?
            };
            let cells = body.split_evenly((rows, cols));
            for (panel, area) in self.panels.iter().zip(&cells) {
                match panel {
                    Panel::Line(p) => draw_line_plot(p, area)?,
                    Panel::Linkage(p) => draw_linkage(p, area)?,
                }
            }
            Ok(())
        })
    }
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Creates the bitmap, runs `draw` (panics caught), and writes the PNG.
fn render(path: &Path, size: (u32, u32), draw: impl FnOnce(&Area) -> Result<(), PlotError>) -> Result<(), PlotError> {
    if size.0 == 0 || size.1 == 0 || size.0 > MAX_SIDE || size.1 > MAX_SIDE {
        return Err(PlotError::BadSize(size.0, size.1));
    }
    if size.0 < MIN_PANEL.0 || size.1 < MIN_PANEL.1 {
        return Err(PlotError::PanelTooSmall(size.0, size.1));
    }
    if !path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
        return Err(PlotError::NotPng(path.display().to_string()));
    }
    ensure_font()?;
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let root = BitMapBackend::new(path, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        draw(&root)?;
        root.present().map_err(draw_err)
    }));
    result.unwrap_or_else(|_| Err(PlotError::Draw("plotters panicked".into())))
}

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

fn check_finite(what: &str, mut pts: impl Iterator<Item = (f64, f64)>) -> Result<(), PlotError> {
    if pts.all(|(x, y)| x.is_finite() && y.is_finite()) {
        Ok(())
    } else {
        Err(PlotError::NonFinite(what.to_string()))
    }
}

/// [min, max] of `v` padded by `pad` × width; a zero width is widened to ±max(1 % |v|, 1e-9)
/// and no values give 0..1.
fn padded_range(v: impl Iterator<Item = f64>, pad: f64) -> Range<f64> {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)));
    if lo > hi {
        return 0.0..1.0;
    }
    let w = hi - lo;
    if w <= 0.0 {
        let h = (0.01 * lo.abs()).max(1e-9);
        return lo - h..hi + h;
    }
    lo - pad * w..hi + pad * w
}

/// Widens the shorter of two ranges so that x and y have the same metres per pixel on a plot
/// area of `px` = (width, height) pixels. Each range keeps its centre.
pub fn equal_aspect(x: Range<f64>, y: Range<f64>, px: (u32, u32)) -> (Range<f64>, Range<f64>) {
    let (w, h) = (px.0.max(1) as f64, px.1.max(1) as f64);
    let scale = ((x.end - x.start) / w).max((y.end - y.start) / h); // m per px
    let widen = |r: Range<f64>, n: f64| {
        let c = 0.5 * (r.start + r.end);
        c - 0.5 * scale * n..c + 0.5 * scale * n
    };
    (widen(x, w), widen(y, h))
}

/// A tick label of `v` on an axis over `range`: as many decimals as a tenth of its width needs
/// (none for 0–550 m, one for 0–1.2 m), and no "-0".
fn tick(v: f64, range: &Range<f64>) -> String {
    let step = ((range.end - range.start) / 10.0).abs();
    let decimals = if step > 0.0 { (-step.log10()).ceil().clamp(0.0, 9.0) as usize } else { 3 };
    let text = format!("{v:.decimals$}");
    if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') { text.trim_start_matches('-').to_string() } else { text }
}

/// Width of the side column (legend, text box) of a plot `w` px wide.
fn side_width(w: u32) -> u32 {
    (w / 5).clamp(150, 250)
}

/// The runs of consecutive points inside `xr` × `yr` (a curve cut at the plot area's edge).
fn runs_inside(points: &[(f64, f64)], xr: &Range<f64>, yr: &Range<f64>) -> Vec<Vec<(f64, f64)>> {
    let inside = |q: &(f64, f64)| q.0 >= xr.start && q.0 <= xr.end && q.1 >= yr.start && q.1 <= yr.end;
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current = Vec::new();
    for q in points {
        if inside(q) {
            current.push(*q);
        } else if !current.is_empty() {
            runs.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

/// Text of `size` px in `colour`, anchored at `h`, `v`.
fn text_style(size: u32, colour: RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle { font: (FONT, size).into_font(), color: colour.to_backend_color(), pos: Pos::new(h, v) }
}

/// A legend entry's sample: a line (colour, width, dashed) or a filled box.
enum Sample {
    Line(RGBColor, u32, bool),
    Fill(RGBColor),
}

fn draw_line_plot(p: &LinePlot, area: &Area) -> Result<(), PlotError> {
    let all = || {
        p.series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .chain(p.markers.iter().map(|m| (m.0, m.1)))
            .chain(p.dots.iter().map(|d| (d.x, d.y)))
    };
    let xr = p.x_range.clone().unwrap_or_else(|| padded_range(all().map(|q| q.0), 0.0));
    let yr = p.y_range.clone().unwrap_or_else(|| padded_range(all().map(|q| q.1).chain(p.hlines.iter().map(|h| h.y)), 0.03));
    let side = p.legend == Legend::Side || !p.text_box.is_empty();
    let (main, side_area, caption) = if side {
        let body = if p.title.is_empty() { area.clone() } else { area.titled(&p.title, (FONT, 20)).map_err(draw_err)? };
        let w = body.dim_in_pixel().0;
        let (main, rest) = body.split_horizontally(w.saturating_sub(side_width(w)));
        (main, Some(rest), "")
    } else {
        (area.clone(), None, p.title.as_str())
    };
    let label_px = p.hlines.iter().filter(|h| !h.label.is_empty()).map(|h| 8 * h.label.chars().count() as u32 + 14).max().unwrap_or(10);
    let mut chart = ChartBuilder::on(&main)
        .caption(caption, (FONT, 20))
        .margin(10)
        .margin_right(label_px.max(10))
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.clone(), yr.clone())
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .x_label_formatter(&|v| tick(*v, &xr))
        .y_label_formatter(&|v| tick(*v, &yr))
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .bold_line_style(RGBColor(222, 222, 222))
        .light_line_style(RGBColor(242, 242, 242))
        .max_light_lines(1)
        .draw()
        .map_err(draw_err)?;
    for b in &p.bands {
        let (a, z) = (b.from.min(b.to).max(xr.start), b.from.max(b.to).min(xr.end));
        if a < z {
            chart.draw_series([Rectangle::new([(a, yr.start), (z, yr.end)], rgb(b.colour).filled())]).map_err(draw_err)?;
        }
    }
    let grey = RGBColor(110, 110, 110);
    for &x in p.vlines.iter().filter(|x| xr.contains(x)) {
        chart.draw_series(LineSeries::new([(x, yr.start), (x, yr.end)], grey.stroke_width(1))).map_err(draw_err)?;
    }
    for h in p.hlines.iter().filter(|h| yr.contains(&h.y)) {
        let style = rgb(h.colour).stroke_width(1);
        let ends = [(xr.start, h.y), (xr.end, h.y)];
        if h.dashed {
            chart.draw_series(DashedLineSeries::new(ends, 8, 5, style)).map_err(draw_err)?;
        } else {
            chart.draw_series(LineSeries::new(ends, style)).map_err(draw_err)?;
        }
    }
    let fixed = p.x_range.is_some() || p.y_range.is_some();
    let mut legend = false;
    let mut entries: Vec<(Sample, String)> = Vec::new();
    for (i, s) in p.series.iter().enumerate() {
        let c = rgb(s.colour.unwrap_or(PALETTE[i % PALETTE.len()]));
        let w = if s.width == 0 { 2 } else { s.width };
        let runs = if fixed { runs_inside(&s.points, &xr, &yr) } else { vec![s.points.clone()] };
        for run in runs {
            draw_curve(&chart, &main, &run, c, w)?;
        }
        if !s.label.is_empty() && !side {
            // an empty series carries the legend entry
            legend = true;
            let drawn = chart.draw_series(LineSeries::new(std::iter::empty::<(f64, f64)>(), c.stroke_width(w))).map_err(draw_err)?;
            drawn.label(&s.label).legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(w)));
        }
        if !s.label.is_empty() {
            entries.push((Sample::Line(c, w, false), s.label.clone()));
        }
    }
    if !p.vlines_label.is_empty() && !side && !p.vlines.is_empty() {
        legend = true;
        let drawn = chart.draw_series(LineSeries::new(std::iter::empty::<(f64, f64)>(), grey.stroke_width(1))).map_err(draw_err)?;
        drawn.label(&p.vlines_label).legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], grey.stroke_width(1)));
    }
    let inside = |x: f64, y: f64| x >= xr.start && x <= xr.end && y >= yr.start && y <= yr.end;
    let red = RGBColor(200, 0, 0);
    chart
        .draw_series(p.markers.iter().filter(|m| inside(m.0, m.1)).map(|(x, y, text)| {
            EmptyElement::at((*x, *y))
                + Cross::new((0, 0), 5, red.stroke_width(2))
                + Text::new(text.clone(), (7, -7), (FONT, 13).into_font().color(&red))
        }))
        .map_err(draw_err)?;
    chart
        .draw_series(p.dots.iter().filter(|d| inside(d.x, d.y)).map(|d| {
            let c = rgb(d.colour);
            let style = text_style(13, c, HPos::Center, VPos::Bottom);
            EmptyElement::at((d.x, d.y)) + Circle::new((0, 0), 4, c.filled()) + Text::new(d.text.clone(), (0, -6), style)
        }))
        .map_err(draw_err)?;
    // the horizontal lines' labels right of the plot area, at their heights
    let base = main.get_base_pixel();
    for h in p.hlines.iter().filter(|h| !h.label.is_empty() && yr.contains(&h.y)) {
        let (px, py) = chart.backend_coord(&(xr.end, h.y));
        let style = text_style(13, rgb(h.colour), HPos::Left, VPos::Center);
        main.draw(&Text::new(h.label.clone(), (px - base.0 + 5, py - base.1), style)).map_err(draw_err)?;
    }
    if let Some(side_area) = side_area {
        for b in p.bands.iter().filter(|b| !b.label.is_empty()) {
            entries.push((Sample::Fill(rgb(b.colour)), b.label.clone()));
        }
        if !p.vlines_label.is_empty() {
            entries.push((Sample::Line(grey, 1, false), p.vlines_label.clone()));
        }
        for h in p.hlines.iter().filter(|h| !h.label.is_empty()) {
            entries.push((Sample::Line(rgb(h.colour), 1, h.dashed), h.label.clone()));
        }
        let top = chart.plotting_area().get_base_pixel().1 - side_area.get_base_pixel().1;
        draw_side(&side_area, top, &entries, &p.text_box)?;
    } else if legend {
        draw_legend(&mut chart, if p.legend == Legend::UpperLeft { SeriesLabelPosition::UpperLeft } else { SeriesLabelPosition::UpperRight })?;
    }
    Ok(())
}

/// A curve `w` px wide as w × w one-pixel polylines side by side: plotters fills a wider path
/// as one polygon, which leaves holes where a dense curve zigzags (a force record of thousands
/// of points).
fn draw_curve(chart: &Chart, area: &Area, points: &[(f64, f64)], c: RGBColor, w: u32) -> Result<(), PlotError> {
    let base = area.get_base_pixel();
    let px: Vec<(i32, i32)> = points.iter().map(|q| chart.backend_coord(q)).map(|(x, y)| (x - base.0, y - base.1)).collect();
    let w = w.clamp(1, 4) as i32;
    for dx in 0..w {
        for dy in 0..w {
            let shifted: Vec<(i32, i32)> = px.iter().map(|&(x, y)| (x + dx - w / 2, y + dy - w / 2)).collect();
            area.draw(&PathElement::new(shifted, c.stroke_width(1))).map_err(draw_err)?;
        }
    }
    Ok(())
}

/// The side column: legend entries from `top` px down, then the framed text box.
fn draw_side(area: &Area, top: i32, entries: &[(Sample, String)], rows: &[(String, String)]) -> Result<(), PlotError> {
    let w = area.dim_in_pixel().0 as i32;
    let font = |c: &RGBColor, h: HPos| text_style(14, *c, h, VPos::Center);
    let mut y = top.max(0) + 8;
    for (sample, label) in entries {
        match sample {
            Sample::Line(c, width, dashed) => {
                let style = c.stroke_width(*width);
                if *dashed {
                    area.draw(&plotters::element::DashedPathElement::new([(8, y), (38, y)], 6, 4, style)).map_err(draw_err)?;
                } else {
                    area.draw(&PathElement::new([(8, y), (38, y)], style)).map_err(draw_err)?;
                }
            }
            Sample::Fill(c) => area.draw(&Rectangle::new([(8, y - 7), (38, y + 7)], c.filled())).map_err(draw_err)?,
        }
        area.draw(&Text::new(label.clone(), (46, y), font(&BLACK, HPos::Left))).map_err(draw_err)?;
        y += 22;
    }
    if rows.is_empty() {
        return Ok(());
    }
    let (x0, x1) = (4, w - 8);
    let y0 = y + if entries.is_empty() { 0 } else { 10 };
    let y1 = y0 + 20 * rows.len() as i32 + 10;
    area.draw(&Rectangle::new([(x0, y0), (x1, y1)], WHITE.filled())).map_err(draw_err)?;
    area.draw(&Rectangle::new([(x0, y0), (x1, y1)], RGBColor(120, 120, 120).stroke_width(1))).map_err(draw_err)?;
    for (k, (label, value)) in rows.iter().enumerate() {
        let yk = y0 + 15 + 20 * k as i32;
        area.draw(&Text::new(label.clone(), (x0 + 8, yk), font(&BLACK, HPos::Left))).map_err(draw_err)?;
        if !value.is_empty() {
            area.draw(&Text::new(value.clone(), (x1 - 8, yk), font(&BLACK, HPos::Right))).map_err(draw_err)?;
        }
    }
    Ok(())
}

fn draw_linkage(p: &Linkage, area: &Area) -> Result<(), PlotError> {
    let all = || p.polylines.iter().flat_map(|l| l.points.iter().copied());
    let xr = padded_range(all().map(|q| q.0), 0.05);
    let yr = padded_range(all().map(|q| q.1), 0.05);
    let build = |x: Range<f64>, y: Range<f64>| {
        ChartBuilder::on(area)
            .caption(&p.title, (FONT, 20))
            .margin(10)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x, y)
            .map_err(draw_err)
    };
    // a first build (draws nothing) measures the plot area; the second uses equal-aspect ranges
    let px = build(xr.clone(), yr.clone())?.plotting_area().dim_in_pixel();
    let (xr, yr) = equal_aspect(xr, yr, px);
    let mut chart = build(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(draw_err)?;
    let mut legend = false;
    for l in &p.polylines {
        let c = rgb(l.colour);
        let drawn = chart.draw_series(LineSeries::new(l.points.iter().copied(), c.stroke_width(2))).map_err(draw_err)?;
        if !l.label.is_empty() {
            legend = true;
            drawn.label(&l.label).legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        chart.draw_series(l.points.iter().map(|&q| Circle::new(q, 3, c.filled()))).map_err(draw_err)?;
    }
    if legend {
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    }
    Ok(())
}

type Chart<'a, 'b> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// The legend box of every figure, at `position`.
fn draw_legend<'a>(chart: &mut Chart<'a, 'a>, position: SeriesLabelPosition) -> Result<(), PlotError> {
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(draw_err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn tmp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("contactline-plot-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Checks the PNG signature and the IHDR width/height; returns the file size in bytes.
    fn assert_png(path: &Path, size: (u32, u32)) -> usize {
        let b = std::fs::read(path).unwrap();
        assert!(b.len() > 33, "file too short");
        assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
        assert_eq!(&b[12..16], b"IHDR");
        let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
        assert_eq!((w, h), size);
        b.len()
    }

    fn force_plot() -> LinePlot {
        let mut p = LinePlot::new("Contact force, 300 km/h", "position x (m)", "contact force (N)");
        let pts: Vec<(f64, f64)> = (0..500).map(|i| {
            let x = i as f64 * 0.5;
            (x, 115.0 + 30.0 * (x / 55.0 * std::f64::consts::TAU).sin())
        }).collect();
        p.series.push(Series::new("filtered 20 Hz", pts.clone()));
        p.series.push(Series::new("raw", pts.iter().map(|&(x, y)| (x, y + 5.0 * (x * 3.0).sin())).collect()));
        p.vlines = (0..5).map(|k| k as f64 * 55.0).collect();
        p.markers.push((100.0, 60.0, "infeasible".into()));
        p
    }

    fn frames() -> Linkage {
        let mut l = Linkage::new("Frame at three heights", "x (m)", "z (m)");
        for (k, h) in [1.2, 1.6, 2.0].iter().enumerate() {
            let elbow = (1.8, 0.3 + 0.4 * h);
            l.polylines.push(Polyline {
                label: format!("H = {h} m (σ-free label, ± ok)"),
                colour: PALETTE[k],
                points: vec![(0.0, 0.0), elbow, (0.6, *h), (0.0, 0.0)],
            });
        }
        l
    }

    #[test]
    fn line_plot_writes_png_of_requested_size() {
        let d = tmp_dir("line");
        let path = d.join("force.png");
        force_plot().save_png(&path, (640, 400)).unwrap();
        let bytes = assert_png(&path, (640, 400));
        // text and curves make it far bigger than a blank white image (≈ 2 kB)
        assert!(bytes > 10_000, "{bytes} bytes");
        if std::env::var_os("CONTACTLINE_KEEP_PLOTS").is_none() { std::fs::remove_dir_all(&d).unwrap(); }
    }

    #[test]
    fn linkage_writes_png_with_equal_aspect() {
        let d = tmp_dir("linkage");
        let path = d.join("frame.png");
        frames().save_png(&path, (500, 500)).unwrap();
        assert_png(&path, (500, 500));
        let (x, y) = equal_aspect(0.0..2.0, 0.0..1.0, (400, 400));
        assert_eq!((x, y), (0.0..2.0, -0.5..1.5));
        let (x, y) = equal_aspect(0.0..1.0, 0.0..1.0, (200, 100));
        assert_eq!((x.end - x.start, y), (2.0, 0.0..1.0));
        if std::env::var_os("CONTACTLINE_KEEP_PLOTS").is_none() { std::fs::remove_dir_all(&d).unwrap(); }
    }

    #[test]
    fn panel_grid_writes_png_and_checks_layout() {
        let d = tmp_dir("grid");
        let path = d.join("grid.png");
        let grid = PanelGrid {
            title: "Parameter study".into(),
            rows: 2,
            cols: 2,
            panels: vec![force_plot().into(), frames().into(), LinePlot::new("empty", "x (m)", "y (N)").into()],
        };
        grid.save_png(&path, (900, 700)).unwrap();
        assert_png(&path, (900, 700));
        let bad = PanelGrid { rows: 1, cols: 2, ..grid.clone() };
        assert!(matches!(bad.save_png(&path, (900, 700)), Err(PlotError::BadGrid { .. })));
        let tiny = PanelGrid { rows: 5, cols: 5, ..grid.clone() };
        assert!(matches!(tiny.save_png(&path, (300, 300)), Err(PlotError::PanelTooSmall(..))));
        if std::env::var_os("CONTACTLINE_KEEP_PLOTS").is_none() { std::fs::remove_dir_all(&d).unwrap(); }
    }

    #[test]
    fn side_column_bands_lines_dots_and_a_text_box() {
        let d = tmp_dir("side");
        let mut p = force_plot();
        p.legend = Legend::Side;
        p.vlines_label = "supports".into();
        p.bands.push(XBand { from: 55.0, to: 165.0, label: "statistics window".into(), colour: (250, 236, 204) });
        p.hlines.push(HLine { y: 115.0, label: "Fm".into(), colour: (0, 0, 0), dashed: false });
        p.hlines.push(HLine { y: 205.0, label: "Fm + 3σ".into(), colour: (192, 57, 43), dashed: true });
        p.dots.push(Dot { x: 13.75, y: 145.0, text: "145".into(), colour: PALETTE[0] });
        p.text_box = vec![("statistics, 55–165 m".into(), String::new()), ("mean".into(), "115.0 N".into()), ("σ".into(), "21.2 N".into())];
        p.series[0] = p.series[0].clone().styled((31, 78, 156), 3);
        p.save_png(d.join("side.png"), (1000, 450)).unwrap();
        assert!(assert_png(&d.join("side.png"), (1000, 450)) > 10_000);
        // fixed ranges cut the curves (a spike beyond y_range is not drawn over the axes)
        p.y_range = Some(80.0..150.0);
        p.x_range = Some(20.0..200.0);
        p.series[1].points.push((250.0, 1e4));
        p.save_png(d.join("cut.png"), (1000, 450)).unwrap();
        // a grid of such panels
        PanelGrid { title: "two".into(), rows: 2, cols: 1, panels: vec![p.clone().into(), p.clone().into()] }.save_png(d.join("grid.png"), (1000, 800)).unwrap();
        p.hlines[0].y = f64::NAN;
        assert!(matches!(p.save_png(d.join("nan.png"), (1000, 450)), Err(PlotError::NonFinite(_))));
        if std::env::var_os("CONTACTLINE_KEEP_PLOTS").is_none() { std::fs::remove_dir_all(&d).unwrap(); }
    }

    #[test]
    fn decimate_keeps_the_peaks_and_ticks_have_the_decimals_they_need() {
        let pts: Vec<(f64, f64)> = (0..10_000).map(|i| (i as f64, if i == 5_003 { 99.0 } else if i == 7_001 { -99.0 } else { (i as f64 * 0.37).sin() })).collect();
        let d = decimate(&pts, 1000);
        assert!(d.len() <= 1000 && d.len() > 500, "{}", d.len());
        assert!(d.contains(&(5_003.0, 99.0)) && d.contains(&(7_001.0, -99.0)));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0), "x order kept");
        assert_eq!(decimate(&pts[..10], 1000), pts[..10].to_vec());
        assert_eq!(tick(50.0, &(0.0..550.0)), "50");
        assert_eq!(tick(0.4, &(0.0..1.2)), "0.4");
        assert_eq!(tick(-0.0001, &(-20.0..70.0)), "0");
        assert_eq!(tick(0.25, &(0.0..0.5)), "0.25");
    }

    #[test]
    fn errors_instead_of_panics() {
        let d = tmp_dir("errors");
        let p = force_plot();
        assert!(matches!(p.save_png(d.join("a.png"), (0, 100)), Err(PlotError::BadSize(0, 100))));
        assert!(matches!(p.save_png(d.join("a.jpg"), (300, 200)), Err(PlotError::NotPng(_))));
        assert!(matches!(p.save_png(d.join("no/such/dir/a.png"), (300, 200)), Err(PlotError::Draw(_))));
        let mut nan = p.clone();
        nan.series[0].points.push((f64::NAN, 1.0));
        assert!(matches!(nan.save_png(d.join("nan.png"), (300, 200)), Err(PlotError::NonFinite(_))));
        assert!(!d.join("nan.png").exists(), "nothing is written for invalid data");
        // degenerate data (one point, constant) still draws
        let one = LinePlot { series: vec![Series::new("one", vec![(3.0, 3.0)])], ..LinePlot::default() };
        one.save_png(d.join("one.png"), (300, 200)).unwrap();
        assert_png(&d.join("one.png"), (300, 200));
        if std::env::var_os("CONTACTLINE_KEEP_PLOTS").is_none() { std::fs::remove_dir_all(&d).unwrap(); }
    }
}
