//! Combinations of fractals — union (the seed's "mix of two Julia sets", by the minimum of
//! their distances), intersection (the maximum) and difference (the first member without
//! the others: max(d₀, −d₁, …)) — each member placed by its own transform.
//!
//! A member's transform maps its own space into the world: p_world = offset + R·(s·p),
//! with R from Euler angles (x, then y, then z) and s a uniform scale; its distance in the
//! world is s·de(p_object). Min and max of lower bounds are lower bounds; the difference
//! needs the subtracted members' inside distances, so only exact-DE members may be
//! subtracted.

use super::{DeKind, Fractal, Orbit};
use crate::lane::{Real, V3};
use crate::rotation::Rotation;

/// How members combine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Operation {
    /// Points in any member.
    Union,
    /// Points in every member.
    Intersection,
    /// Points in the first member and in none of the others.
    Difference,
}

impl Operation {
    /// Every operation with its scene-file tag and a line for listings.
    pub const ALL: [(Operation, &'static str, &'static str); 3] = [
        (
            Operation::Union,
            "union",
            "Union of member fractals, each with its own transform (the seed's mix)",
        ),
        (
            Operation::Intersection,
            "intersection",
            "Intersection of member fractals, each with its own transform",
        ),
        (
            Operation::Difference,
            "difference",
            "The first member minus the others (exact-DE members only)",
        ),
    ];

    /// The operation with this scene-file tag.
    pub fn from_tag(tag: &str) -> Option<Self> {
        Self::ALL
            .iter()
            .find(|(_, t, _)| *t == tag)
            .map(|(op, _, _)| *op)
    }

    /// The scene-file tag.
    pub fn tag(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(op, _, _)| *op == self)
            .map(|(_, t, _)| *t)
            .expect("listed")
    }
}

/// Where a member sits: p_world = offset + R(rotation_deg)·(scale·p_object).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Translation in scene units.
    pub offset: [f32; 3],
    /// Euler angles in degrees, applied about x, then y, then z.
    pub rotation_deg: [f32; 3],
    /// Uniform scale.
    pub scale: f32,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            offset: [0.0; 3],
            rotation_deg: [0.0; 3],
            scale: 1.0,
        }
    }
}

/// One member of a combination.
#[derive(Clone, Debug, PartialEq)]
pub struct Member {
    fractal: Fractal,
    transform: Transform,
    /// R⁻¹, prepared once; `None` for no rotation.
    object_from_world: Option<Rotation>,
}

impl Member {
    /// `fractal` placed by `transform`.
    pub fn new(fractal: Fractal, transform: Transform) -> Self {
        let object_from_world =
            Rotation::from_euler_deg(transform.rotation_deg).map(|r| r.inverse());
        Member {
            fractal,
            transform,
            object_from_world,
        }
    }
    /// The member's fractal.
    pub fn fractal(&self) -> &Fractal {
        &self.fractal
    }
    /// The member's placement.
    pub fn transform(&self) -> &Transform {
        &self.transform
    }

    #[inline(always)]
    fn to_object<T: Real>(&self, p: V3<T>) -> V3<T> {
        let o = self.transform.offset;
        let q = p - V3::new(T::splat(o[0]), T::splat(o[1]), T::splat(o[2]));
        let q = match &self.object_from_world {
            Some(r) => r.apply(q),
            None => q,
        };
        q * T::splat(1.0 / self.transform.scale)
    }

    /// Inlined into the combination's evaluation, itself inlined into the engine's entry
    /// points, so the member's placement runs in their instructions; the member itself goes
    /// through [`Orbit::member_de`], which ends the recursion `Fractal::de` →
    /// `Combination::de` → member.
    #[inline(always)]
    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        T::splat(self.transform.scale) * orbit.member_de(&self.fractal, self.to_object(p))
    }

    #[inline]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        self.fractal.inside(self.to_object(p))
    }

    fn bounding_radius(&self) -> f32 {
        let o = self.transform.offset;
        let d = (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]).sqrt();
        d + self.transform.scale * self.fractal.bounding_radius()
    }
}

