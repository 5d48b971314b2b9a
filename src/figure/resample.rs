//! The supersampled canvas brought down to the figure's size, a row at a time.
//!
//! The numbers are exactly `image::imageops::resize` with the triangle filter (the same
//! weights, the same f32 sums in the same order, the same rounding; tested byte for byte
//! against it), but that function holds its vertical pass as a whole `f32` RGBA image —
//! 32 bytes per output pixel at 2× supersampling, about 31 MB for one 1150 × 850 figure,
//! the largest allocation of an `experiment`. Here the vertical pass of one output row
//! is kept at a time.

use image::RgbImage;

/// One output coordinate's source window: its first source index and normalised weights.
struct Taps {
    first: usize,
    weights: Vec<f32>,
}

/// The triangle filter's taps of every output index, mapping `from` source samples onto
/// `to` (image's `vertical_sample` / `horizontal_sample` arithmetic, in f32).
fn taps(from: u32, to: u32) -> Vec<Taps> {
    let ratio = from as f32 / to as f32;
    let sratio = if ratio < 1.0 { 1.0 } else { ratio };
    let support = sratio;
    (0..to)
        .map(|out| {
            let input = (out as f32 + 0.5) * ratio;
            let left = ((input - support).floor() as i64).clamp(0, from as i64 - 1);
            let right = ((input + support).ceil() as i64).clamp(left + 1, from as i64);
            let input = input - 0.5;
            let mut weights: Vec<f32> = (left..right)
                .map(|i| triangle((i as f32 - input) / sratio))
                .collect();
            let mut sum = 0.0;
            for w in &weights {
                sum += w;
            }
            for w in weights.iter_mut() {
                *w /= sum;
            }
            Taps {
                first: left as usize,
                weights,
            }
        })
        .collect()
}

fn triangle(x: f32) -> f32 {
    if x.abs() < 1.0 {
        1.0 - x.abs()
    } else {
        0.0
    }
}

/// `big` resampled to `w` × `h` with the triangle filter, as
/// `image::imageops::resize(big, w, h, FilterType::Triangle)` would (a copy when the
/// size is the same, an empty image when either is empty).
pub(super) fn downsample(big: &RgbImage, w: u32, h: u32) -> RgbImage {
    let (sw, sh) = big.dimensions();
    if sw == 0 || sh == 0 || w == 0 || h == 0 {
        return RgbImage::new(w, h);
    }
    if (sw, sh) == (w, h) {
        return big.clone();
    }
    let (rows, cols) = (taps(sh, h), taps(sw, w));
    let src = big.as_raw();
    let mut out = RgbImage::new(w, h);
    let mut row = vec![[0f32; 3]; sw as usize];
    for (y, t) in rows.iter().enumerate() {
        for (x, acc) in row.iter_mut().enumerate() {
            let mut s = [0f32; 3];
            for (i, wt) in t.weights.iter().enumerate() {
                let p = ((t.first + i) * sw as usize + x) * 3;
                for c in 0..3 {
                    s[c] += src[p + c] as f32 * wt;
                }
            }
            *acc = s;
        }
        for (x, t) in cols.iter().enumerate() {
            let mut s = [0f32; 3];
            for (i, wt) in t.weights.iter().enumerate() {
                let v = row[t.first + i];
                for c in 0..3 {
                    s[c] += v[c] * wt;
                }
            }
            let px = out.get_pixel_mut(x as u32, y as u32);
            for (o, v) in px.0.iter_mut().zip(s) {
                *o = v.clamp(0.0, 255.0).round() as u8;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::imageops::{resize, FilterType};

    /// The oracle is the image crate's own resize: every byte equal, on noise (where any
    /// difference in a weight or a sum order shows) and on flat areas with sharp edges
    /// (what figures are), at the figures' 2× and at other ratios, both ways.
    #[test]
    fn equals_image_resize_byte_for_byte() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for case in 0..60 {
            let (w, h) = (rng.random_range(1..120u32), rng.random_range(1..90u32));
            let ss = [2u32, 2, 3][case % 3];
            let (sw, sh) = if case % 7 == 6 {
                (rng.random_range(1..300u32), rng.random_range(1..300u32))
            } else {
                (w * ss, h * ss)
            };
            let noise = case % 2 == 0;
            let big = RgbImage::from_fn(sw, sh, |x, y| {
                if noise {
                    image::Rgb([rng.random(), rng.random(), rng.random()])
                } else if (x / 7 + y / 5) % 3 == 0 {
                    image::Rgb([0, 0, 0])
                } else {
                    image::Rgb([255, 200, 30])
                }
            });
            let want = resize(&big, w, h, FilterType::Triangle);
            let got = downsample(&big, w, h);
            assert_eq!(got.dimensions(), want.dimensions());
            assert!(
                got.as_raw() == want.as_raw(),
                "case {case}: {sw}×{sh} → {w}×{h}"
            );
        }
    }
}
