//! `State`, `Reference`, `Command`, the flag names and the cascade `Controller` (position law ->
//! reference attitude -> attitude PID -> mixer), one tick per `step`, or many per `step_batch`.

use crate::convert::{Conv, Name, Obj, Real, V, matrix, real, rows, string, unknown, vector};
use crate::design::{AttitudePidConfig, Design, PdGains};
use crate::errors::{design, invalid, invalid_type};
use crate::vehicle::Vehicle;
use nalgebra::{Matrix3, Quaternion, Vector3};
use numpy::prelude::*;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use quadctl_core::baseline_pd::PdPosition;
use quadctl_core::pid::{AttitudePidConfig as CoreAttitude, AttitudeSpec};
use quadctl_core::{
    Command as CoreCommand, Controller as CoreController, Design as CoreDesign, Flags, LawKind,
    PdGains as CorePd, PositionController, Reference as CoreReference, State as CoreState,
};

/// Every flag bit by its Python name: `quadctl_core::Flags::NAMED` (the one table) in upper
/// case, in bit order.
pub(crate) fn flag_table() -> impl Iterator<Item = (String, u32)> {
    Flags::NAMED
        .iter()
        .map(|(name, f)| (name.to_uppercase(), f.0))
}

/// The names of the bits set in `flags`, in bit order.
fn names_of(flags: u32) -> Vec<String> {
    flag_table()
        .filter(|(_, f)| flags & f != 0)
        .map(|(n, _)| n)
        .collect()
}

/// Names of the flags set in `flags` (an int, e.g. `Command.flags`), in bit order.
#[pyfunction]
pub(crate) fn flag_names(flags: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    let v: i64 = flags
        .extract()
        .map_err(|_| invalid_type("flags: expected an int (a bit set of quadctl.FLAGS)"))?;
    let v =
        u32::try_from(v).map_err(|_| invalid(format!("flags = {v}: must be in 0..=4294967295")))?;
    Ok(names_of(v))
}

/// Flags as their bit set (an int; a uint32 array when stacked).
struct FlagBits;
impl Conv<Flags> for FlagBits {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<Flags> {
        Ok(Flags(crate::convert::u64_arg(o, name)? as u32))
    }
    fn show<'py>(py: Python<'py>, v: &Flags) -> PyResult<Bound<'py, PyAny>> {
        Ok(v.0.into_pyobject(py)?.into_any())
    }
    fn stack<'py>(py: Python<'py>, v: Vec<Flags>) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(Some(
            numpy::PyArray1::from_vec(py, v.into_iter().map(|f| f.0).collect()).into_any(),
        ))
    }
}

/// Flags as the list of their names.
struct FlagNames;
impl Conv<Flags> for FlagNames {
    fn load(o: &Bound<'_, PyAny>, name: &str) -> PyResult<Flags> {
        FlagBits::load(o, name)
    }
    fn show<'py>(py: Python<'py>, v: &Flags) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyList::new(py, names_of(v.0))?.into_any())
    }
}

/// A vector whose entries are not checked (the tick's guard handles non-finite values).
type Raw<const N: usize> = V<N, false>;

