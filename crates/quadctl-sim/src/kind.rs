//! Enums chosen by name (the scenario, the plant model, the integrator): `named_kind!` makes the
//! enum, `ALL`, `NAMES`, `name` and `from_name` from one list of variants and names, which the
//! CLI's value parsers ([`Kind::NAMES`]) and the Python bindings read too.

/// An enum chosen by name, with its one table of names.
pub trait Kind: Sized + Copy + 'static {
    /// Every name, in variant order (for a CLI's possible values, a binding's error message).
    const NAMES: &'static [&'static str];
    /// The short name.
    fn name(self) -> &'static str;
    /// The variant named `name` (exactly, lower case), if any.
    fn from_name(name: &str) -> Option<Self>;
}

/// `pub enum $E { $V = "name", ... }` with `ALL`, `NAMES`, `name`, `from_name` and [`Kind`].
macro_rules! named_kind {
    (
        $(#[$m:meta])*
        pub enum $E:ident { $( $(#[$vm:meta])* $V:ident = $n:literal, )* }
    ) => {
        $(#[$m])*
        pub enum $E { $( $(#[$vm])* $V, )* }

        impl $E {
            /// Every variant, in order.
            pub const ALL: [Self; [$($n),*].len()] = [$(Self::$V),*];
            /// Every name, in variant order.
            pub const NAMES: [&'static str; [$($n),*].len()] = [$($n),*];

            /// The short name.
            pub const fn name(self) -> &'static str {
                match self { $(Self::$V => $n,)* }
            }

            /// The variant named `name` (exactly), if any.
            pub fn from_name(name: &str) -> Option<Self> {
                match name { $($n => Some(Self::$V),)* _ => None }
            }
        }

        impl $crate::kind::Kind for $E {
            const NAMES: &'static [&'static str] = &Self::NAMES;
            fn name(self) -> &'static str { Self::name(self) }
            fn from_name(name: &str) -> Option<Self> { Self::from_name(name) }
        }
    };
}

pub(crate) use named_kind;
