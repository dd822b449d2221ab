//! Curves through keys: the values of one track, as functions of the frame.
//!
//! Every curve passes through its keys exactly (a frame at a key returns the key's value
//! itself). Catmull-Rom and Akima are C¹ in the frame: both are cubic Hermite pieces whose
//! tangent at a key is the same on either side. The centripetal Catmull-Rom curve is
//! parameterised by the square root of the distance between keys (Yuksel, Schaefer and
//! Keyser 2011: no cusps or loops between close keys); the frames reach that parameter
//! through a monotone C¹ cubic (Fritsch and Carlson 1980), so the keys are met at their
//! frames and the motion never runs backwards in time. Akima's tangents (Akima 1970) are
//! the slopes' weighted mean, per component, in the frame itself.

use serde::{Deserialize, Serialize};

/// How a track goes from one key to the next.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Each key's value holds until the next key.
    Step,
    /// Straight lines between keys.
    Linear,
    /// The centripetal Catmull-Rom spline: smooth through every key, without overshooting
    /// loops between close ones.
    #[default]
    CatmullRom,
    /// Akima's spline: smooth, and flat where the keys are, with less overshoot near
    /// sudden changes.
    Akima,
}

impl Interpolation {
    /// The fewest keys the interpolation needs.
    pub fn min_keys(self) -> usize {
        match self {
            Interpolation::Step => 1,
            Interpolation::Linear | Interpolation::CatmullRom => 2,
            Interpolation::Akima => 3,
        }
    }

    /// The name a scene file uses.
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Step => "step",
            Interpolation::Linear => "linear",
            Interpolation::CatmullRom => "catmull_rom",
            Interpolation::Akima => "akima",
        }
    }
}

/// Slowing down at the track's ends.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Ease {
    /// No easing.
    #[default]
    None,
    /// Starts from rest at the first key.
    In,
    /// Comes to rest at the last key.
    Out,
    /// Both.
    InOut,
}

impl Ease {
    fn at_start(self) -> bool {
        matches!(self, Ease::In | Ease::InOut)
    }

    fn at_end(self) -> bool {
        matches!(self, Ease::Out | Ease::InOut)
    }
}

/// Hermite basis on [0, 1]: the value from `p0` to `p1` with end slopes `m0`, `m1` (per
/// unit of `s`).
fn hermite(p0: f64, p1: f64, m0: f64, m1: f64, s: f64) -> f64 {
    let s2 = s * s;
    let s3 = s2 * s;
    (2.0 * s3 - 3.0 * s2 + 1.0) * p0
        + (s3 - 2.0 * s2 + s) * m0
        + (-2.0 * s3 + 3.0 * s2) * p1
        + (s3 - s2) * m1
}

/// A curve of values with `dims` components through keys at increasing frames.
#[derive(Clone, Debug)]
pub struct Curve {
    frames: Vec<f64>,
    values: Vec<Vec<f64>>,
    kind: Interpolation,
    ease: Ease,
    looped: bool,
    /// Catmull-Rom: the knot of each key (cumulative √distance); Akima: unused.
    knots: Vec<f64>,
    /// Per key, the tangent: d(value)/d(knot) for Catmull-Rom, d(value)/d(frame) for Akima.
    tangents: Vec<Vec<f64>>,
    /// Catmull-Rom: per key, d(knot)/d(frame) of the monotone time map.
    rates: Vec<f64>,
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

impl Curve {
    /// The curve through `keys` (frame, value), the frames strictly increasing and every
    /// value of one length, with at least [`Interpolation::min_keys`] keys (checked by the
    /// caller). A looped curve repeats from its first key to its last; its tangents wrap.
    pub fn new(keys: Vec<(f64, Vec<f64>)>, kind: Interpolation, ease: Ease, looped: bool) -> Self {
        let (frames, values): (Vec<f64>, Vec<Vec<f64>>) = keys.into_iter().unzip();
        let mut curve = Curve {
            frames,
            values,
            kind,
            ease,
            looped,
            knots: Vec::new(),
            tangents: Vec::new(),
            rates: Vec::new(),
        };
        match kind {
            Interpolation::CatmullRom => curve.catmull_rom(),
            Interpolation::Akima => curve.akima(),
            Interpolation::Step | Interpolation::Linear => {}
        }
        curve
    }

    /// The last key's frame.
    pub fn last_frame(&self) -> f64 {
        *self.frames.last().expect("a curve has keys")
    }

    /// The number of components of the values.
    pub fn dims(&self) -> usize {
        self.values[0].len()
    }