/// A member's distance estimate, in a function of its own (see [`Orbit::member_de`]).
#[inline(never)]
pub(crate) fn de_out_of_line<T: Real, O: Orbit<T>>(f: &Fractal, p: V3<T>, orbit: &mut O) -> T {
    f.de(p, orbit)
}

/// Members combined by an operation.
#[derive(Clone, Debug, PartialEq)]
pub struct Combination {
    op: Operation,
    members: Vec<Member>,
}

/// Most members in one combination.
pub const MAX_MEMBERS: usize = 16;

impl Combination {
    /// Combines `members` by `op`; refuses an empty list, more than [`MAX_MEMBERS`], plane
    /// formulas, and subtracted members whose DE is not exact.
    pub fn new(op: Operation, members: Vec<Member>) -> Result<Self, String> {
        if members.is_empty() || (op == Operation::Difference && members.len() < 2) {
            let least = if op == Operation::Difference {
                "two members"
            } else {
                "one member"
            };
            return Err(format!(
                "{} needs at least {least} (`[[fractal.member]]` tables)",
                op.tag()
            ));
        }
        if members.len() > MAX_MEMBERS {
            return Err(format!(
                "at most {MAX_MEMBERS} members, got {}",
                members.len()
            ));
        }
        for (i, m) in members.iter().enumerate() {
            if m.fractal.plane().is_some() {
                return Err(format!(
                    "member {i}: `{}` lives on the complex plane and cannot be combined",
                    m.fractal.tag()
                ));
            }
            if op == Operation::Difference && i > 0 && m.fractal.de_kind() != DeKind::Exact {
                return Err(format!(
                    "member {i}: only members with an exact DE can be subtracted (`{}` gives a lower bound)",
                    m.fractal.tag()
                ));
            }
        }
        Ok(Combination { op, members })
    }

    /// The operation.
    pub fn operation(&self) -> Operation {
        self.op
    }

    /// The members, in order.
    pub fn members(&self) -> &[Member] {
        &self.members
    }

    /// The preset of each operation: the seed's mix of two Julia sets for the union, a
    /// Julia set cut by a sphere for the others.
    pub fn preset(op: Operation) -> Self {
        let julia = |c: [f32; 4]| {
            Fractal::QuatJulia(super::quat_julia::QuatJulia {
                c,
                ..Default::default()
            })
        };
        let sphere = |radius| Fractal::Sphere(super::sphere::Sphere { radius });
        let at = |offset: [f32; 3]| Transform {
            offset,
            ..Default::default()
        };
        let members = match op {
            Operation::Union => vec![
                Member::new(julia([-0.2, 0.6, 0.2, 0.2]), at([-0.75, 0.0, 0.0])),
                Member::new(julia([-0.291, -0.399, 0.339, 0.437]), at([0.75, 0.0, 0.0])),
            ],
            Operation::Intersection => vec![
                Member::new(julia([-0.2, 0.6, 0.2, 0.2]), Transform::default()),
                Member::new(sphere(1.0), at([0.4, 0.3, 0.5])),
            ],
            Operation::Difference => vec![
                Member::new(julia([-0.2, 0.6, 0.2, 0.2]), Transform::default()),
                Member::new(sphere(0.8), at([0.6, 0.5, 0.8])),
            ],
        };
        Combination::new(op, members).expect("presets are valid")
    }

