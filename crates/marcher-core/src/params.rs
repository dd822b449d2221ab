//! Parameter metadata: every formula describes its parameters once (name, doc line, kind,
//! range, default), and the scene files, `marcher list`, the viewer's panel and the Python
//! dicts are all generated from that description.

use core::fmt;

/// The shape of a parameter's value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamKind {
    /// A real number.
    Float,
    /// A whole number.
    Int,
    /// A switch.
    Bool,
    /// A fixed-length array of real numbers.
    Vector(usize),
}

impl fmt::Display for ParamKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamKind::Float => write!(f, "a number"),
            ParamKind::Int => write!(f, "a whole number"),
            ParamKind::Bool => write!(f, "true or false"),
            ParamKind::Vector(n) => write!(f, "an array of {n} numbers"),
        }
    }
}

/// The description of one parameter.
#[derive(Clone, Copy, Debug)]
pub struct ParamInfo {
    /// The key in scene files.
    pub name: &'static str,
    /// Its documentation: meaning, unit, useful range.
    pub doc: &'static str,
    /// Its value's shape.
    pub kind: ParamKind,
    /// Smallest allowed value (per element for vectors).
    pub min: f64,
    /// Largest allowed value (per element for vectors).
    pub max: f64,
}

impl ParamInfo {
    /// The first sentence-line of the documentation, for tooltips and listings.
    pub fn summary(&self) -> &'static str {
        self.doc
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty())
            .unwrap_or("")
    }
}

/// A parameter value as read from a file or a dict, before it is typed.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// A real number.
    Float(f64),
    /// A whole number.
    Int(i64),
    /// A switch.
    Bool(bool),
    /// An array of numbers.
    Vector(Vec<f64>),
}

impl ParamValue {
    fn as_f64(&self) -> Option<f64> {
        match *self {
            ParamValue::Float(v) => Some(v),
            ParamValue::Int(v) => Some(v as f64),
            _ => None,
        }
    }
}

/// Why a parameter value was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamError {
    /// The formula has no parameter of that name.
    Unknown {
        /// The names it does have.
        expected: Vec<&'static str>,
    },
    /// The value has the wrong shape.
    Kind(ParamKind),
    /// The value lies outside the parameter's range.
    Range {
        /// Smallest allowed value.
        min: f64,
        /// Largest allowed value.
        max: f64,
        /// What was given (the offending element for vectors).
        got: f64,
    },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::Unknown { expected } if expected.is_empty() => {
                write!(f, "unknown field: this type has no parameters of its own")
            }
            ParamError::Unknown { expected } => {
                write!(f, "unknown field, expected one of: {}", expected.join(", "))
            }
            ParamError::Kind(kind) => write!(f, "expected {kind}"),
            ParamError::Range { min, max, got } => {
                write!(f, "must be between {min} and {max}, got {got}")
            }
        }
    }
}

/// An f32 as the f64 with the same shortest decimal form, so files show `0.6`, not
/// `0.6000000238418579`, and reading it back gives the same f32.
pub fn f32_to_f64_shortest(v: f32) -> f64 {
    format!("{v}").parse().unwrap_or(v as f64)
}

/// A Rust type a parameter can have.
pub trait ParamType: Sized {
    /// The shape of its values.
    const KIND: ParamKind;
    /// The value as untyped data.
    fn to_value(&self) -> ParamValue;
    /// The typed value, if `v` has the right shape and lies in `[min, max]`.
    fn from_value(v: &ParamValue, min: f64, max: f64) -> Result<Self, ParamError>;
}

fn check_range(x: f64, min: f64, max: f64) -> Result<f64, ParamError> {
    if x.is_finite() && x >= min && x <= max {
        Ok(x)
    } else {
        Err(ParamError::Range { min, max, got: x })
    }
}

impl ParamType for f32 {
    const KIND: ParamKind = ParamKind::Float;
    fn to_value(&self) -> ParamValue {
        ParamValue::Float(f32_to_f64_shortest(*self))
    }
    fn from_value(v: &ParamValue, min: f64, max: f64) -> Result<Self, ParamError> {
        let x = v.as_f64().ok_or(ParamError::Kind(Self::KIND))?;
        Ok(check_range(x, min, max)? as f32)
    }
}

impl ParamType for u32 {
    const KIND: ParamKind = ParamKind::Int;
    fn to_value(&self) -> ParamValue {
        ParamValue::Int(*self as i64)
    }
    fn from_value(v: &ParamValue, min: f64, max: f64) -> Result<Self, ParamError> {
        match *v {
            ParamValue::Int(i) => Ok(check_range(i as f64, min, max)? as u32),
            _ => Err(ParamError::Kind(Self::KIND)),
        }
    }
}

impl ParamType for bool {
    const KIND: ParamKind = ParamKind::Bool;
    fn to_value(&self) -> ParamValue {
        ParamValue::Bool(*self)
    }
    fn from_value(v: &ParamValue, _: f64, _: f64) -> Result<Self, ParamError> {
        match *v {
            ParamValue::Bool(b) => Ok(b),
            _ => Err(ParamError::Kind(Self::KIND)),
        }
    }
}

