//! Enumerations chosen by name on a command line, in a configuration file or from Python. The
//! library knows the names; front ends (clap, pyo3) list and parse them through [`Named`] instead
//! of deriving their own types here.

/// An enumeration with a fixed, documented set of kebab-case names.
pub trait Named: Copy + Sized + 'static {
    /// Every value, in the order front ends list them.
    const ALL: &'static [Self];
    /// What this kind of value is called in error messages ("scenario", "controller").
    const KIND: &'static str;
    /// The value's name.
    fn name(self) -> &'static str;
}

/// A name that is none of a [`Named`] type's values.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {kind} `{given}`: expected one of {expected}")]
pub struct UnknownName {
    /// What kind of value was asked for.
    pub kind: &'static str,
    /// The name given.
    pub given: String,
    /// The accepted names, comma-separated.
    pub expected: String,
}

/// The value of `T` called `name`.
pub fn parse_named<T: Named>(name: &str) -> Result<T, UnknownName> {
    T::ALL
        .iter()
        .copied()
        .find(|v| v.name() == name)
        .ok_or_else(|| UnknownName {
            kind: T::KIND,
            given: name.to_string(),
            expected: T::ALL
                .iter()
                .map(|v| v.name())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// Implements [`Named`], `FromStr` and `Display` for a fieldless enum from its (variant, name) list.
#[macro_export]
macro_rules! named_enum {
    ($ty:ident, $kind:literal, { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $crate::named::Named for $ty {
            const ALL: &'static [Self] = &[$($ty::$variant),+];
            const KIND: &'static str = $kind;
            fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }
        impl ::core::str::FromStr for $ty {
            type Err = $crate::named::UnknownName;
            fn from_str(s: &str) -> ::core::result::Result<Self, Self::Err> {
                $crate::named::parse_named(s)
            }
        }
        impl ::core::fmt::Display for $ty {
            fn fmt(&self, f: &mut ::core::fmt::Formatter<'_>) -> ::core::fmt::Result {
                f.write_str($crate::named::Named::name(*self))
            }
        }
    };
}