frozen_class! {
    /// Measured vehicle state: position [m], velocity [m/s] (earth frame, z up), attitude
    /// `(phi, theta, psi)` = (roll, pitch, yaw) [rad] and Euler-angle rates [rad/s]. As an
    /// array: `[x, y, z, vx, vy, vz, phi, theta, psi, phidot, thetadot, psidot]` (12,).
    State(CoreState<f64>) = CoreState::at_rest(Vector3::zeros()); prefix "";
    check |_: &CoreState<f64>| Ok(());
    fields {
        /// Position [m].
        position: Raw<3> => position,
        /// Velocity [m/s].
        velocity: Raw<3> => velocity,
        /// `(phi, theta, psi)` [rad].
        attitude: Raw<3> => attitude,
        /// Euler-angle rates [rad/s].
        attitude_rate: Raw<3> => attitude_rate,
    }
    extra {
        /// From a (12,) array `[position, velocity, attitude, attitude_rate]`.
        #[staticmethod]
        fn from_array(a: &Bound<'_, PyAny>) -> PyResult<Self> {
            Ok(Self { inner: state_from_row(&vector::<12>(a, "state", false)?) })
        }
        /// From an estimator's attitude quaternion `q` (body to earth, any non-zero norm: it is
        /// normalised) and body rates `(p, q, r)` [rad/s]: ZYX Euler angles from (2),
        /// Euler-angle rates by (3). `order`: `"wxyz"` (scalar first, the default) or `"xyzw"`
        /// (scalar last, as scipy's `Rotation.as_quat`). At pitch +-pi/2 the rates are not
        /// finite and the controller answers with its flagged safe command.
        #[staticmethod]
        #[pyo3(signature = (position, velocity, q, body_rate, order=None),
            text_signature = "(position, velocity, q, body_rate, order='wxyz')")]
        fn from_quaternion(
            position: &Bound<'_, PyAny>,
            velocity: &Bound<'_, PyAny>,
            q: &Bound<'_, PyAny>,
            body_rate: &Bound<'_, PyAny>,
            order: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<Self> {
            let order = order.map_or(Ok("wxyz".to_owned()), |o| string(o, "order"))?;
            let [a, b, c, d] = vector::<4>(q, "q", true)?;
            let q = match order.as_str() {
                "wxyz" => Quaternion::new(a, b, c, d),
                "xyzw" => Quaternion::new(d, a, b, c),
                _ => return Err(unknown("order", "quaternion order", &order, &["wxyz", "xyzw"], "")),
            };
            let norm = q.norm();
            if !(norm.is_finite() && norm > f64::MIN_POSITIVE) {
                return Err(invalid(format!(
                    "q: must have a finite, non-zero norm (it is normalised), got norm {norm}"
                )));
            }
            let (p, v, w) = (Raw::<3>::load(position, "position")?, Raw::<3>::load(velocity, "velocity")?, Raw::<3>::load(body_rate, "body_rate")?);
            Ok(Self { inner: CoreState::from_quaternion(p, v, &q, w) })
        }
        /// From an estimator's rotation matrix `R` (body to earth, (2); orthonormal with det +1
        /// within 1e-6) and body rates `(p, q, r)` [rad/s]: ZYX Euler angles from (2),
        /// Euler-angle rates by (3).
        #[staticmethod]
        fn from_rotation(
            position: &Bound<'_, PyAny>,
            velocity: &Bound<'_, PyAny>,
            rotation: &Bound<'_, PyAny>,
            body_rate: &Bound<'_, PyAny>,
        ) -> PyResult<Self> {
            let r = rotation_arg(rotation)?;
            let (p, v, w) = (Raw::<3>::load(position, "position")?, Raw::<3>::load(velocity, "velocity")?, Raw::<3>::load(body_rate, "body_rate")?);
            Ok(Self { inner: CoreState::from_rotation(p, v, &r, w) })
        }
        /// The (12,) array.
        fn to_array<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
            let s = &self.inner;
            let row = [s.position, s.velocity, s.attitude, s.attitude_rate].map(<[f64; 3]>::from);
            numpy::PyArray1::from_iter(py, row.into_iter().flatten()).into_any()
        }
    }
}

frozen_class! {
    /// The reference at one instant: position [m], velocity [m/s], acceleration [m/s^2] (used
    /// only with acceleration feed-forward) and yaw `psi_d` [rad]. As an array:
    /// `[x, y, z, vx, vy, vz, ax, ay, az, yaw]` (10,).
    Reference(CoreReference<f64>) = CoreReference::setpoint(Vector3::zeros()); prefix "";
    check |_: &CoreReference<f64>| Ok(());
    fields {
        /// Position [m].
        position: Raw<3> => position,
        /// Velocity [m/s].
        velocity: Raw<3> => velocity,
        /// Acceleration [m/s^2].
        acceleration: Raw<3> => acceleration,
        /// Yaw [rad].
        yaw: Real => yaw,
    }
    extra {
        /// Hold `position` [m] with yaw 0 and no motion.
        #[staticmethod]
        fn setpoint(position: &Bound<'_, PyAny>) -> PyResult<Self> {
            Ok(Self { inner: CoreReference::setpoint(Raw::<3>::load(position, "position")?) })
        }
        /// From a (10,) array `[position, velocity, acceleration, yaw]`.
        #[staticmethod]
        fn from_array(a: &Bound<'_, PyAny>) -> PyResult<Self> {
            Ok(Self { inner: reference_from_row(&vector::<10>(a, "reference", false)?) })
        }
        /// The (10,) array.
        fn to_array<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
            let r = &self.inner;
            let v = [r.position, r.velocity, r.acceleration].map(<[f64; 3]>::from);
            numpy::PyArray1::from_iter(py, v.into_iter().flatten().chain([r.yaw])).into_any()
        }
    }
}

