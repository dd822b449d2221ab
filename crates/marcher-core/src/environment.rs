//! An environment map: an equirectangular image of the light arriving from every direction,
//! which fills the background and lights the scene.
//!
//! The map's +y is up (its top row looks straight up, its middle row at the horizon), and
//! its middle column looks along −z, turned about +y by the scene's rotation. For the direct
//! renderer's sky light the map's irradiance is kept as nine spherical-harmonic coefficients
//! (Ramamoorthi and Hanrahan 2001): the cosine-weighted mean about any normal is then a
//! quadratic in the normal, without sampling, and exact up to the bands the cosine lobe
//! keeps (its error is below 1 % of the map's mean for real skies).

use crate::texture::Texture;
use glam::Vec3;

/// An equirectangular map with its irradiance: what a scene loads once.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentMap {
    texture: Texture,
    /// Spherical-harmonic coefficients of the radiance (bands 0–2), in the map's own frame,
    /// each already multiplied by its band's cosine-lobe factor and divided by π.
    sh: [Vec3; 9],
    /// For drawing directions in proportion to the radiance (luminance × the texel's solid
    /// angle): the rows' cumulative weights (H + 1, from 0 to the total)…
    rows: Vec<f32>,
    /// … and each row's cumulative weights along it (W + 1 per row, from 0 to its sum).
    columns: Vec<f32>,
}

/// The luminance of linear Rec. 709 light.
fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// The index i with `cdf[i] ≤ x < cdf[i + 1]` of a non-decreasing `cdf` (the last such
/// where several intervals are empty), clamped into the intervals.
fn find(cdf: &[f32], x: f32) -> usize {
    let i = cdf.partition_point(|&c| c <= x);
    i.saturating_sub(1).min(cdf.len() - 2)
}

impl EnvironmentMap {
    /// The map of `texture` (linear radiance, equirectangular), its irradiance projected.
    pub fn new(texture: Texture) -> Self {
        let (w, h) = texture.size();
        // Project the radiance onto the harmonics, each texel weighted by its solid angle.
        let mut sh = [Vec3::ZERO; 9];
        let texels = texture.texels();
        let dphi = core::f32::consts::TAU / w as f32;
        let dtheta = core::f32::consts::PI / h as f32;
        for y in 0..h {
            let theta = (y as f32 + 0.5) * dtheta;
            let (st, ct) = theta.sin_cos();
            let mut row = [Vec3::ZERO; 9];
            for x in 0..w {
                let phi = (x as f32 + 0.5) * dphi;
                let d = Environment::map_direction(st, ct, phi);
                let l = texels[(y * w + x) as usize];
                for (r, y) in row.iter_mut().zip(harmonics(d)) {
                    *r += l * y;
                }
            }
            for (s, r) in sh.iter_mut().zip(row) {
                *s += r * (st * dphi * dtheta);
            }
        }
        // The cosine lobe's factors per band (π, 2π/3, π/4), over π for the mean.
        let band = [
            1.0,
            2.0 / 3.0,
            2.0 / 3.0,
            2.0 / 3.0,
            0.25,
            0.25,
            0.25,
            0.25,
            0.25,
        ];
        for (s, b) in sh.iter_mut().zip(band) {
            *s *= b;
        }
        let mut rows = Vec::with_capacity(h as usize + 1);
        let mut columns = Vec::with_capacity(h as usize * (w as usize + 1));
        let mut total = 0.0f64;
        rows.push(0.0);
        for y in 0..h {
            let st = ((y as f32 + 0.5) * dtheta).sin();
            let mut sum = 0.0f64;
            columns.push(0.0);
            for x in 0..w {
                sum += (luminance(texels[(y * w + x) as usize]) * st) as f64;
                columns.push(sum as f32);
            }
            total += sum;
            rows.push(total as f32);
        }
        EnvironmentMap {
            texture,
            sh,
            rows,
            columns,
        }
    }