    /// The combined distance estimate; every member reports its orbit to `orbit`.
    #[inline(always)]
    pub fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        // A loop, not a fold: a fold's closure is a function the entry points need not
        // inline, and outside them the members' placement would run without their
        // instructions.
        let mut members = self.members.iter();
        let mut acc = members
            .next()
            .expect("a combination has members")
            .de(p, orbit);
        for m in members {
            let d = m.de(p, orbit);
            acc = match self.op {
                Operation::Union => acc.min(d),
                Operation::Intersection => acc.max(d),
                Operation::Difference => acc.max(-d),
            };
        }
        acc
    }

    /// The combined inside test.
    #[inline]
    pub fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        let mut members = self.members.iter();
        let first = members.next().expect("a combination has members").inside(p);
        members.fold(first, |acc, m| {
            let inside = m.inside(p);
            match self.op {
                Operation::Union => acc | inside,
                Operation::Intersection => acc & inside,
                Operation::Difference => acc & !inside,
            }
        })
    }

    /// A sphere containing the combined surface.
    pub fn bounding_radius(&self) -> f32 {
        let radii = self.members.iter().map(Member::bounding_radius);
        match self.op {
            Operation::Union => radii.fold(0.0, f32::max),
            Operation::Intersection => radii.fold(f32::INFINITY, f32::min),
            Operation::Difference => self.members[0].bounding_radius(),
        }
    }

    /// Exact only if every member is exact and the operation is the union (min and max of
    /// exact distances are bounds, not always exact).
    pub fn de_kind(&self) -> DeKind {
        DeKind::LowerBound
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn at(p: Vec3) -> V3<f32> {
        V3::splat(p)
    }

    #[test]
    fn union_de_is_the_minimum_of_the_members() {
        let u = Combination::preset(Operation::Union);
        for p in [
            Vec3::new(0.1, 0.2, 0.3),
            Vec3::new(-2.0, 1.0, 0.5),
            Vec3::new(1.5, -0.4, 0.9),
        ] {
            let d: Vec<f32> = u.members().iter().map(|m| m.de(at(p), &mut ())).collect();
            assert_eq!(u.de(at(p), &mut ()), d[0].min(d[1]));
        }
    }

    #[test]
    fn a_member_is_placed_by_its_transform_with_its_de_scaled() {
        let sphere = Fractal::Sphere(super::super::sphere::Sphere { radius: 1.0 });
        let t = Transform {
            offset: [2.0, 0.0, 0.0],
            rotation_deg: [0.0, 90.0, 0.0],
            scale: 0.5,
        };
        let c = Combination::new(Operation::Union, vec![Member::new(sphere, t)]).unwrap();
        // A sphere of radius 0.5 about (2, 0, 0): exact distances.
        assert!((c.de(at(Vec3::new(2.0, 0.0, 3.0)), &mut ()) - 2.5).abs() < 1e-5);
        assert!((c.de(at(Vec3::new(2.0, 0.0, 0.0)), &mut ()) + 0.5).abs() < 1e-5);
        assert!(c.inside(at(Vec3::new(2.3, 0.0, 0.0))) && !c.inside(at(Vec3::new(2.6, 0.0, 0.0))));
        assert!((c.bounding_radius() - 2.5).abs() < 1e-3);
    }

    #[test]
    fn difference_removes_the_subtracted_members() {
        let d = Combination::preset(Operation::Difference);
        let centre = Vec3::new(0.6, 0.5, 0.8);
        assert!(!d.inside(at(centre)), "the sphere's centre is cut away");
        assert!(d.de(at(centre), &mut ()) >= 0.79);
    }

    #[test]
    fn bad_combinations_are_refused() {
        let julia = Fractal::default();
        let one = vec![Member::new(julia.clone(), Transform::default())];
        assert!(Combination::new(Operation::Difference, one.clone()).is_err());
        let two = vec![one[0].clone(), one[0].clone()];
        let e = Combination::new(Operation::Difference, two).unwrap_err();
        assert!(e.contains("exact DE"), "{e}");
        let plane = vec![Member::new(
            Fractal::from_tag("mandelbrot2d").unwrap(),
            Transform::default(),
        )];
        assert!(Combination::new(Operation::Union, plane).is_err());
        assert!(Combination::new(Operation::Union, vec![]).is_err());
    }
}