fn state_from_row(r: &[f64; 12]) -> CoreState<f64> {
    let v = |i: usize| Vector3::new(r[i], r[i + 1], r[i + 2]);
    CoreState {
        position: v(0),
        velocity: v(3),
        attitude: v(6),
        attitude_rate: v(9),
    }
}

fn reference_from_row(r: &[f64; 10]) -> CoreReference<f64> {
    let v = |i: usize| Vector3::new(r[i], r[i + 1], r[i + 2]);
    CoreReference {
        position: v(0),
        velocity: v(3),
        acceleration: v(6),
        yaw: r[9],
    }
}

/// How far from orthonormal (`|R^T R - I|`, entry-wise) and from `det R = 1` a rotation matrix
/// argument may be: rounding of an estimator's float64 output is far inside; a scaled matrix or
/// a reflection is far outside.
const ROTATION_TOL: f64 = 1e-6;

/// `obj` as a finite 3x3 rotation matrix (within [`ROTATION_TOL`]).
fn rotation_arg(obj: &Bound<'_, PyAny>) -> PyResult<Matrix3<f64>> {
    let (rows, cols, data) = matrix(obj, "rotation")?;
    if (rows, cols) != (3, 3) {
        return Err(invalid(format!(
            "rotation: expected shape (3, 3), got shape ({rows}, {cols})"
        )));
    }
    if data.iter().any(|x| !x.is_finite()) {
        return Err(invalid(
            "rotation: every entry must be finite (no NaN or Inf)",
        ));
    }
    let r = Matrix3::from_row_slice(&data);
    let off = (r.transpose() * r - Matrix3::identity()).amax();
    let det = r.determinant();
    if !(off <= ROTATION_TOL && (det - 1.0).abs() <= ROTATION_TOL) {
        return Err(invalid(format!(
            "rotation: expected a rotation matrix (R^T R = I and det R = +1 within \
             {ROTATION_TOL:e}), got max |R^T R - I| = {off:e}, det R = {det}"
        )));
    }
    Ok(r)
}

readonly_class! {
    /// One tick's command and its diagnostics.
    Command(CoreCommand<f64>);
    fields {
        /// Commanded thrust `u1` [N].
        thrust: Real => wrench.thrust,
        /// Commanded torques `(u2, u3, u4)` [N m].
        torque: V<3> => wrench.torque,
        /// Rotor speeds squared `Omega_i^2` [rad^2/s^2] from the mixer (52).
        rotor_speed_sq: V<4> => rotor_speed_sq,
        /// `chi_z = [z - z_d, zdot - zdot_d]` (14).
        chi_z: V<2> => diagnostics.position.chi_z,
        /// `chi_p = [x - x_d, y - y_d, xdot - xdot_d, ydot - ydot_d]` (36).
        chi_p: V<4> => diagnostics.position.chi_p,
        /// `V_z = chi_z^T P_z chi_z`.
        lyapunov_z: Real => diagnostics.position.lyapunov_z,
        /// `V_p = chi_p^T P_p chi_p`.
        lyapunov_p: Real => diagnostics.position.lyapunov_p,
        /// Pseudo altitude input `v1` [N] (17).
        v1: Real => diagnostics.position.v1,
        /// Position input `u_p = [u11, u22]` (39).
        u_p: V<2> => diagnostics.position.u_p,
        /// Position-error integrals `(int e_x, int e_y, int e_z)` [m s] the law used (zero
        /// without integral action).
        integral: V<3> => diagnostics.position.integral,
        /// `gamma_alt = T1^2 gamma_z` (19).
        gamma_alt: Real => diagnostics.position.gamma_alt,
        /// `gamma_p u1~^2` (41).
        gamma_pos: Real => diagnostics.position.gamma_pos,
        /// Reference attitude `(phi_d, theta_d, psi_d)` [rad] after the tilt limit.
        attitude_ref: V<3> => diagnostics.attitude_ref,
        /// Attitude error `ref - angle` [rad], yaw wrapped to (-pi, pi].
        attitude_error: V<3> => diagnostics.attitude_error,
        /// Thrust the rotors actually produce [N] after rotor-speed limits.
        achieved_thrust: Real => diagnostics.achieved.thrust,
        /// Torques the rotors actually produce [N m].
        achieved_torque: V<3> => diagnostics.achieved.torque,
        /// Every guard and limit that acted, as a bit set (see `quadctl.FLAGS`).
        flags: FlagBits => diagnostics.flags,
        /// The names of the flags set.
        flag_names: FlagNames => diagnostics.flags,
    }
    also {
        /// `u1` [N] (= thrust).
        u1: Real => wrench.thrust,
        /// `u2` roll torque [N m].
        u2: Real => wrench.torque.x,
        /// `u3` pitch torque [N m].
        u3: Real => wrench.torque.y,
        /// `u4` yaw torque [N m].
        u4: Real => wrench.torque.z,
    }
    extra {}
}

