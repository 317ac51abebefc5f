//! The interface every position (outer-loop) law implements, and a run-time choice among them.

use crate::attitude::AttitudeTrig;
use crate::baseline_lqr::LqrPosition;
use crate::baseline_pd::PdPosition;
use crate::command::PositionOutput;
use crate::design::Design;
use crate::error::DesignError;
use crate::ioc::InverseOptimal;
use crate::limits::Limits;
use crate::real::Real;
use crate::state::{Reference, State};
use crate::vehicle::Vehicle;
use nalgebra::Vector3;

/// An outer-loop law: from the measured state and the reference to thrust and reference
/// roll/pitch. It cannot fail; guards raise flags in the output instead.
pub trait PositionLaw<T: Real> {
    /// One evaluation. Inputs are finite and within [`Limits`] (the cascade guarantees it).
    /// `trig` is the attitude's trigonometry (`cos(phi) cos(theta)`, `sin/cos(psi)`), consistent
    /// with `state.attitude`: computed from the Euler angles ([`AttitudeTrig::from_euler`]) or
    /// read off an estimator's rotation ([`crate::EstimatedState`]). `integral` is
    /// `(int e_x, int e_y, int e_z)` [m s] from the cascade's integrator; laws without integral
    /// action ignore it.
    fn evaluate(
        &self,
        state: &State<T>,
        trig: &AttitudeTrig<T>,
        reference: &Reference<T>,
        integral: &Vector3<T>,
    ) -> PositionOutput<T>;
    /// [`PositionLaw::evaluate`] with the trigonometry computed from `state`'s Euler angles.
    #[inline]
    fn update(
        &self,
        state: &State<T>,
        reference: &Reference<T>,
        integral: &Vector3<T>,
    ) -> PositionOutput<T> {
        self.evaluate(
            state,
            &AttitudeTrig::from_euler(&state.attitude),
            reference,
            integral,
        )
    }
    /// Bounds on `|int e|` per axis [m s] if the law has integral action, else `None` (the
    /// cascade then does not integrate).
    fn integral_limit(&self) -> Option<Vector3<T>> {
        None
    }
    /// The vehicle the law was designed for.
    fn vehicle(&self) -> &Vehicle<T>;
    /// The limits the law enforces.
    fn limits(&self) -> &Limits<T>;
}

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
    /// The short name: `"ioc"`, `"lqr"` or `"pd"`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::InverseOptimal => "ioc",
            Self::Lqr => "lqr",
            Self::Pd => "pd",
            Self::LqrTilt => "lqr_tilt",
        }
    }

    /// Parses `"ioc"`, `"lqr"`, `"pd"` or `"lqr_tilt"`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "ioc" => Some(Self::InverseOptimal),
            "lqr" => Some(Self::Lqr),
            "pd" => Some(Self::Pd),
            "lqr_tilt" => Some(Self::LqrTilt),
            _ => None,
        }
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
        Ok(match kind {
            LawKind::InverseOptimal => Self::InverseOptimal(InverseOptimal::new(design.build()?)),
            LawKind::Lqr => Self::Lqr(LqrPosition::new(design)?),
            LawKind::LqrTilt => Self::Lqr(LqrPosition::tilt_compensated(design)?),
            LawKind::Pd => Self::Pd(PdPosition::new(
                design,
                crate::baseline_pd::PdGains::paper(),
            )?),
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
    #[inline]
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