    /// A direction of the map's own frame drawn from uniform numbers `u0`, `u1` with density
    /// proportional to the luminance, and that density per steradian; `None` for a black map.
    pub fn sample(&self, u0: f32, u1: f32) -> Option<(Vec3, f32)> {
        let (w, h) = self.texture.size();
        let total = *self.rows.last().expect("a row");
        if total <= 0.0 {
            return None;
        }
        let y = find(&self.rows, u0 * total);
        let row = &self.columns[y * (w as usize + 1)..(y + 1) * (w as usize + 1)];
        let x = find(row, u1 * row[w as usize]);
        // Where in the texel: the numbers' remainders within the chosen intervals.
        let within = |cdf: &[f32], i: usize, at: f32| {
            let span = cdf[i + 1] - cdf[i];
            if span > 0.0 {
                ((at - cdf[i]) / span).clamp(0.0, 0.999_999)
            } else {
                0.5
            }
        };
        let fy = within(&self.rows, y, u0 * total);
        let fx = within(row, x, u1 * row[w as usize]);
        let theta = (y as f32 + fy) / h as f32 * core::f32::consts::PI;
        let phi = (x as f32 + fx) / w as f32 * core::f32::consts::TAU;
        let (st, ct) = theta.sin_cos();
        let d = Environment::map_direction(st, ct, phi);
        Some((d, self.density(x, y, st)))
    }

    /// The sampling density per steradian of directions in texel (`x`, `y`) at sin θ = `st`.
    fn density(&self, x: usize, y: usize, st: f32) -> f32 {
        let (w, h) = self.texture.size();
        let total = *self.rows.last().expect("a row");
        let row = &self.columns[y * (w as usize + 1)..];
        let p = (row[x + 1] - row[x]) / total;
        // A texel spans 2π/W × π/H in (φ, θ), sin θ·dθ·dφ steradians.
        let texel_sr = core::f32::consts::TAU / w as f32 * core::f32::consts::PI / h as f32;
        if st > 0.0 { p / (texel_sr * st) } else { 0.0 }
    }

    /// The sampling density per steradian of [`sample`](Self::sample) at the map-frame unit
    /// direction `d`.
    pub fn pdf(&self, d: Vec3) -> f32 {
        let (w, h) = self.texture.size();
        if *self.rows.last().expect("a row") <= 0.0 {
            return 0.0;
        }
        let u = ((-d.x).atan2(d.z) * (0.5 / core::f32::consts::PI)).rem_euclid(1.0);
        let theta = d.y.clamp(-1.0, 1.0).acos();
        let x = ((u * w as f32) as usize).min(w as usize - 1);
        let y = ((theta / core::f32::consts::PI * h as f32) as usize).min(h as usize - 1);
        self.density(x, y, theta.sin())
    }

    /// The map's texels.
    pub fn texture(&self) -> &Texture {
        &self.texture
    }
}

/// An environment as a render uses it: the map, its scale and its turn.
#[derive(Clone, Debug)]
pub struct Environment {
    map: std::sync::Arc<EnvironmentMap>,
    /// Radiance multiplier.
    intensity: f32,
    /// The turn about +y, as (cos, sin).
    turn: (f32, f32),
}

/// The nine real spherical harmonics at unit direction `d`.
fn harmonics(d: Vec3) -> [f32; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        0.282_095,
        0.488_603 * y,
        0.488_603 * z,
        0.488_603 * x,
        1.092_548 * x * y,
        1.092_548 * y * z,
        0.315_392 * (3.0 * z * z - 1.0),
        1.092_548 * x * z,
        0.546_274 * (x * x - y * y),
    ]
}

impl Environment {
    /// The environment of `map`, its radiance scaled by `intensity` and turned by `turn_deg`
    /// degrees about +y.
    pub fn new(map: std::sync::Arc<EnvironmentMap>, intensity: f32, turn_deg: f32) -> Self {
        let (sn, cs) = turn_deg.to_radians().sin_cos();
        Environment {
            map,
            intensity,
            turn: (cs, sn),
        }
    }