/// What a controller is made of: its law, design, attitude PID and PD gains (the PD law's).
#[derive(Clone, Copy)]
pub(crate) struct Parts {
    pub law: LawKind,
    pub design: CoreDesign<f64>,
    pub attitude_pid: CoreAttitude<f64>,
    pub pd: CorePd<f64>,
}

/// The cascade of Figure 2: a position law (`"ioc"` inverse optimal, `"lqr"`, `"pd"`,
/// `"lqr_tilt"`), the attitude PID and the mixer. `step` runs one tick; it never fails and
/// never returns NaN (bad inputs give the safe command, flagged).
#[pyclass(module = "quadctl._core")]
pub(crate) struct Controller {
    ctl: CoreController<f64>,
    pub(crate) parts: Parts,
}

/// A `State` or a (12,) array `[position, velocity, attitude, attitude_rate]`.
pub(crate) fn state_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<CoreState<f64>> {
    match obj.cast::<State>() {
        Ok(s) => Ok(s.get().inner),
        Err(_) => Ok(state_from_row(&vector::<12>(obj, name, false)?)),
    }
}

fn reference_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<CoreReference<f64>> {
    match obj.cast::<Reference>() {
        Ok(r) => Ok(r.get().inner),
        Err(_) => Ok(reference_from_row(&vector::<10>(obj, name, false)?)),
    }
}

