//! `model.png` of an FMU: a top view of the model, drawn here, so that importers (Simulink,
//! Dymola, OpenModelica, fmpy's GUI) show a picture of what the block is.
//!
//! SingleTrack is a bicycle: one wheel per axle on the centre line. DoubleTrack has four
//! wheels on two tracks. Both have the front wheels steered, an arrow for the velocity at
//! the CG and a dot for the CG, on a transparent background; edges are 4 x 4 supersampled.

use crate::Result;

/// Side of the square image, in pixels.
pub const SIZE: u32 = 256;

const BODY: [u8; 3] = [0x2f, 0x6d, 0xb5];
const WHEEL: [u8; 3] = [0x22, 0x22, 0x22];
const ACCENT: [u8; 3] = [0xd9, 0x48, 0x1c];

/// A filled shape in image coordinates (x right, y down, the vehicle pointing up).
enum Shape {
    /// Centre, half extents, rotation (rad, counter-clockwise as seen), corner radius.
    Rect {
        cx: f64,
        cy: f64,
        hw: f64,
        hh: f64,
        angle: f64,
        radius: f64,
    },
    /// A line segment of half width `hw`.
    Segment {
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
        hw: f64,
    },
    Triangle([(f64, f64); 3]),
    Disc {
        cx: f64,
        cy: f64,
        r: f64,
    },
}

