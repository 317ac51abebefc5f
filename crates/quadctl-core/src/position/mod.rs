//! The position (outer-loop) laws, one file each, and a run-time choice among them:
//!
//! | file | law |
//! |---|---|
//! | [`law`] (private; re-exported here) | the [`PositionLaw`] trait, [`PositionOutput`], feed-forward |
//! | [`ioc`] | the paper's inverse optimal law, (11)-(21), (30)-(44) |
//! | [`lqr`] | LQR on the hover linearisation (baseline of Figures 11-15) |
//! | [`pd`] | PD on the hover linearisation (baseline) |
//! | `hover` | the hover linearisation's small-angle map, shared by LQR and PD |
//!
//! The trait lives in `law.rs`, not here, so that the laws import it without importing the
//! dispatch below that imports them (no import circle).

pub(crate) mod hover;
pub mod ioc;
mod law;
pub mod lqr;
pub mod pd;

pub use law::{PositionLaw, PositionOutput};

use crate::attitude::AttitudeTrig;
use crate::design::Design;
use crate::error::DesignError;
use crate::limits::Limits;
use crate::real::Real;
use crate::state::{Reference, State};
use crate::vehicle::Vehicle;
use ioc::InverseOptimal;
use lqr::LqrPosition;
use nalgebra::Vector3;
use pd::PdPosition;

/// Which position law, by name (`"ioc" | "lqr" | "pd" | "lqr_tilt"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LawKind {
    /// The paper's inverse optimal law ([`InverseOptimal`]).
    InverseOptimal,
    /// LQR on the hover linearisation ([`LqrPosition`]).
    Lqr,
    /// PD on the hover linearisation ([`PdPosition`]).
    Pd,
    /// LQR on the hover linearisation with the thrust divided by `cos(phi) cos(theta)`
    /// ([`LqrPosition::tilt_compensated`]); not in the paper.
    LqrTilt,
}

impl LawKind {
    /// Every law with its short name: the one table [`LawKind::name`] and
    /// [`LawKind::from_name`] read (and the CLI and bindings through them).
    pub const NAMES: [(Self, &'static str); 4] = [
        (Self::InverseOptimal, "ioc"),
        (Self::Lqr, "lqr"),
        (Self::Pd, "pd"),
        (Self::LqrTilt, "lqr_tilt"),
    ];

    /// The short name: `"ioc"`, `"lqr"`, `"pd"` or `"lqr_tilt"`.
    pub const fn name(self) -> &'static str {
        let mut i = 0;
        while i < Self::NAMES.len() {
            if Self::NAMES[i].0 as u8 == self as u8 {
                return Self::NAMES[i].1;
            }
            i += 1;
        }
        "" // unreachable: every variant is in NAMES (tested)
    }

    /// Parses a short name of [`LawKind::NAMES`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::NAMES
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(kind, _)| *kind)
    }

    /// The paper's laws, in its order of comparison (Figures 11-15).
    pub const ALL: [Self; 3] = [Self::InverseOptimal, Self::Lqr, Self::Pd];

    /// The paper's laws and the tilt-compensated LQR, which shows what the inverse optimal law's
    /// tilt compensation alone is worth.
    pub const WITH_TILT_COMPENSATED_LQR: [Self; 4] =
        [Self::InverseOptimal, Self::Lqr, Self::Pd, Self::LqrTilt];
}

/// Any of the three laws behind one type, so a caller swaps them with one line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PositionController<T> {
    /// The paper's inverse optimal law.
    InverseOptimal(InverseOptimal<T>),
    /// LQR on the hover linearisation.
    Lqr(LqrPosition<T>),
    /// PD on the hover linearisation.
    Pd(PdPosition<T>),
}

impl<T: Real> PositionController<T> {
    /// Designs the chosen law from `design` (the PD law uses its documented default gains).
    pub fn from_design(kind: LawKind, design: &Design<T>) -> Result<Self, DesignError> {
        // One Riccati solve, whichever the law.
        let gains = design.build()?;
        Ok(match kind {
            LawKind::InverseOptimal => {
                Self::InverseOptimal(InverseOptimal::from_parts(design, gains))
            }
            LawKind::Lqr => Self::Lqr(LqrPosition::from_parts(design, gains)?),
            LawKind::LqrTilt => {
                Self::Lqr(LqrPosition::from_parts(design, gains)?.with_tilt_compensation())
            }
            LawKind::Pd => Self::Pd(PdPosition::from_parts(design, gains, pd::PdGains::paper())?),
        })
    }

    /// Which law this is.
    pub fn kind(&self) -> LawKind {
        match self {
            Self::InverseOptimal(_) => LawKind::InverseOptimal,
            Self::Lqr(l) if l.is_tilt_compensated() => LawKind::LqrTilt,
            Self::Lqr(_) => LawKind::Lqr,
            Self::Pd(_) => LawKind::Pd,
        }
    }
}

impl<T: Real> PositionLaw<T> for PositionController<T> {
    #[inline(always)]
    fn evaluate(
        &self,
        state: &State<T>,
        trig: &AttitudeTrig<T>,
        reference: &Reference<T>,
        integral: &Vector3<T>,
    ) -> PositionOutput<T> {
        match self {
            Self::InverseOptimal(l) => l.evaluate(state, trig, reference, integral),
            Self::Lqr(l) => l.evaluate(state, trig, reference, integral),
            Self::Pd(l) => l.evaluate(state, trig, reference, integral),
        }
    }
    fn integral_limit(&self) -> Option<Vector3<T>> {
        match self {
            Self::InverseOptimal(l) => l.integral_limit(),
            Self::Lqr(l) => l.integral_limit(),
            Self::Pd(l) => l.integral_limit(),
        }
    }
    fn vehicle(&self) -> &Vehicle<T> {
        match self {
            Self::InverseOptimal(l) => l.vehicle(),
            Self::Lqr(l) => l.vehicle(),
            Self::Pd(l) => l.vehicle(),
        }
    }
    fn limits(&self) -> &Limits<T> {
        match self {
            Self::InverseOptimal(l) => l.limits(),
            Self::Lqr(l) => l.limits(),
            Self::Pd(l) => l.limits(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every variant has one name, and the names parse back.
    #[test]
    fn names_round_trip() {
        for (kind, name) in LawKind::NAMES {
            assert_eq!(kind.name(), name);
            assert_eq!(LawKind::from_name(name), Some(kind));
        }
        for kind in LawKind::WITH_TILT_COMPENSATED_LQR {
            assert!(!kind.name().is_empty(), "{kind:?}");
        }
        assert_eq!(LawKind::from_name("IOC"), None);
    }
}
