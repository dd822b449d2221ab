//! Hybrids: an ordered chain of steps from a library (folds, scalings, rotations, powers,
//! additions), iterated up to the escape radius, as Mandelbulber2's users mix formulas.
//!
//! One iteration runs the chain once: each step in turn, `repeat` times, where the
//! iteration number (from 1) lies in its `first`..=`last` (`last` = 0: to the end). Then,
//! as in every escape-time formula here, |z|² is taken, and a lane whose orbit has left
//! the escape radius keeps the |z|² and dr it left with.
//!
//! The chain starts at z₀ = p (4D chains, with a quaternion step: the slice's 4D point,
//! [`Slice`]) with dr₀ = 1. Its distance estimate is linear, (|z| − `de_shift`)/dr, or
//! logarithmic, ½·|z|·ln|z|/dr; `de = 0` takes the logarithmic one when the chain has a
//! power step (Mandelbulb or quaternion), the linear one otherwise. A logarithmic chain
//! whose steps all multiply the derivative by a factor known from |z|² (no Mandelbulb
//! power, no added point) keeps |z′|² instead, as the quaternion formulas do: no square
//! root per iteration. The hybrid is drawn within the sphere of radius `bound`: outside
//! it, where the chain's estimate is not positive, it is |p| − `bound`.
//!
//! An addition directly after a step that can end with one (a power, a scaling about the
//! origin), in the same iterations, is done by that step, in one multiply-add where the
//! formula it comes from has one: so a chain of a formula's steps computes the formula's
//! very bits (`hybrid/tests.rs` renders both).

pub mod steps;
#[cfg(test)]
mod tests;

use self::steps::{Derivative, Step, norm3};
use super::escape::{Add, linear_de, log_de, log_de_squared};
use super::slice::Slice;
use super::{Orbit, all_lanes};
use crate::lane::{Mask, Real, V3};
use crate::params::{ParamError, ParamInfo, ParamValue, Params};
use crate::quat::Quat;

crate::formula_params! {
    /// The settings of a hybrid chain (its steps are listed apart).
    pub struct HybridSettings {
        /// Maximum iterations of the whole chain; 8–20 is typical.
        iterations: u32 = 14, range(1, 1000);
        /// Escape radius: iteration stops once |z| exceeds it (2–4 for powers, 10–100 for
        /// folds).
        escape_radius: f32 = 100.0, range(1.0, 1.0e6);
        /// The distance estimate: 0 follows the chain (logarithmic where a power step runs
        /// in the last iteration, linear otherwise), 1 linear (|z| − de_shift)/dr, 2
        /// logarithmic ½·|z|·ln|z|/dr.
        de: u32 = 0, range(0, 2);
        /// Subtracted from |z| in the linear estimate (the Mandelbox's |scale − 1|, a
        /// fold's attractor radius), which keeps it below the distance far out.
        de_shift: f32 = 1.0, range(0.0, 100.0);
        /// Radius of the sphere about the origin the hybrid is drawn within.
        bound: f32 = 4.0, range(0.01, 1.0e4);
        /// 4D chains: the fourth coordinate of the 3D slice through the 4D set.
        slice_w: f32 = 0.0, range(-4.0, 4.0);
        /// 4D chains: the slice's turn in 4D, angles in degrees in the xw, yw and zw planes.
        slice_rotation_deg: [f32; 3] = [0.0, 0.0, 0.0], range(-360.0, 360.0);
    }
}

/// Most steps in a chain.
pub const MAX_STEPS: usize = 32;
/// Most repeats of one step in an iteration.
pub const MAX_REPEAT: u32 = 16;

/// One step of a chain as the user wrote it: the step, how often it runs in an iteration,
/// and the iterations it runs in.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainStep {
    /// The map.
    pub step: Step,
    /// Runs this many times in a row in each iteration it runs in (1–16).
    pub repeat: u32,
    /// The first iteration it runs in, from 1.
    pub first: u32,
    /// The last iteration it runs in; 0 = to the end.
    pub last: u32,
}

