/*!
A quick PNG of one recorded frame, for users without Foxglove: particles splatted as shaded
spheres seen from above the front, orthographic, coloured by a field (a viridis-like map)
with a legend, and the edges of the scene's solids drawn as thin lines.

The particle radius is half the particle spacing of its layer (from the scene stored in the
recording and the `layer` field); text uses the 8x8 bitmap font of the `font8x8` crate.
*/

use crate::export::PointFrame;
use crate::mesh::ParticleSizes;
use crate::scene::Scene;
use font8x8::{BASIC_FONTS, UnicodeFonts};
use sph_core::{Solid, Vec3};
use std::io::Write;

/// What to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Image width (px).
    pub width: u32,
    /// Image height (px).
    pub height: u32,
    /// Field to colour by (`None`: `speed` when recorded, else uniform).
    pub color_by: Option<String>,
    /// Camera azimuth about +z (degrees; 0 looks along +y, i.e. from the -y side).
    pub azimuth: f64,
    /// Camera elevation above the horizon (degrees).
    pub elevation: f64,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 960,
            height: 540,
            color_by: None,
            azimuth: 25.0,
            elevation: 25.0,
        }
    }
}

/// An RGB image.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width (px).
    pub width: u32,
    /// Height (px).
    pub height: u32,
    /// Row-major RGB bytes, top row first.
    pub rgb: Vec<u8>,
}

const BACKGROUND: [u8; 3] = [250, 250, 250];
const INK: [u8; 3] = [30, 30, 30];
const WALL: [u8; 3] = [150, 150, 150];
const LEGEND_WIDTH: u32 = 150;

impl Image {
    fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            rgb: BACKGROUND
                .iter()
                .copied()
                .cycle()
                .take(3 * (width * height) as usize)
                .collect(),
        }
    }

    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as u32) < self.width && (y as u32) < self.height {
            let k = 3 * (y as usize * self.width as usize + x as usize);
            self.rgb[k..k + 3].copy_from_slice(&c);
        }
    }

    /// Writes `text` with its top-left corner at `(x, y)`, each font pixel `scale` px.
    fn text(&mut self, x: i64, y: i64, text: &str, scale: i64) {
        for (k, ch) in text.chars().enumerate() {
            let glyph = BASIC_FONTS.get(ch).unwrap_or([0; 8]);
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits & (1 << col) != 0 {
                        for (dx, dy) in (0..scale).flat_map(|a| (0..scale).map(move |b| (a, b))) {
                            let px = x + (8 * k as i64 + col) * scale + dx;
                            self.put(px, y + row as i64 * scale + dy, INK);
                        }
                    }
                }
            }
        }
    }

    /// Encodes the image as PNG.
    pub fn write_png(&self, w: impl Write) -> Result<(), png::EncodingError> {
        let mut enc = png::Encoder::new(w, self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::High);
        let mut writer = enc.write_header()?;
        writer.write_image_data(&self.rgb)?;
        writer.finish()
    }
}

/// A viridis-like colour map, `t` in [0, 1].
pub fn colormap(t: f32) -> [f32; 3] {
    const STOPS: [[f32; 3]; 6] = [
        [0.267, 0.005, 0.329],
        [0.254, 0.265, 0.530],
        [0.164, 0.471, 0.558],
        [0.135, 0.659, 0.518],
        [0.478, 0.821, 0.317],
        [0.993, 0.906, 0.144],
    ];
    let x = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f32;
    std::array::from_fn(|c| STOPS[k][c] * (1.0 - f) + STOPS[k + 1][c] * f)
}

/// Shortest readable label of a legend value.
fn label(v: f32) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e4).contains(&a) {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
}

/// Unit of a recorded field, for the legend.
fn unit(field: &str) -> &'static str {
    match field {
        "speed" | "vx" | "vy" | "vz" => "m/s",
        "density" => "kg/m^3",
        "pressure" => "Pa",
        "mass" => "kg",
        "wavelet_energy" => "J/m",
        "surface_distance" => "m",
        "curvature" | "colour_grad_x" | "colour_grad_y" | "colour_grad_z" => "1/m",
        "colour_laplacian" => "1/m^2",
        _ => "",
    }
}

/// Orthographic camera: world → (pixel x, pixel y, depth).
struct Camera {
    right: Vec3,
    up: Vec3,
    forward: Vec3,
    center: Vec3,
    scale: f64,
    origin: (f64, f64),
}