impl Controller {
    /// The cascade made of `parts` (as the Rust `Controller::with_law`, or with the PD gains).
    fn from_parts(parts: Parts) -> PyResult<Self> {
        let ctl = match parts.law {
            LawKind::Pd => PdPosition::new(&parts.design, parts.pd)
                .and_then(|l| CoreController::new(PositionController::Pd(l), parts.attitude_pid)),
            law => CoreController::with_law(law, &parts.design, parts.attitude_pid),
        };
        Ok(Self {
            ctl: ctl.map_err(design)?,
            parts,
        })
    }
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (law=None, design=None, attitude_pid=None, pd=None, attitude=None))]
    fn new(
        py: Python<'_>,
        law: Option<&Bound<'_, PyAny>>,
        design: Option<&Bound<'_, PyAny>>,
        attitude_pid: Option<&Bound<'_, PyAny>>,
        pd: Option<&Bound<'_, PyAny>>,
        attitude: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        if attitude_pid.is_none() && attitude.is_some() {
            let w = py.get_type::<pyo3::exceptions::PyDeprecationWarning>();
            let msg = c"Controller: attitude= is deprecated, use attitude_pid=";
            PyErr::warn(py, w.as_any(), msg, 1)?;
        }
        let law = law.map_or(Ok(LawKind::InverseOptimal), |l| Name::load(l, "law"))?;
        if pd.is_some() && law != LawKind::Pd {
            return Err(invalid(format!(
                "pd: PD gains apply only to law=\"pd\", not {:?}",
                law.name()
            )));
        }
        let attitude_pid = attitude_pid.or(attitude);
        let parts = Parts {
            law,
            design: design.map_or(Ok(CoreDesign::paper()), |d| {
                Obj::<Design>::load(d, "design")
            })?,
            attitude_pid: attitude_pid.map_or(Ok(CoreAttitude::paper()), |a| {
                Obj::<AttitudePidConfig>::load(a, "attitude_pid")
            })?,
            pd: pd.map_or(Ok(CorePd::paper()), |p| Obj::<PdGains>::load(p, "pd"))?,
        };
        Self::from_parts(parts)
    }

    /// The paper's cascade: inverse optimal law (Table 1, `Q = I`), Table 1 PID.
    #[staticmethod]
    fn paper() -> PyResult<Self> {
        Self::from_parts(Parts {
            law: LawKind::InverseOptimal,
            design: CoreDesign::paper(),
            attitude_pid: CoreAttitude::paper(),
            pd: CorePd::paper(),
        })
    }

    /// The cascade for flying `vehicle`: `Design.for_vehicle(vehicle)` (integral action and
    /// feed-forward on, limits from the vehicle) and `AttitudePidConfig.for_vehicle(vehicle)`
    /// (the Rust `Controller::for_vehicle`).
    #[staticmethod]
    fn for_vehicle(vehicle: &Bound<'_, PyAny>) -> PyResult<Self> {
        let v = Obj::<Vehicle>::load(vehicle, "vehicle")?;
        let design = CoreDesign::for_vehicle(&v).map_err(crate::errors::design)?;
        let max_thrust = design.limits.actuator.max_thrust;
        let attitude_pid = CoreAttitude::for_vehicle(&v, max_thrust, &AttitudeSpec::default())
            .map_err(crate::errors::design)?;
        let pd = CorePd::paper();
        Self::from_parts(Parts {
            law: LawKind::InverseOptimal,
            design,
            attitude_pid,
            pd,
        })
    }

    /// The position law's name: `"ioc"`, `"lqr"`, `"pd"` or `"lqr_tilt"`.
    #[getter]
    fn law(&self) -> &'static str {
        self.parts.law.name()
    }
    /// The design the law was made from.
    #[getter]
    fn design(&self) -> Design {
        Design {
            inner: self.parts.design,
        }
    }
    /// The attitude PID configuration.
    #[getter]
    fn attitude_pid(&self) -> AttitudePidConfig {
        AttitudePidConfig {
            inner: self.parts.attitude_pid,
        }
    }
    /// Deprecated name of `attitude_pid`.
    #[getter]
    fn attitude(&self) -> AttitudePidConfig {
        self.attitude_pid()
    }
    /// The PD gains (`law="pd"` only, else None).
    #[getter]
    fn pd(&self) -> Option<PdGains> {
        (self.parts.law == LawKind::Pd).then_some(PdGains {
            inner: self.parts.pd,
        })
    }
    /// The position-error integrals `(int e_x, int e_y, int e_z)` [m s] (zero without integral
    /// action).
    #[getter]
    fn position_integral<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        V::<3>::show(py, &self.ctl.position_integral())
    }

    /// Clears the PID integrators, the position integrals and their memory.
    fn reset(&mut self) {
        self.ctl.reset();
    }

    /// One tick. `state`: a `State` or a (12,) array; `reference`: a `Reference` or a (10,)
    /// array; `dt` [s]. Never raises for bad values (NaN, out of bounds, bad dt give the safe
    /// command with flags), only for bad types and shapes.
    fn step(
        &mut self,
        state: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
    ) -> PyResult<Command> {
        let (s, r) = (
            state_arg(state, "state")?,
            reference_arg(reference, "reference")?,
        );
        Ok(Command {
            inner: self.ctl.step(&s, &r, real(dt, "dt")?),
        })
    }

    /// `len(states)` ticks in a row through this controller (its PID memory carries over, as
    /// with repeated `step`), with the GIL released. `states`: (N, 12); `references`: (N, 10),
    /// or one (10,) / `Reference` for every tick; `dt` [s]. Returns a dict of arrays, one per
    /// `Command` field with N rows (`flags` uint32; `flag_names` left out).
    fn step_batch<'py>(
        &mut self,
        py: Python<'py>,
        states: &Bound<'py, PyAny>,
        references: &Bound<'py, PyAny>,
        dt: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let states = rows::<12>(states, "states")?;
        let n = states.len();
        let refs: Vec<CoreReference<f64>> = match references.cast::<Reference>() {
            Ok(_) => vec![reference_arg(references, "references")?; n],
            Err(_) if crate::convert::float_array(references, "references")?.ndim() == 1 => {
                vec![reference_arg(references, "references")?; n]
            }
            Err(_) => {
                let rows = rows::<10>(references, "references")?;
                if rows.len() != n {
                    return Err(invalid(format!(
                        "references: expected {n} rows (one per state) or one (10,) reference, got {} rows",
                        rows.len()
                    )));
                }
                rows.iter().map(reference_from_row).collect()
            }
        };
        let dt = real(dt, "dt")?;
        let mut ctl = self.ctl;
        let (ctl, commands) = py.detach(move || {
            let cmds: Vec<_> = states
                .iter()
                .zip(&refs)
                .map(|(s, r)| ctl.step(&state_from_row(s), r, dt))
                .collect();
            (ctl, cmds)
        });
        self.ctl = ctl;
        Command::stack(py, &commands)
    }

    fn __repr__(&self) -> String {
        format!("Controller(law={:?})", self.parts.law.name())
    }
}
