//! The model/integrator split: a model supplies the derivative ([`Dynamics`]), an integrator
//! ([`Rk4`], [`Euler`]) advances a state by one step `dt` with a public [`Integrator::step`], so a
//! controller sits in the loop tick by tick. Integrators own their scratch space and never
//! allocate; they do not own the loop, the time or the state.

/// A state that can be advanced along a rate: `x + h * rate`. The rate (derivative) has the same
/// shape as the state; `Default` is the zero element.
pub trait StateVector: Copy + Default {
    /// `self + h * rate`.
    fn add_scaled(&self, rate: &Self, h: f64) -> Self;
}

/// Implements [`StateVector`] for a struct of vector fields, field by field:
/// `x.f + h * rate.f` for each listed field `f` (every field must be listed).
macro_rules! impl_state_vector {
    ($ty:ty { $($field:ident),+ $(,)? }) => {
        impl $crate::integrator::StateVector for $ty {
            #[inline]
            fn add_scaled(&self, rate: &Self, h: f64) -> Self {
                Self {
                    $($field: self.$field + rate.$field * h,)+
                }
            }
        }
    };
}
pub(crate) use impl_state_vector;

/// A continuous-time model `dx/dt = f(t, x, u)` with the input `u` held over a step.
pub trait Dynamics {
    /// The state (and derivative) type.
    type State: StateVector;
    /// The input, held constant over a step (zero-order hold).
    type Input;
    /// The derivative `f(t, x, u)`.
    fn derivative(&self, t: f64, x: &Self::State, u: &Self::Input) -> Self::State;
}

/// A one-step explicit integrator.
pub trait Integrator<X: StateVector> {
    /// Advances `x` from `t` to `t + dt` under the held input `u`.
    fn step<D: Dynamics<State = X>>(&mut self, model: &D, t: f64, x: &mut X, u: &D::Input, dt: f64);
    /// The global order of accuracy (error `O(dt^order)`).
    fn order(&self) -> u32;
}

/// The classical fourth-order Runge-Kutta method (the default):
///
/// ```text
/// k1 = f(t, x)
/// k2 = f(t + h/2, x + h/2 k1)
/// k3 = f(t + h/2, x + h/2 k2)
/// k4 = f(t + h, x + h k3)
/// x(t + h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
/// ```
#[derive(Debug, Clone, Copy, Default)]
pub struct Rk4<X> {
    k1: X,
    k2: X,
    k3: X,
    k4: X,
}

impl<X: StateVector> Rk4<X> {
    /// An integrator with zeroed scratch.
    pub fn new() -> Self {
        Self {
            k1: X::default(),
            k2: X::default(),
            k3: X::default(),
            k4: X::default(),
        }
    }
}

impl<X: StateVector> Integrator<X> for Rk4<X> {
    #[inline]
    fn step<D: Dynamics<State = X>>(
        &mut self,
        model: &D,
        t: f64,
        x: &mut X,
        u: &D::Input,
        dt: f64,
    ) {
        let half = 0.5 * dt;
        self.k1 = model.derivative(t, x, u);
        self.k2 = model.derivative(t + half, &x.add_scaled(&self.k1, half), u);
        self.k3 = model.derivative(t + half, &x.add_scaled(&self.k2, half), u);
        self.k4 = model.derivative(t + dt, &x.add_scaled(&self.k3, dt), u);
        let sixth = dt / 6.0;
        let third = dt / 3.0;
        *x = x
            .add_scaled(&self.k1, sixth)
            .add_scaled(&self.k2, third)
            .add_scaled(&self.k3, third)
            .add_scaled(&self.k4, sixth);
    }

    fn order(&self) -> u32 {
        4
    }
}

/// The explicit (forward) Euler method, first order: `x(t + h) = x + h f(t, x)`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Euler<X> {
    k: X,
}

impl<X: StateVector> Euler<X> {
    /// An integrator with zeroed scratch.
    pub fn new() -> Self {
        Self { k: X::default() }
    }
}

impl<X: StateVector> Integrator<X> for Euler<X> {
    #[inline]
    fn step<D: Dynamics<State = X>>(
        &mut self,
        model: &D,
        t: f64,
        x: &mut X,
        u: &D::Input,
        dt: f64,
    ) {
        self.k = model.derivative(t, x, u);
        *x = x.add_scaled(&self.k, dt);
    }

    fn order(&self) -> u32 {
        1
    }
}