impl Shape {
    fn contains(&self, x: f64, y: f64) -> bool {
        match *self {
            Shape::Rect { cx, cy, hw, hh, angle, radius } => {
                let (s, c) = angle.sin_cos();
                let (dx, dy) = (x - cx, y - cy);
                let (u, v) = ((c * dx - s * dy).abs(), (s * dx + c * dy).abs());
                let (qx, qy) = (u - (hw - radius), v - (hh - radius));
                let outside = (qx.max(0.0).powi(2) + qy.max(0.0).powi(2)).sqrt();
                outside + qx.max(qy).min(0.0) <= radius
            }
            Shape::Segment { x0, y0, x1, y1, hw } => {
                let (dx, dy) = (x1 - x0, y1 - y0);
                let t = (((x - x0) * dx + (y - y0) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
                let (px, py) = (x0 + t * dx - x, y0 + t * dy - y);
                px * px + py * py <= hw * hw
            }
            Shape::Triangle(p) => {
                let side = |a: (f64, f64), b: (f64, f64)| (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0);
                let (d0, d1, d2) = (side(p[0], p[1]), side(p[1], p[2]), side(p[2], p[0]));
                (d0 >= 0.0 && d1 >= 0.0 && d2 >= 0.0) || (d0 <= 0.0 && d1 <= 0.0 && d2 <= 0.0)
            }
            Shape::Disc { cx, cy, r } => (x - cx).powi(2) + (y - cy).powi(2) <= r * r,
        }
    }
}

/// The shapes of a vehicle with `tracks` wheels per axle (1 or 2), in drawing order.
fn vehicle(tracks: u32) -> Vec<(Shape, [u8; 3])> {
    let c = SIZE as f64 / 2.0;
    let steer = 0.3; // rad, front wheels turned to the left
    let (front, rear) = (c - 62.0, c + 66.0);
    let wheel = |cx: f64, cy: f64, angle: f64| Shape::Rect { cx, cy, hw: 9.0, hh: 21.0, angle, radius: 3.0 };
    let mut shapes = Vec::new();
    if tracks == 1 {
        shapes.push((Shape::Segment { x0: c, y0: front, x1: c, y1: rear, hw: 5.0 }, BODY));
        shapes.push((wheel(c, front, steer), WHEEL));
        shapes.push((wheel(c, rear, 0.0), WHEEL));
    } else {
        let half_track = 46.0;
        for y in [front, rear] {
            shapes.push((Shape::Segment { x0: c - half_track, y0: y, x1: c + half_track, y1: y, hw: 3.0 }, WHEEL));
        }
        shapes.push((Shape::Rect { cx: c, cy: c + 2.0, hw: 36.0, hh: 96.0, angle: 0.0, radius: 18.0 }, BODY));
        for side in [-1.0, 1.0] {
            shapes.push((wheel(c + side * half_track, front, steer), WHEEL));
            shapes.push((wheel(c + side * half_track, rear, 0.0), WHEEL));
        }
    }
    // The velocity at the CG, with a slight side-slip, and the CG itself.
    let (tip_x, tip_y) = (c - 14.0, c - 70.0);
    shapes.push((Shape::Segment { x0: c, y0: c, x1: tip_x + 3.0, y1: tip_y + 14.0, hw: 3.5 }, ACCENT));
    shapes.push((Shape::Triangle([(tip_x, tip_y), (tip_x - 9.0, tip_y + 22.0), (tip_x + 13.0, tip_y + 19.0)]), ACCENT));
    shapes.push((Shape::Disc { cx: c, cy: c, r: 7.0 }, ACCENT));
    shapes
}

/// RGBA pixels of the picture, row by row.
pub fn pixels(tracks: u32) -> Vec<u8> {
    const SUB: u32 = 4;
    let shapes = vehicle(tracks);
    let mut out = Vec::with_capacity((SIZE * SIZE * 4) as usize);
    for py in 0..SIZE {
        for px in 0..SIZE {
            let (mut rgb, mut cover) = ([0.0f64; 3], 0.0);
            for sy in 0..SUB {
                for sx in 0..SUB {
                    let (x, y) =
                        (px as f64 + (sx as f64 + 0.5) / SUB as f64, py as f64 + (sy as f64 + 0.5) / SUB as f64);
                    // The topmost shape that covers the sample point decides its colour.
                    if let Some((_, color)) = shapes.iter().rev().find(|(s, _)| s.contains(x, y)) {
                        for k in 0..3 {
                            rgb[k] += color[k] as f64;
                        }
                        cover += 1.0;
                    }
                }
            }
            if cover == 0.0 {
                out.extend_from_slice(&[0, 0, 0, 0]);
            } else {
                let alpha = cover / (SUB * SUB) as f64;
                out.extend(rgb.iter().map(|v| (v / cover).round() as u8));
                out.push((alpha * 255.0).round() as u8);
            }
        }
    }
    out
}

/// The PNG file of the picture: the same bytes for the same `tracks`.
pub fn png(tracks: u32) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, SIZE, SIZE);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| format!("model.png: {e}"))?;
    writer.write_image_data(&pixels(tracks)).map_err(|e| format!("model.png: {e}"))?;
    writer.finish().map_err(|e| format!("model.png: {e}"))?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Opaque wheel-coloured pixels in the row band `rows`.
    fn wheel_runs(rgba: &[u8], row: u32) -> usize {
        let mut runs = 0;
        let mut inside = false;
        for x in 0..SIZE {
            let i = ((row * SIZE + x) * 4) as usize;
            let is_wheel = rgba[i + 3] == 255 && rgba[i..i + 3] == WHEEL;
            if is_wheel && !inside {
                runs += 1;
            }
            inside = is_wheel;
        }
        runs
    }

    #[test]
    fn the_pictures_show_one_and_two_tracks_and_decode_as_png() {
        // The rear axle's row crosses the wheels: one on the bicycle, two on the car.
        let rear_row = SIZE / 2 + 66 + 12;
        assert_eq!(wheel_runs(&pixels(1), rear_row), 1);
        assert_eq!(wheel_runs(&pixels(2), rear_row), 2);
        for tracks in [1, 2] {
            let bytes = png(tracks).unwrap();
            assert_eq!(bytes, png(tracks).unwrap(), "not reproducible");
            let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
            let mut reader = decoder.read_info().unwrap();
            let mut buf = vec![0; reader.output_buffer_size().unwrap()];
            let info = reader.next_frame(&mut buf).unwrap();
            assert_eq!((info.width, info.height), (SIZE, SIZE));
            assert_eq!(&buf[..info.buffer_size()], pixels(tracks).as_slice());
        }
    }
}