    /// The map's direction at polar angle θ (from +y; given as sin, cos) and azimuth φ (0 at
    /// the left edge; the middle column looks along −z).
    fn map_direction(st: f32, ct: f32, phi: f32) -> Vec3 {
        let (sp, cp) = phi.sin_cos();
        Vec3::new(-st * sp, ct, st * cp)
    }

    /// Map-frame direction `m` in the scene (the turn applied).
    #[inline]
    fn map_to_scene(&self, m: Vec3) -> Vec3 {
        let (c, s) = self.turn;
        Vec3::new(c * m.x + s * m.z, m.y, -s * m.x + c * m.z)
    }

    /// A direction drawn in proportion to the map's luminance from uniform numbers `u0`,
    /// `u1`, its radiance and its density per steradian; `None` for a black map.
    pub fn sample(&self, u0: f32, u1: f32) -> Option<(Vec3, Vec3, f32)> {
        let (m, pdf) = self.map.sample(u0, u1)?;
        let d = self.map_to_scene(m);
        Some((d, self.radiance(d), pdf))
    }

    /// The density per steradian with which [`sample`](Self::sample) draws unit direction
    /// `d`.
    pub fn pdf(&self, d: Vec3) -> f32 {
        self.map.pdf(self.scene_to_map(d))
    }

    /// Scene direction `d` in the map's frame (the turn undone).
    #[inline]
    fn scene_to_map(&self, d: Vec3) -> Vec3 {
        let (c, s) = self.turn;
        Vec3::new(c * d.x - s * d.z, d.y, s * d.x + c * d.z)
    }