crate::kind::named_kind! {
    /// Which integrator a run uses, by name (`"rk4" | "euler"`).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
    pub enum IntegratorKind {
        /// [`Rk4`], the default.
        #[default]
        Rk4 = "rk4",
        /// [`Euler`].
        Euler = "euler",
    }
}

impl StateVector for f64 {
    #[inline]
    fn add_scaled(&self, rate: &Self, h: f64) -> Self {
        self + h * rate
    }
}

impl<const N: usize> StateVector for [f64; N]
where
    [f64; N]: Default,
{
    #[inline]
    fn add_scaled(&self, rate: &Self, h: f64) -> Self {
        let mut out = *self;
        for (o, r) in out.iter_mut().zip(rate) {
            *o += h * r;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The harmonic oscillator `x'' = -w^2 x` as `[x, x']`, with the known solution
    /// `x = cos(w t)`, `x' = -w sin(w t)` from `[1, 0]`.
    struct Oscillator {
        w: f64,
    }

    impl Dynamics for Oscillator {
        type State = [f64; 2];
        type Input = ();
        fn derivative(&self, _t: f64, x: &[f64; 2], _u: &()) -> [f64; 2] {
            [x[1], -self.w * self.w * x[0]]
        }
    }

    /// `x' = cos(t)` with solution `x = sin(t)`: exercises the stage times.
    struct TimeDriven;

    impl Dynamics for TimeDriven {
        type State = f64;
        type Input = ();
        fn derivative(&self, t: f64, _x: &f64, _u: &()) -> f64 {
            t.cos()
        }
    }

    fn error_at<I: Integrator<[f64; 2]>>(mut integ: I, steps: usize, t_end: f64) -> f64 {
        let model = Oscillator { w: 2.0 };
        let dt = t_end / steps as f64;
        let mut x = [1.0, 0.0];
        for k in 0..steps {
            integ.step(&model, k as f64 * dt, &mut x, &(), dt);
        }
        let want = [(2.0 * t_end).cos(), -2.0 * (2.0 * t_end).sin()];
        ((x[0] - want[0]).powi(2) + (x[1] - want[1]).powi(2)).sqrt()
    }

    /// The observed order `log2(e(h) / e(h/2))` must be within this of the theoretical order
    /// (the asymptotic regime is reached at these step sizes; the pre-asymptotic deviation is
    /// below 0.05 for both methods).
    const ORDER_TOL: f64 = 0.1;

    /// Asserts that `integ` shows `order` over the step counts `steps` (each doubling the last).
    fn assert_order<I: Integrator<[f64; 2]> + Clone>(integ: I, order: u32, steps: &[usize]) {
        let e: Vec<f64> = steps
            .iter()
            .map(|&n| error_at(integ.clone(), n, 5.0))
            .collect();
        for pair in e.windows(2) {
            let observed = (pair[0] / pair[1]).log2();
            assert!(
                (observed - f64::from(order)).abs() < ORDER_TOL,
                "observed order {observed}, errors {e:?}"
            );
        }
        assert_eq!(integ.order(), order);
    }

    #[test]
    fn rk4_is_fourth_order() {
        assert_order(Rk4::new(), 4, &[50, 100, 200, 400]);
    }

    #[test]
    fn euler_is_first_order() {
        assert_order(Euler::new(), 1, &[4000, 8000, 16000]);
    }

    /// RK4 on a purely time-driven `x' = cos t` is Simpson's rule: error `h^4 / 2880 |f''''|`
    /// per unit time. With `h = 0.1` over `[0, 2]` that is below `2 * 1e-4 / 2880 = 7e-8`.
    #[test]
    fn rk4_uses_stage_times() {
        const SIMPSON_BOUND: f64 = 7e-8;
        let mut integ = Rk4::new();
        let mut x = 0.0;
        let dt = 0.1;
        for k in 0..20 {
            integ.step(&TimeDriven, k as f64 * dt, &mut x, &(), dt);
        }
        assert!((x - 2.0f64.sin()).abs() < SIMPSON_BOUND, "x = {x}");
    }

    #[test]
    fn names_round_trip() {
        for k in [IntegratorKind::Rk4, IntegratorKind::Euler] {
            assert_eq!(IntegratorKind::from_name(k.name()), Some(k));
        }
        assert_eq!(IntegratorKind::from_name("rk45"), None);
        assert_eq!(IntegratorKind::default(), IntegratorKind::Rk4);
    }
}