    /// Index `i` of the keys (−1 and n included), wrapped for a looped curve and mirrored
    /// outside the ends otherwise: the key's frame and value.
    fn neighbour(&self, i: isize) -> (f64, Vec<f64>) {
        let n = self.frames.len() as isize;
        if (0..n).contains(&i) {
            return (self.frames[i as usize], self.values[i as usize].clone());
        }
        let period = self.frames[n as usize - 1] - self.frames[0];
        if self.looped && n >= 3 {
            // Key n−1 is key 0 a period later: step over it.
            let (j, shift) = if i < 0 {
                (i + n - 1, -period)
            } else {
                (i - n + 1, period)
            };
            let (f, v) = self.neighbour(j);
            return (f + shift, v);
        }
        // Reflected through the end key.
        let (end, inner) = if i < 0 { (0, 1) } else { (n - 1, n - 2) };
        let (fe, ve) = (self.frames[end as usize], &self.values[end as usize]);
        let (fi, vi) = (self.frames[inner as usize], &self.values[inner as usize]);
        (
            2.0 * fe - fi,
            ve.iter().zip(vi).map(|(e, x)| 2.0 * e - x).collect(),
        )
    }

    fn catmull_rom(&mut self) {
        let n = self.frames.len();
        // Knot spacing √distance, with a floor so that equal neighbouring keys still get an
        // interval (the curve holds still there).
        let spacing = |a: &[f64], b: &[f64]| distance(a, b).sqrt().max(1e-9);
        self.knots = vec![0.0; n];
        for i in 1..n {
            self.knots[i] = self.knots[i - 1] + spacing(&self.values[i - 1], &self.values[i]);
        }
        let knot = |c: &Curve, i: isize| -> f64 {
            if (0..n as isize).contains(&i) {
                return c.knots[i as usize];
            }
            let (_, v) = c.neighbour(i);
            if i < 0 {
                c.knots[0] - spacing(&v, &c.values[0])
            } else {
                c.knots[n - 1] + spacing(&c.values[n - 1], &v)
            }
        };
        let dims = self.dims();
        self.tangents = (0..n as isize)
            .map(|i| {
                let (_, prev) = self.neighbour(i - 1);
                let (_, next) = self.neighbour(i + 1);
                let here = &self.values[i as usize];
                let (t0, t1, t2) = (knot(self, i - 1), knot(self, i), knot(self, i + 1));
                (0..dims)
                    .map(|d| {
                        let a = (here[d] - prev[d]) / (t1 - t0);
                        let b = (next[d] - here[d]) / (t2 - t1);
                        ((t2 - t1) * a + (t1 - t0) * b) / (t2 - t0)
                    })
                    .collect()
            })
            .collect();
        // The monotone time map frame → knot (Fritsch–Carlson), its slope at each key.
        let slope: Vec<f64> = (0..n - 1)
            .map(|i| (self.knots[i + 1] - self.knots[i]) / (self.frames[i + 1] - self.frames[i]))
            .collect();
        self.rates = (0..n)
            .map(|i| {
                let wrap = self.looped && n >= 3;
                let (left, right) = match (i.checked_sub(1), slope.get(i)) {
                    (Some(l), Some(&r)) => (slope[l], r),
                    // A loop's ends are one key: the slopes on either side of it.
                    (None, Some(&r)) if wrap => (slope[n - 2], r),
                    (Some(l), None) if wrap => (slope[l], slope[0]),
                    (None, Some(&r)) => (r, r),
                    (Some(l), None) => (slope[l], slope[l]),
                    (None, None) => (0.0, 0.0),
                };
                // The harmonic mean keeps the map monotone (both slopes are positive).
                2.0 * left * right / (left + right)
            })
            .collect();
    }

    fn akima(&mut self) {
        let n = self.frames.len();
        let dims = self.dims();
        // Slopes of the n − 1 intervals, per component, and two more at each end.
        let slope = |c: &Curve, j: isize, d: usize| -> f64 {
            let (f0, v0) = c.neighbour(j);
            let (f1, v1) = c.neighbour(j + 1);
            (v1[d] - v0[d]) / (f1 - f0)
        };
        self.tangents = (0..n as isize)
            .map(|i| {
                (0..dims)
                    .map(|d| {
                        let m = |j: isize| -> f64 {
                            if self.looped || (0..n as isize - 1).contains(&j) {
                                return slope(self, j, d);
                            }
                            // Akima's extrapolation of the slopes beyond the ends.
                            let last = n as isize - 2;
                            match j {
                                -1 => 2.0 * slope(self, 0, d) - slope(self, 1, d),
                                -2 => {
                                    let m_1 = 2.0 * slope(self, 0, d) - slope(self, 1, d);
                                    2.0 * m_1 - slope(self, 0, d)
                                }
                                j if j == last + 1 => {
                                    2.0 * slope(self, last, d) - slope(self, last - 1, d)
                                }
                                _ => {
                                    let m_n = 2.0 * slope(self, last, d) - slope(self, last - 1, d);
                                    2.0 * m_n - slope(self, last, d)
                                }
                            }
                        };
                        let (m_2, m_1, m0, m1) = (m(i - 2), m(i - 1), m(i), m(i + 1));
                        let (w1, w2) = ((m1 - m0).abs(), (m_1 - m_2).abs());
                        if w1 + w2 <= f64::EPSILON * (m0.abs() + m_1.abs()) {
                            0.5 * (m_1 + m0)
                        } else {
                            (w1 * m_1 + w2 * m0) / (w1 + w2)
                        }
                    })
                    .collect()
            })
            .collect();
    }

