//! Property tests run over every registered formula.

use super::*;
use crate::sample::cube_points;
use glam::Vec3;

fn every_fractal() -> impl Iterator<Item = Fractal> {
    FORMULAS
        .iter()
        .map(|f| Fractal::from_tag(f.tag).expect("tag resolves"))
}

/// Half the side of the cube sampled around a formula with bounding radius `r`: `scale`·r,
/// or a fixed 5 (a box of side 10) for formulas that fill space (r = +∞).
fn sample_half_side(r: f32, scale: f32) -> f32 {
    if r.is_finite() { scale * r } else { 5.0 }
}

#[test]
fn registry_tags_resolve_and_are_unique() {
    let mut tags: Vec<_> = FORMULAS.iter().map(|f| f.tag).collect();
    for f in every_fractal() {
        assert_eq!(Fractal::from_tag(f.tag()).unwrap(), f);
        assert!(!f.info().summary.is_empty());
        for p in f.params() {
            assert!(!p.summary().is_empty(), "{}.{} has no doc", f.tag(), p.name);
        }
    }
    tags.sort();
    tags.dedup();
    assert_eq!(tags.len(), FORMULAS.len());
}

#[test]
fn every_parameter_round_trips_through_get_and_set() {
    for mut f in every_fractal() {
        for p in f.params() {
            let v = f.get(p.name).expect("listed parameter has a value");
            let before = f.clone();
            f.set(p.name, &v)
                .unwrap_or_else(|e| panic!("{}.{}: {e}", f.tag(), p.name));
            assert_eq!(f, before);
        }
    }
}

#[test]
fn de_is_finite_everywhere_including_the_origin() {
    every_fractal().for_each(|f| check_finite(&f));
}

/// `f`'s DE is finite at the origin, about its bound and far out.
pub(super) fn check_finite(f: &Fractal) {
    let r = f.bounding_radius();
    assert!(r > 0.0, "{}: bounding radius {r}", f.tag()); // +∞ for space-filling ones
    assert!(f.de_at(Vec3::ZERO).is_finite(), "{} at the origin", f.tag());
    for p in cube_points(1, 4000, sample_half_side(r, 2.0)).chain(cube_points(2, 500, 50.0)) {
        let d = f.de_at(p);
        assert!(d.is_finite(), "{}: de({p}) = {d}", f.tag());
    }
}

#[test]
fn de_is_positive_outside_the_bounding_sphere() {
    every_fractal().for_each(|f| check_positive_outside(&f));
}

/// `f`'s DE is positive outside its bounding sphere.
pub(super) fn check_positive_outside(f: &Fractal) {
    let r = f.bounding_radius();
    // Vacuous for formulas without a bound (r = +∞): nothing lies outside.
    for p in cube_points(3, 4000, sample_half_side(r, 3.0)).filter(|p| p.length() > r) {
        assert!(f.de_at(p) > 0.0, "{}: de({p}) = {}", f.tag(), f.de_at(p));
    }
}

/// Walks from `ro` along `rd` in tiny steps to the first point the inside test accepts.
fn brute_force_hit(f: &Fractal, ro: Vec3, rd: Vec3, t_max: f32) -> Option<f32> {
    let dt = 2e-4;
    let mut t = 0.0;
    while t < t_max {
        if f.inside(crate::lane::V3::<f32>::splat(ro + rd * t)) {
            return Some(t);
        }
        t += dt;
    }
    None
}

#[test]
fn de_never_exceeds_the_distance_along_random_rays() {
    every_fractal().for_each(|f| check_lower_bound(&f, 150));
}

/// Along `rays` random rays that hit `f` (found by brute force with the inside test), its
/// DE never exceeds the distance left to the hit.
pub(super) fn check_lower_bound(f: &Fractal, rays: u32) {
    let r = f.bounding_radius();
    let mut checked = 0;
    // Rays aim at points of the set where enough are found (a set much smaller than its
    // bound, such as the Mandelbox's, is missed by most rays aimed at random points).
    let targets: Vec<Vec3> = if r.is_finite() {
        let inside = |p: &Vec3| f.inside(crate::lane::V3::<f32>::splat(*p));
        let found = [1.0, 0.5, 0.25, 0.125]
            .map(|k| {
                cube_points(7, 20_000, k * r)
                    .filter(inside)
                    .take(rays as usize)
                    .collect::<Vec<_>>()
            })
            .into_iter()
            .find(|found| found.len() == rays as usize);
        found.unwrap_or_else(|| cube_points(5, rays, 0.5 * r).collect())
    } else {
        cube_points(5, rays, 0.5 * r).collect()
    };
    for (i, (a, b)) in cube_points(4, rays, 1.0).zip(targets).enumerate() {
        let (ro, rd, t_max) = if r.is_finite() {
            let ro = a.normalize_or(Vec3::X) * (1.5 * r);
            (ro, (b - ro).normalize(), 3.0 * r)
        } else {
            // No bound to start outside of: start from points of the box of side 10
            // in empty space, in random directions, and look 10 units ahead.
            let ro = a * 5.0;
            let rd = cube_points(6, rays, 1.0)
                .nth(i)
                .unwrap()
                .normalize_or(Vec3::Z);
            if f.inside(crate::lane::V3::<f32>::splat(ro)) {
                continue;
            }
            (ro, rd, 10.0)
        };
        let Some(t_hit) = brute_force_hit(f, ro, rd, t_max) else {
            continue;
        };
        // Every point before the hit must see a DE no larger than what is left to go —
        // within the bounding sphere, the only place the marcher evaluates the DE (it
        // clips every ray to the sphere first).
        let t_enter = if r.is_finite() {
            crate::march::sphere_interval(ro, rd, r).map_or(0.0, |(t0, _)| t0)
        } else {
            0.0
        };
        for k in 0..8 {
            let t = t_enter + (t_hit - t_enter) * k as f32 / 8.0;
            let d = f.de_at(ro + rd * t);
            assert!(
                d <= (t_hit - t) + 1e-3,
                "{} ray {i}: de = {d} at t = {t} but the surface is at {t_hit}",
                f.tag()
            );
        }
        checked += 1;
    }
    assert!(checked > rays / 7, "{}: only {checked} rays hit", f.tag());
}