impl ChainStep {
    /// `step` once in every iteration.
    pub fn new(step: Step) -> Self {
        ChainStep {
            step,
            repeat: 1,
            first: 1,
            last: 0,
        }
    }

    /// The step `tag` with its defaults once in every iteration (panics on an unknown
    /// tag: for presets and tests).
    fn of(tag: &str) -> Self {
        Self::new(Step::from_tag(tag).expect("a library step"))
    }
}

/// What a compiled step adds at its end.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Addition {
    Nothing,
    Constant([f32; 4]),
    Point,
}

/// A step as the chain runs it: the user's step with the addition after it taken in, once
/// per repeat. (A loop over the repeats around the dispatch on the step would let the
/// compiler copy the whole step library once per kind of step, and again per branch
/// within; one flat list has no loop-invariant branch to copy.)
#[derive(Clone, Debug, PartialEq)]
struct Op {
    step: Step,
    first: u32,
    last: u32,
    addition: Addition,
}

impl Op {
    /// Whether it runs in iteration `i` (from 1).
    #[inline(always)]
    fn runs_in(&self, i: u32) -> bool {
        i >= self.first && (self.last == 0 || i <= self.last)
    }
}

/// A hybrid: its settings and its chain.
#[derive(Clone, Debug, PartialEq)]
pub struct Hybrid {
    /// Iterations, escape radius, estimate, bound, slice.
    pub settings: HybridSettings,
    steps: Vec<ChainStep>,
    ops: Vec<Op>,
    four_d: bool,
    log: bool,
    squared: bool,
}

impl Default for Hybrid {
    /// The preset (`scenes/hybrid_bulb_box.toml`): two iterations of the power-8
    /// Mandelbulb, then the Mandelbox at scale 2 (the `scale` step's default).
    fn default() -> Self {
        Hybrid::new(HybridSettings::default(), Hybrid::preset_steps()).expect("a valid preset")
    }
}

impl Hybrid {
    /// The hybrid of `steps` with `settings`, or why the chain is refused.
    pub fn new(settings: HybridSettings, steps: Vec<ChainStep>) -> Result<Self, String> {
        check_chain(&steps)?;
        let ops = compile(&steps);
        let four_d = steps.iter().any(|s| s.step.four_d());
        // A power that runs in the last iteration sets the orbit's growth there.
        let last = settings.iterations;
        let power = steps.iter().any(|s| {
            matches!(
                s.step,
                Step::BulbPower(_) | Step::QuatSquare(_) | Step::QuatCube(_)
            ) && s.first <= last
                && (s.last == 0 || s.last >= last)
        });
        let log = match settings.de {
            0 => power,
            1 => false,
            _ => true,
        };
        let squared = log
            && steps
                .iter()
                .all(|s| s.step.derivative() == Derivative::Squarable);
        Ok(Hybrid {
            settings,
            steps,
            ops,
            four_d,
            log,
            squared,
        })
    }

    /// The preset's chain.
    pub fn preset_steps() -> Vec<ChainStep> {
        let bulb = ChainStep {
            last: 2,
            ..ChainStep::of("mandelbulb")
        };
        let add = ChainStep {
            last: 2,
            ..ChainStep::of("add_point")
        };
        let box_steps = ["box_fold", "sphere_fold", "scale", "add_point"].map(|tag| ChainStep {
            first: 3,
            ..ChainStep::of(tag)
        });
        let mut steps = vec![bulb, add];
        steps.extend(box_steps);
        steps
    }

    /// Whether the chain is 4D (it has a quaternion step).
    pub fn is_four_d(&self) -> bool {
        self.four_d
    }

    /// Whether the estimate is logarithmic (else linear), as `de` chose it.
    pub fn is_log(&self) -> bool {
        self.log
    }

    /// Whether the logarithmic estimate keeps |z′|² (no square root per iteration).
    pub fn is_squared(&self) -> bool {
        self.squared
    }