impl Camera {
    fn new(s: &RenderSettings, lo: Vec3, hi: Vec3, view_w: f64, view_h: f64) -> Self {
        let (az, el) = (s.azimuth.to_radians(), s.elevation.to_radians());
        // Looking along `forward`: from -y, turned by the azimuth, tilted down by the elevation.
        let forward = Vec3::new(az.sin() * el.cos(), az.cos() * el.cos(), -el.sin());
        let right = forward.cross(Vec3::Z).normalize();
        let up = right.cross(forward);
        let center = 0.5 * (lo + hi);
        let corners = (0..8).map(|m| {
            Vec3::new(
                if m & 1 == 0 { lo.x } else { hi.x },
                if m & 2 == 0 { lo.y } else { hi.y },
                if m & 4 == 0 { lo.z } else { hi.z },
            ) - center
        });
        let (mut w, mut h) = (1e-9_f64, 1e-9_f64);
        for c in corners {
            w = w.max(c.dot(right).abs());
            h = h.max(c.dot(up).abs());
        }
        let scale = 0.92 * (view_w / (2.0 * w)).min(view_h / (2.0 * h));
        Self {
            right,
            up,
            forward,
            center,
            scale,
            origin: (0.5 * view_w, 0.5 * view_h),
        }
    }

    fn project(&self, x: Vec3) -> (f64, f64, f64) {
        let d = x - self.center;
        (
            self.origin.0 + self.scale * d.dot(self.right),
            self.origin.1 - self.scale * d.dot(self.up),
            d.dot(self.forward),
        )
    }
}

/// The 12 edges of the box `lo..hi` (the top face's 4 left out when `open_top`).
fn box_edges(lo: Vec3, hi: Vec3, open_top: bool) -> Vec<(Vec3, Vec3)> {
    let corner = |m: usize| {
        Vec3::new(
            if m & 1 == 0 { lo.x } else { hi.x },
            if m & 2 == 0 { lo.y } else { hi.y },
            if m & 4 == 0 { lo.z } else { hi.z },
        )
    };
    let mut edges = Vec::new();
    for a in 0..8usize {
        for bit in [1, 2, 4] {
            let b = a | bit;
            let top = a & 4 != 0 && bit != 4;
            if b != a && !(open_top && top) {
                edges.push((corner(a), corner(b)));
            }
        }
    }
    edges
}