    /// The radiance arriving from unit direction `d` (bilinear in the map).
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        let m = self.scene_to_map(d);
        let u = (-m.x).atan2(m.z) * (0.5 / core::f32::consts::PI);
        let v = m.y.clamp(-1.0, 1.0).acos() * (1.0 / core::f32::consts::PI);
        self.map.texture.sample_clamped(u.rem_euclid(1.0), v) * self.intensity
    }

    /// The cosine-weighted mean of the radiance over the hemisphere about unit normal `n`
    /// (so a uniform map of 1 gives 1).
    pub fn irradiance(&self, n: Vec3) -> Vec3 {
        let y = harmonics(self.scene_to_map(n));
        // E(n)/π = Σ Âₗ/π · Lₗₘ · Yₗₘ(n).
        let mut e = Vec3::ZERO;
        for (s, y) in self.map.sh.iter().zip(y) {
            e += *s * y;
        }
        (e * self.intensity).max(Vec3::ZERO)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(w: u32, h: u32, f: impl Fn(Vec3) -> Vec3) -> std::sync::Arc<EnvironmentMap> {
        let mut texels = Vec::new();
        for y in 0..h {
            let theta = (y as f32 + 0.5) / h as f32 * core::f32::consts::PI;
            for x in 0..w {
                let phi = (x as f32 + 0.5) / w as f32 * core::f32::consts::TAU;
                texels.push(f(Environment::map_direction(theta.sin(), theta.cos(), phi)));
            }
        }
        std::sync::Arc::new(EnvironmentMap::new(Texture::new(w, h, texels).unwrap()))
    }

    #[test]
    fn a_uniform_map_lights_every_normal_by_its_value() {
        let e = Environment::new(map(64, 32, |_| Vec3::new(1.0, 0.5, 2.0)), 2.0, 30.0);
        for n in [
            Vec3::X,
            Vec3::Y,
            -Vec3::Y,
            Vec3::new(0.3, -0.4, 0.866).normalize(),
        ] {
            let got = e.irradiance(n);
            assert!(
                (got - Vec3::new(2.0, 1.0, 4.0)).abs().max_element() < 0.01,
                "{n}: {got}"
            );
            assert!(
                (e.radiance(n) - Vec3::new(2.0, 1.0, 4.0))
                    .abs()
                    .max_element()
                    < 1e-5
            );
        }
    }

    #[test]
    fn directions_are_drawn_in_proportion_to_the_radiance_with_their_density() {
        // A dark sky with a bright patch: the patch's share of the draws is its share of
        // the light, and radiance / density averages to the total (the estimator's mean).
        let bright = |d: Vec3| d.dot(Vec3::new(0.6, 0.5, -0.62).normalize()) > 0.95;
        let f = move |d: Vec3| {
            if bright(d) {
                Vec3::splat(50.0)
            } else {
                Vec3::splat(0.1)
            }
        };
        let e = Environment::new(map(128, 64, f), 1.0, 40.0);
        let (mut hits, mut mean) = (0, 0.0f64);
        let n = 4096;
        for i in 0..n {
            let u = crate::sample::sobol4(i, 9);
            let (d, l, pdf) = e.sample(u[0], u[1]).unwrap();
            assert!((d.length() - 1.0).abs() < 1e-4);
            assert!(
                (pdf - e.pdf(d)).abs() <= 1e-3 * pdf,
                "{pdf} vs {}",
                e.pdf(d)
            );
            hits += (l.x > 1.0) as u32;
            mean += (l.x / pdf) as f64 / n as f64;
        }
        // ∫ L dω over the sphere, by the texels.
        let exact: f64 = {
            let m = map(128, 64, f);
            let (w, h) = m.texture().size();
            let mut sum = 0.0;
            for y in 0..h {
                let st = ((y as f64 + 0.5) / h as f64 * std::f64::consts::PI).sin();
                for x in 0..w {
                    sum += m.texture().texels()[(y * w + x) as usize].x as f64 * st;
                }
            }
            sum * std::f64::consts::TAU / w as f64 * std::f64::consts::PI / h as f64
        };
        // Within 2 %: the lookup is bilinear, the texels' sum piecewise constant, and the
        // patch's edge is where they differ (the sampling itself is exact to the texel).
        assert!((mean - exact).abs() < 0.02 * exact, "{mean} vs {exact}");
        assert!(hits as f64 / n as f64 > 0.8, "{hits} of {n} in the patch");
    }

    #[test]
    fn the_map_is_looked_up_where_its_directions_point_and_turns_about_up() {
        // Red towards −z (the map's middle), green towards +x, blue up.
        let f = |d: Vec3| Vec3::new(d.z.min(0.0).abs(), d.x.max(0.0), d.y.max(0.0));
        let e = Environment::new(map(256, 128, f), 1.0, 0.0);
        for d in [
            -Vec3::Z,
            Vec3::X,
            Vec3::Y,
            Vec3::new(0.5, 0.5, -0.7).normalize(),
        ] {
            assert!((e.radiance(d) - f(d)).abs().max_element() < 0.03, "{d}");
        }
        // Turned by 90° about +y, what was towards −z is towards −x.
        let turned = Environment::new(map(256, 128, f), 1.0, 90.0);
        let seen = turned.radiance(-Vec3::X);
        assert!((seen - f(-Vec3::Z)).abs().max_element() < 0.03, "{seen}");
        // A sky bright above the horizon and black below: its cosine-weighted mean is 1
        // looking up, ½ at the horizon and 0 looking down (up to the harmonics' error).
        let sky = Environment::new(
            map(128, 64, |d| Vec3::splat((d.y > 0.0) as u8 as f32)),
            1.0,
            0.0,
        );
        for (n, want) in [(Vec3::Y, 1.0), (Vec3::X, 0.5), (-Vec3::Y, 0.0)] {
            let got = sky.irradiance(n).x;
            assert!((got - want).abs() < 0.07, "{n}: {got} vs {want}");
        }
    }
}