impl<const N: usize> ParamType for [f32; N] {
    const KIND: ParamKind = ParamKind::Vector(N);
    fn to_value(&self) -> ParamValue {
        ParamValue::Vector(self.iter().map(|&x| f32_to_f64_shortest(x)).collect())
    }
    fn from_value(v: &ParamValue, min: f64, max: f64) -> Result<Self, ParamError> {
        match v {
            ParamValue::Vector(xs) if xs.len() == N => {
                let mut out = [0.0f32; N];
                for (o, &x) in out.iter_mut().zip(xs) {
                    *o = check_range(x, min, max)? as f32;
                }
                Ok(out)
            }
            _ => Err(ParamError::Kind(Self::KIND)),
        }
    }
}

/// Named, typed, ranged access to a parameter set.
pub trait Params {
    /// Every parameter, in declaration order.
    const PARAMS: &'static [ParamInfo];
    /// The value of parameter `name`, if there is one.
    fn get(&self, name: &str) -> Option<ParamValue>;
    /// Sets parameter `name`, checking its shape and range.
    fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError>;
}

/// Declares a formula's parameter struct with its defaults, documentation and ranges, and
/// implements [`Params`] for it — the single place a parameter is described.
///
/// ```
/// marcher_core::formula_params! {
///     /// Parameters of an example.
///     pub struct Example {
///         /// Radius in scene units.
///         radius: f32 = 1.0, range(0.0, 10.0);
///     }
/// }
/// assert_eq!(Example::default().radius, 1.0);
/// ```
#[macro_export]
macro_rules! formula_params {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $(
                $(#[doc = $doc:literal])*
                $field:ident : $ty:ty = $default:expr, range($min:expr, $max:expr);
            )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq)]
        pub struct $name {
            $( $(#[doc = $doc])* pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $default, )* }
            }
        }

        impl $crate::params::Params for $name {
            const PARAMS: &'static [$crate::params::ParamInfo] = &[
                $( $crate::params::ParamInfo {
                    name: stringify!($field),
                    doc: concat!($($doc, "\n",)*),
                    kind: <$ty as $crate::params::ParamType>::KIND,
                    min: $min as f64,
                    max: $max as f64,
                }, )*
            ];

            fn get(&self, name: &str) -> Option<$crate::params::ParamValue> {
                match name {
                    $( stringify!($field) =>
                        Some($crate::params::ParamType::to_value(&self.$field)), )*
                    _ => None,
                }
            }

            fn set(
                &mut self,
                name: &str,
                value: &$crate::params::ParamValue,
            ) -> Result<(), $crate::params::ParamError> {
                // Unread where the struct has no fields (a parameterless hybrid step).
                let _ = value;
                match name {
                    $( stringify!($field) => {
                        self.$field = <$ty as $crate::params::ParamType>::from_value(
                            value, $min as f64, $max as f64)?;
                        Ok(())
                    } )*
                    _ => Err($crate::params::ParamError::Unknown {
                        expected: vec![$( stringify!($field) ),*],
                    }),
                }
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    formula_params! {
        /// Test parameters.
        pub struct Demo {
            /// A radius.
            /// Second line.
            radius: f32 = 1.5, range(0.0, 10.0);
            /// Count.
            count: u32 = 3, range(1, 100);
            /// A vector.
            c: [f32; 2] = [0.5, -0.5], range(-2.0, 2.0);
        }
    }

    #[test]
    fn metadata_describes_every_field_in_order() {
        let names: Vec<_> = Demo::PARAMS.iter().map(|p| p.name).collect();
        assert_eq!(names, ["radius", "count", "c"]);
        assert_eq!(Demo::PARAMS[0].summary(), "A radius.");
        assert_eq!(Demo::PARAMS[2].kind, ParamKind::Vector(2));
    }

    #[test]
    fn set_checks_shape_and_range_and_get_round_trips() {
        let mut d = Demo::default();
        d.set("radius", &ParamValue::Int(2)).unwrap();
        assert_eq!(d.radius, 2.0);
        assert_eq!(d.get("c"), Some(ParamValue::Vector(vec![0.5, -0.5])));
        assert!(matches!(
            d.set("count", &ParamValue::Int(0)),
            Err(ParamError::Range { .. })
        ));
        assert!(matches!(
            d.set("count", &ParamValue::Float(2.5)),
            Err(ParamError::Kind(_))
        ));
        assert!(matches!(
            d.set("c", &ParamValue::Vector(vec![1.0])),
            Err(ParamError::Kind(_))
        ));
        assert!(matches!(
            d.set("nope", &ParamValue::Int(1)),
            Err(ParamError::Unknown { .. })
        ));
        assert!(matches!(
            d.set("radius", &ParamValue::Float(f64::NAN)),
            Err(ParamError::Range { .. })
        ));
        assert_eq!(d.radius, 2.0, "a refused value leaves the old one");
    }

    #[test]
    fn f32_values_keep_their_short_decimal_form() {
        assert_eq!(0.6f32.to_value(), ParamValue::Float(0.6));
    }
}