    /// The chain as written.
    pub fn steps(&self) -> &[ChainStep] {
        &self.steps
    }

    /// The same settings with another chain.
    pub fn with_steps(&self, steps: Vec<ChainStep>) -> Result<Self, String> {
        Hybrid::new(self.settings.clone(), steps)
    }

    /// The parameter descriptions of the settings.
    pub fn params(&self) -> &'static [ParamInfo] {
        HybridSettings::PARAMS
    }

    /// The value of a setting.
    pub fn get(&self, name: &str) -> Option<ParamValue> {
        self.settings.get(name)
    }

    /// Sets a setting, checking its shape and range.
    pub fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
        let mut settings = self.settings.clone();
        settings.set(name, value)?;
        *self =
            Hybrid::new(settings, std::mem::take(&mut self.steps)).expect("the chain was valid");
        Ok(())
    }

    fn slice(&self) -> Slice {
        Slice::new(self.settings.slice_w, self.settings.slice_rotation_deg)
    }

    /// The distance estimate at `p`, in a function of its own: the one call of
    /// [`Fractal::de`](super::Fractal::de) for a hybrid, which the engine's entry points
    /// (`packet::evaluation!`) go round, calling [`Hybrid::de_inline`] from entry points
    /// of their own. (Inlined into the entry point that holds every formula, the chain's
    /// dispatch made that one function too large to compile in reasonable time.)
    #[inline(never)]
    pub fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        self.de_inline(p, orbit)
    }

    /// The inside test in a function of its own (see [`Hybrid::de`]).
    #[inline(never)]
    pub fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        self.inside_inline(p)
    }

    /// The distance estimate at `p`, inlined into an entry point.
    #[inline(always)]
    pub fn de_inline<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        let (r2, dr, _) = self.run(p, orbit);
        let de = if !self.log {
            linear_de(r2, self.settings.de_shift, dr)
        } else if self.squared {
            log_de_squared(r2, dr)
        } else {
            log_de(r2, dr)
        };
        outside_floor(p, de, self.settings.bound)
    }

    /// Inside when p lies within the bound and its orbit stays within the escape radius
    /// for every iteration; inlined into an entry point.
    #[inline(always)]
    pub fn inside_inline<T: Real>(&self, p: V3<T>) -> T::Mask {
        let bound = T::splat(self.settings.bound * self.settings.bound);
        let alive = self.run(p, &mut ()).2;
        p.dot(p).le_where(bound, alive)
    }

    /// The radius of the sphere it is drawn within.
    pub fn bounding_radius(&self) -> f32 {
        self.settings.bound
    }

    /// Iterates the chain from `p`: |z|² and dr (|z′|² where squared) where the orbit
    /// escaped or ended, and the lanes that never escaped.
    #[inline(always)]
    fn run<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> (T, T, T::Mask) {
        let four = self.four_d;
        let q = if four {
            self.slice().point(p)
        } else {
            Quat::new(p.x, p.y, p.z, T::splat(0.0))
        };
        let bail2 = T::splat(self.settings.escape_radius * self.settings.escape_radius);
        let (mut z, mut dr) = (q, T::splat(1.0));
        let mut n2 = norm(z, four);
        let mut r2 = n2;
        let mut alive: T::Mask = all_lanes();
        for i in 1..=self.settings.iterations {
            let (next, next_dr) = self.pass(i, z, n2, dr, q);
            // As in the formulas: escaped lanes keep |z|² and dr, z iterates on.
            z = next;
            dr = T::select(alive, next_dr, dr);
            n2 = norm(z, four);
            r2 = T::select(alive, n2, r2);
            orbit.visit(z, alive);
            alive = n2.le_where(bail2, alive);
            if !alive.any() {
                break;
            }
        }
        (r2, dr, alive)
    }

    /// One iteration (number `i`) of the chain from `z`, with |z|² = `n2`, the point `q`.
    #[inline(always)]
    fn pass<T: Real>(&self, i: u32, mut z: Quat<T>, n2: T, mut dr: T, q: Quat<T>) -> (Quat<T>, T) {
        let four = self.four_d;
        // `n2` is |z|² until a step changes z; later steps that read it take it afresh.
        let mut fresh = true;
        for op in &self.ops {
            if !op.runs_in(i) {
                continue;
            }
            let add = match op.addition {
                Addition::Nothing => Add::Nothing,
                Addition::Constant(c) => Add::Constant(constant(c, four)),
                Addition::Point => Add::Point(q),
            };
            let n = if fresh || !op.step.reads_norm() {
                n2
            } else {
                norm(z, four)
            };
            fresh = false;
            (z, dr) = op.step.map(z, n, dr, add, four, self.squared);
        }
        (z, dr)
    }
}