/// Renders one frame. `scene` (from the recording) gives the particle sizes and the solids;
/// the error names the unknown `--color-by` field and lists the recorded ones.
pub fn render(
    frame: &PointFrame<'_>,
    scene: &Scene,
    settings: &RenderSettings,
) -> Result<Image, String> {
    if !(16..=8192).contains(&settings.width) || !(16..=8192).contains(&settings.height) {
        return Err(format!(
            "image size {}x{}: each side must be in [16, 8192] px",
            settings.width, settings.height
        ));
    }
    let field = |name: &str| frame.fields.iter().find(|(n, _)| *n == name).map(|c| c.1);
    let color = match settings.color_by.as_deref() {
        Some(name) => Some((
            name,
            field(name).ok_or_else(|| {
                let have: Vec<&str> = frame.fields.iter().map(|(n, _)| *n).collect();
                format!(
                    "--color-by {name}: the recording has no such field; recorded: {}",
                    have.join(", ")
                )
            })?,
        )),
        None => field("speed").map(|c| ("speed", c)),
    };
    let sizes = ParticleSizes::of(scene);
    let layer = field("layer");
    let radius = |i: usize| {
        let small = layer.is_some_and(|l| l[i] > 0.5);
        0.5 * f64::from(sizes.large_spacing)
            / if small {
                f64::from(sizes.n).cbrt()
            } else {
                1.0
            }
    };
    let pos = |i: usize| {
        let p = frame.position(i);
        Vec3::new(p[0].into(), p[1].into(), p[2].into())
    };

    // Frame the fluid and the solids.
    let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
    let mut edges = Vec::new();
    for s in scene.solids() {
        let (a, b, open) = match s.solid {
            Solid::Tank { min, max, open_top } => (min, max, open_top),
            Solid::Block { min, max } => (min, max, false),
        };
        edges.extend(box_edges(a, b, open));
        (lo, hi) = (lo.min(a), hi.max(b));
    }
    for i in 0..frame.len() {
        (lo, hi) = (lo.min(pos(i)), hi.max(pos(i)));
    }
    if !lo.is_finite() {
        (lo, hi) = (Vec3::splat(-1.0), Vec3::splat(1.0));
    }
    let (w, h) = (settings.width, settings.height);
    let legend = if color.is_some() && w > 2 * LEGEND_WIDTH {
        LEGEND_WIDTH
    } else {
        0
    };
    let cam = Camera::new(settings, lo, hi, f64::from(w - legend), f64::from(h));
    let mut img = Image::new(w, h);
    let mut depth = vec![f64::INFINITY; (w * h) as usize];
    let mut plot = |img: &mut Image, x: i64, y: i64, z: f64, c: [u8; 3]| {
        if x >= 0 && y >= 0 && (x as u32) < w - legend && (y as u32) < h {
            let k = y as usize * w as usize + x as usize;
            if z < depth[k] {
                depth[k] = z;
                img.put(x, y, c);
            }
        }
    };

    // Solid edges, depth-tested against the particles.
    for (a, b) in edges {
        let (pa, pb) = (cam.project(a), cam.project(b));
        let steps = (pb.0 - pa.0).abs().max((pb.1 - pa.1).abs()).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let (x, y, z) = (
                pa.0 + t * (pb.0 - pa.0),
                pa.1 + t * (pb.1 - pa.1),
                pa.2 + t * (pb.2 - pa.2),
            );
            plot(&mut img, x.round() as i64, y.round() as i64, z, WALL);
        }
    }

    // Particles as shaded spheres.
    let (vmin, vmax) = color.map_or((0.0, 1.0), |(_, c)| {
        c.iter()
            .filter(|v| v.is_finite())
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            })
    });
    // A constant field gets a unit-wide scale starting at its value.
    let vmax = if vmax > vmin { vmax } else { vmin + 1.0 };
    let span = vmax - vmin;
    let light = Vec3::new(-0.4, -0.5, 0.75).normalize();
    for i in 0..frame.len() {
        let (cx, cy, cz) = cam.project(pos(i));
        let r = radius(i) * cam.scale;
        let base = match color {
            Some((_, c)) => colormap((c[i] - vmin) / span),
            None => [0.2, 0.45, 0.8],
        };
        let ri = r.ceil() as i64;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                let (u, v) = (dx as f64 / r.max(0.5), dy as f64 / r.max(0.5));
                let q = u * u + v * v;
                if q > 1.0 {
                    continue;
                }
                let nz = (1.0 - q).sqrt();
                let n = cam.right * u - cam.up * v - cam.forward * nz;
                let shade = (0.35 + 0.65 * n.dot(light).max(0.0)) as f32;
                let rgb = base.map(|c| (255.0 * (c * shade).clamp(0.0, 1.0)) as u8);
                let z = cz - nz * radius(i);
                plot(
                    &mut img,
                    cx.round() as i64 + dx,
                    cy.round() as i64 + dy,
                    z,
                    rgb,
                );
            }
        }
    }

    // Title and legend.
    let title = format!("t = {:.3} s   {} particles", frame.time, frame.len());
    let big = 16 * title.len() as u32 + 20 <= w - legend;
    img.text(10, 10, &title, if big { 2 } else { 1 });
    if let Some((name, _)) = color
        && legend > 0
    {
        let x0 = i64::from(w - legend) + 10;
        let (top, bottom) = (50_i64, i64::from(h) - 40);
        img.text(x0, top - 38, name, 2);
        img.text(x0, top - 18, unit(name), 1);
        for y in top..=bottom {
            let t = (bottom - y) as f32 / (bottom - top).max(1) as f32;
            let c = colormap(t).map(|v| (255.0 * v) as u8);
            for x in x0..x0 + 24 {
                img.put(x, y, c);
            }
        }
        for (t, v) in [(0.0, vmin), (0.5, vmin + 0.5 * span), (1.0, vmax)] {
            let y = bottom - (t * (bottom - top) as f32) as i64;
            for x in x0 + 24..x0 + 30 {
                img.put(x, y, INK);
            }
            img.text(x0 + 33, y - 4, &label(v), 1);
        }
    }
    Ok(img)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colormap_ends_and_labels() {
        assert_eq!(colormap(0.0), [0.267, 0.005, 0.329]);
        assert_eq!(colormap(2.0), colormap(1.0));
        assert_eq!(label(1.5), "1.500");
        assert_eq!(label(123456.0), "1.23e5");
        assert_eq!(box_edges(Vec3::ZERO, Vec3::ONE, false).len(), 12);
        assert_eq!(box_edges(Vec3::ZERO, Vec3::ONE, true).len(), 8);
    }
}