    /// The frame folded into the keys' span for a looped curve.
    pub(crate) fn folded(&self, frame: f64) -> f64 {
        let (first, last) = (self.frames[0], *self.frames.last().unwrap());
        if !self.looped || last <= first {
            return frame;
        }
        let period = last - first;
        let folded = first + (frame - first).rem_euclid(period);
        // rem_euclid may round up to the period itself.
        if folded >= last { first } else { folded }
    }

    /// The value at `frame` (any real number: before the first key the first value holds,
    /// after the last the last one, unless the curve loops).
    pub fn at(&self, frame: f64) -> Vec<f64> {
        let frame = self.folded(frame);
        let n = self.frames.len();
        if frame <= self.frames[0] {
            return self.values[0].clone();
        }
        if frame >= self.frames[n - 1] {
            return self.values[n - 1].clone();
        }
        // The segment [i, i + 1] holding the frame; a key's own frame gives its value.
        let i = self.frames.partition_point(|&f| f <= frame) - 1;
        if frame == self.frames[i] {
            return self.values[i].clone();
        }
        let (f0, f1) = (self.frames[i], self.frames[i + 1]);
        let mut s = (frame - f0) / (f1 - f0);
        // Easing retimes the first and last segments: a cubic from 0 to 1 whose slope is
        // 0 at an eased end and 1 at the other, so the curve stays C¹ at the inner keys.
        let d0 = if i == 0 && self.ease.at_start() && !self.looped {
            0.0
        } else {
            1.0
        };
        let d1 = if i + 2 == n && self.ease.at_end() && !self.looped {
            0.0
        } else {
            1.0
        };
        if d0 != 1.0 || d1 != 1.0 {
            s = hermite(0.0, 1.0, d0, d1, s);
        }
        let (v0, v1) = (&self.values[i], &self.values[i + 1]);
        match self.kind {
            Interpolation::Step => v0.clone(),
            Interpolation::Linear => v0.iter().zip(v1).map(|(a, b)| a + (b - a) * s).collect(),
            Interpolation::Akima => {
                let h = f1 - f0;
                (0..self.dims())
                    .map(|d| {
                        hermite(
                            v0[d],
                            v1[d],
                            self.tangents[i][d] * h,
                            self.tangents[i + 1][d] * h,
                            s,
                        )
                    })
                    .collect()
            }
            Interpolation::CatmullRom => {
                // Frame → knot by the monotone cubic, then the curve at that knot.
                let (k0, k1) = (self.knots[i], self.knots[i + 1]);
                let h = f1 - f0;
                let knot = hermite(k0, k1, self.rates[i] * h, self.rates[i + 1] * h, s);
                let u = ((knot - k0) / (k1 - k0)).clamp(0.0, 1.0);
                let dk = k1 - k0;
                (0..self.dims())
                    .map(|d| {
                        hermite(
                            v0[d],
                            v1[d],
                            self.tangents[i][d] * dk,
                            self.tangents[i + 1][d] * dk,
                            u,
                        )
                    })
                    .collect()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys() -> Vec<(f64, Vec<f64>)> {
        vec![
            (0.0, vec![0.0, 1.0]),
            (10.0, vec![2.0, -1.0]),
            (14.0, vec![2.5, 3.0]),
            (30.0, vec![-1.0, 0.0]),
            (31.0, vec![-1.0, 0.0]),
            (45.0, vec![4.0, 2.0]),
        ]
    }

    const KINDS: [Interpolation; 4] = [
        Interpolation::Step,
        Interpolation::Linear,
        Interpolation::CatmullRom,
        Interpolation::Akima,
    ];

    #[test]
    fn every_interpolation_passes_through_its_keys_exactly() {
        for kind in KINDS {
            for ease in [Ease::None, Ease::InOut] {
                for looped in [false, true] {
                    let c = Curve::new(keys(), kind, ease, looped);
                    for (f, v) in keys().iter().take(5) {
                        assert_eq!(&c.at(*f), v, "{kind:?} {ease:?} loop {looped} at {f}");
                    }
                }
            }
            let c = Curve::new(keys(), kind, Ease::None, false);
            assert_eq!(
                c.at(-5.0),
                keys()[0].1,
                "{kind:?} holds before the first key"
            );
            assert_eq!(c.at(99.0), keys()[5].1, "{kind:?} holds after the last key");
        }
    }

    /// The one-sided slopes at `f`, per component, over steps of `h`.
    fn slopes(c: &Curve, f: f64, h: f64) -> (Vec<f64>, Vec<f64>) {
        let (a, m, b) = (c.at(f - h), c.at(f), c.at(f + h));
        let left = m.iter().zip(&a).map(|(m, a)| (m - a) / h).collect();
        let right = b.iter().zip(&m).map(|(b, m)| (b - m) / h).collect();
        (left, right)
    }

    #[test]
    fn catmull_rom_and_akima_are_c1_at_the_keys_and_linear_is_not() {
        let h = 1e-5;
        let mut kinks = 0;
        for kind in [Interpolation::CatmullRom, Interpolation::Akima] {
            for ease in [Ease::None, Ease::InOut] {
                let c = Curve::new(keys(), kind, ease, false);
                for (f, _) in &keys()[1..5] {
                    let (l, r) = slopes(&c, *f, h);
                    for d in 0..2 {
                        let scale = 1.0 + l[d].abs().max(r[d].abs());
                        assert!(
                            (l[d] - r[d]).abs() < 1e-3 * scale,
                            "{kind:?} {ease:?} at frame {f}, component {d}: slopes {} and {}",
                            l[d],
                            r[d]
                        );
                    }
                }
            }
        }
        // The test can fail: linear interpolation has kinks at the keys.
        let c = Curve::new(keys(), Interpolation::Linear, Ease::None, false);
        for (f, _) in &keys()[1..4] {
            let (l, r) = slopes(&c, *f, h);
            kinks += usize::from((l[0] - r[0]).abs() > 0.01);
        }
        assert_eq!(kinks, 3);
    }

    #[test]
    fn easing_starts_and_ends_at_rest() {
        let c = Curve::new(keys(), Interpolation::CatmullRom, Ease::InOut, false);
        let (_, start) = slopes(&c, 0.0, 1e-6);
        let (end, _) = slopes(&c, 45.0, 1e-6);
        assert!(
            start.iter().chain(&end).all(|s| s.abs() < 1e-4),
            "{start:?} {end:?}"
        );
        let plain = Curve::new(keys(), Interpolation::CatmullRom, Ease::None, false);
        let (_, start) = slopes(&plain, 0.0, 1e-6);
        assert!(
            start[0].abs() > 0.01,
            "without easing the curve starts moving"
        );
    }

    #[test]
    fn a_looped_curve_repeats_and_is_c1_where_it_wraps() {
        let keys = vec![
            (0.0, vec![0.0]),
            (10.0, vec![1.0]),
            (25.0, vec![-2.0]),
            (40.0, vec![0.0]),
        ];
        for kind in [Interpolation::CatmullRom, Interpolation::Akima] {
            let c = Curve::new(keys.clone(), kind, Ease::None, true);
            for f in [3.0, 17.5, 33.0] {
                assert_eq!(c.at(f), c.at(f + 40.0), "{kind:?} at {f}");
                assert_eq!(c.at(f), c.at(f - 80.0), "{kind:?} at {f}");
            }
            let (l, r) = slopes(&c, 40.0, 1e-5);
            assert!((l[0] - r[0]).abs() < 1e-3, "{kind:?}: {l:?} {r:?}");
        }
    }

    #[test]
    fn centripetal_catmull_rom_keeps_time_moving_forward_and_close_keys_tight() {
        // Two keys close together between far ones: the uniform spline would loop past
        // them; the centripetal one stays within the keys' box.
        let keys = vec![
            (0.0, vec![0.0, 0.0]),
            (10.0, vec![10.0, 0.0]),
            (11.0, vec![10.1, 0.05]),
            (20.0, vec![20.0, 0.0]),
        ];
        let c = Curve::new(keys, Interpolation::CatmullRom, Ease::None, false);
        let mut last = f64::NEG_INFINITY;
        for k in 0..=2000 {
            let v = c.at(k as f64 * 0.01);
            assert!(
                v[0] >= last - 1e-12,
                "x ran backwards at {}",
                k as f64 * 0.01
            );
            assert!((-0.5..=20.5).contains(&v[0]) && v[1].abs() < 1.0, "{v:?}");
            last = v[0];
        }
    }
}
