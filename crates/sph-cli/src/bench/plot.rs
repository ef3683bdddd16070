//! The error-against-wall-time plot of `sph bench accuracy`: log–log, one curve per
//! configuration family, as SVG and PNG (`plotters`).
//!
//! plotters is built without a font engine (no system fonts needed): the SVG backend writes
//! `<text>` elements, and the PNG goes through `Font8x8`, which draws text with the 8x8
//! bitmap font that `render` uses.

use font8x8::{BASIC_FONTS, UnicodeFonts};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

/// Plot size (pixels).
pub const SIZE: (u32, u32) = (1200, 800);

/// Curve colours, far apart from each other (cycled past 12 curves).
const COLOURS: [RGBColor; 12] = [
    RGBColor(230, 25, 75),
    RGBColor(60, 180, 75),
    RGBColor(0, 130, 200),
    RGBColor(245, 130, 48),
    RGBColor(145, 30, 180),
    RGBColor(70, 200, 220),
    RGBColor(240, 50, 230),
    RGBColor(128, 128, 0),
    RGBColor(0, 0, 0),
    RGBColor(170, 110, 40),
    RGBColor(0, 128, 128),
    RGBColor(128, 128, 128),
];

/// One point of the plot.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// The curve it belongs to.
    pub family: String,
    /// Wall time (s).
    pub wall_s: f64,
    /// Relative error.
    pub error: f64,
}

/// The curves: (family, points sorted by wall time), points with a non-positive error left
/// out (the reference runs, error 0, have no place on a log axis).
fn curves(points: &[Point]) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut out: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for r in points.iter().filter(|r| r.error > 0.0 && r.wall_s > 0.0) {
        let family = r.family.clone();
        let point = (r.wall_s, r.error);
        match out.iter_mut().find(|(f, _)| *f == family) {
            Some((_, pts)) => pts.push(point),
            None => out.push((family, vec![point])),
        }
    }
    for (_, pts) in &mut out {
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    out
}

/// Draws the plot on any backend.
fn draw<B: DrawingBackend>(backend: B, points: &[Point], title: &str) -> Result<(), String> {
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let curves = curves(points);
    let all = curves.iter().flat_map(|(_, p)| p.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in all {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if curves.is_empty() {
        (x0, x1, y0, y1) = (0.1, 1.0, 0.01, 1.0);
    }
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(
            (x0 / 1.5..x1 * 1.5).log_scale(),
            // Headroom above the data for the legend (a third of the height).
            (y0 / 1.5..y1 * 10.0).log_scale(),
        )
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("wall time (s)")
        .y_desc("relative error")
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, (family, pts)) in curves.iter().enumerate() {
        let color = COLOURS[k % COLOURS.len()];
        let line = Color::stroke_width(&color, 3);
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), line))
            .map_err(|e| e.to_string())?
            .label(family.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], line));
        chart
            .draw_series(pts.iter().map(|p| Circle::new(*p, 4, color.filled())))
            .map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 18))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

/// The plot as an SVG document.
pub fn svg(points: &[Point], title: &str) -> Result<String, String> {
    let mut out = String::new();
    draw(SVGBackend::with_string(&mut out, SIZE), points, title)?;
    Ok(out)
}

/// The plot as a PNG file's bytes.
pub fn png(points: &[Point], title: &str) -> Result<Vec<u8>, String> {
    let (w, h) = SIZE;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    draw(
        Font8x8(BitMapBackend::with_buffer(&mut rgb, SIZE)),
        points,
        title,
    )?;
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header()
        .and_then(|mut wr| wr.write_image_data(&rgb))
        .map_err(|e| e.to_string())?;
    Ok(out)
}

/// A bitmap backend that draws text with the 8x8 bitmap font (scaled to the style's size),
/// everything else as [`BitMapBackend`] does.
struct Font8x8<'a>(BitMapBackend<'a>);

/// Pixels per font pixel for a font of `size` points: the widest whole scale whose glyphs
/// (8 pixels a character) fit the width plotters lays the text out for (its estimate without
/// a font engine: `0.7 size / 1.24^2` a character).
fn scale(size: f64) -> i32 {
    ((0.7 * size / 1.24 / 1.24 / 8.0).floor() as i32).max(1)
}

impl DrawingBackend for Font8x8<'_> {
    type ErrorType = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let s = scale(style.size()) as u32;
        Ok((8 * s * text.chars().count() as u32, 8 * s))
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let s = scale(style.size());
        let (w, h) = (8 * s * text.chars().count() as i32, 8 * s);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -w,
            HPos::Center => -w / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -h / 2,
            VPos::Bottom => -h,
        };
        let trans = style.transform();
        let color = style.color();
        let (width, height) = self.get_size();
        for (k, ch) in text.chars().enumerate() {
            let glyph = BASIC_FONTS.get(ch).unwrap_or([0; 8]);
            for (row, bits) in glyph.iter().enumerate() {
                for col in (0..8).filter(|c| bits & (1 << c) != 0) {
                    for (a, b) in (0..s).flat_map(|a| (0..s).map(move |b| (a, b))) {
                        let x = (8 * k as i32 + col) * s + a + dx;
                        let y = row as i32 * s + b + dy;
                        let (x, y) = trans.transform(x, y);
                        let (x, y) = (pos.0 + x, pos.1 + y);
                        if x >= 0 && y >= 0 && x < width as i32 && y < height as i32 {
                            self.0.draw_pixel((x, y), color)?;
                        }
                    }
                }
            }
        }
        Ok(())
    }
}