/// `de`, but |p| − `bound` outside the sphere of radius `bound` where `de` is not
/// positive: so the estimate is positive outside the bound, and wherever the chain's own
/// estimate is (as every formula's is outside its bound), it is that estimate.
#[inline(always)]
fn outside_floor<T: Real>(p: V3<T>, de: T, bound: f32) -> T {
    let r2 = p.dot(p);
    let outside = T::splat(bound * bound).lt(r2);
    let floor = de.le_where(T::splat(0.0), outside);
    T::select(floor, r2.sqrt() - T::splat(bound), de)
}

/// |z|² in the chain's dimension.
#[inline(always)]
fn norm<T: Real>(z: Quat<T>, four: bool) -> T {
    if four { z.norm2() } else { norm3(z) }
}

/// The constant c of a 4D chain, or its first three coordinates.
#[inline(always)]
fn constant<T: Real>(c: [f32; 4], four: bool) -> Quat<T> {
    Quat::splat(if four { c } else { [c[0], c[1], c[2], 0.0] })
}

/// Refuses an empty or too long chain and bad repeats or iteration windows.
fn check_chain(steps: &[ChainStep]) -> Result<(), String> {
    if steps.is_empty() {
        return Err("step: a hybrid needs at least one step".into());
    }
    if steps.len() > MAX_STEPS {
        return Err(format!("step[{MAX_STEPS}]: at most {MAX_STEPS} steps"));
    }
    for (k, s) in steps.iter().enumerate() {
        if !(1..=MAX_REPEAT).contains(&s.repeat) {
            return Err(format!(
                "step[{k}].repeat: must be between 1 and {MAX_REPEAT}, got {}",
                s.repeat
            ));
        }
        if s.first < 1 {
            return Err(format!(
                "step[{k}].first: iterations count from 1, got {}",
                s.first
            ));
        }
        if s.last != 0 && s.last < s.first {
            return Err(format!(
                "step[{k}].last: must be 0 (to the end) or at least first ({}), got {}",
                s.first, s.last
            ));
        }
    }
    Ok(())
}

/// The chain as it runs: each step once per repeat, and an addition directly after a step
/// that can end with one, in the same iterations and each run once, done by that step. An
/// `add_point` step on its own is given the point as its addition.
fn compile(steps: &[ChainStep]) -> Vec<Op> {
    let mut ops: Vec<Op> = Vec::new();
    let mut previous: Option<&ChainStep> = None;
    for s in steps {
        if let (Some(p), Some(last)) = (previous, ops.last_mut())
            && s.step.is_addition()
            && last.addition == Addition::Nothing
            && p.step.takes_addition()
            && (p.repeat, p.first, p.last) == (1, s.first, s.last)
            && s.repeat == 1
        {
            last.addition = match &s.step {
                Step::AddC(a) => Addition::Constant(a.c),
                _ => Addition::Point,
            };
            previous = None;
            continue;
        }
        let addition = if matches!(s.step, Step::AddPoint(_)) {
            Addition::Point
        } else {
            Addition::Nothing
        };
        for _ in 0..s.repeat {
            ops.push(Op {
                step: s.step.clone(),
                first: s.first,
                last: s.last,
                addition,
            });
        }
        previous = Some(s);
    }
    ops
}
