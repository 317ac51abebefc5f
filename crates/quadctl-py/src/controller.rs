//! `State`, `Reference`, `Command` and the cascade `Controller` (position law -> reference
//! attitude -> attitude PID -> mixer), one tick per `step`, or many per `step_batch`.

use crate::convert::{arr1, arr2, float_array, matrix, real, string, vector};
use crate::design::{AttitudePidConfig, Design, PdGains, Vehicle};
use crate::errors::{design, invalid, invalid_type};
use nalgebra::{Matrix3, Quaternion, Vector3};
use numpy::PyArray1;
use numpy::prelude::*;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use quadctl_core::baseline_pd::PdPosition;
use quadctl_core::pid::{AttitudePidConfig as CoreAttitude, AttitudeSpec};
use quadctl_core::{
    Command as CoreCommand, Controller as CoreController, Design as CoreDesign, Flags, LawKind,
    PositionController, Reference as CoreReference, State as CoreState,
};

/// Every flag bit by its Python name: `quadctl_core::Flags::NAMED` (the one table) in upper
/// case, in bit order.
pub(crate) fn flag_table() -> impl Iterator<Item = (String, Flags)> {
    Flags::NAMED
        .iter()
        .map(|(name, f)| (name.to_uppercase(), *f))
}

/// The names of the bits set in `flags`, in bit order.
pub(crate) fn flag_names(flags: u32) -> Vec<String> {
    flag_table()
        .filter(|(_, f)| flags & f.0 != 0)
        .map(|(n, _)| n)
        .collect()
}

/// Names of the flags set in `flags` (an int, e.g. `Command.flags`), in bit order.
#[pyfunction]
#[pyo3(name = "flag_names", signature = (flags))]
pub(crate) fn py_flag_names(flags: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    let v: i64 = flags.extract().map_err(|_| {
        invalid_type("flags: expected an int (a bit set of quadctl.FLAGS)".to_owned())
    })?;
    if !(0..=i64::from(u32::MAX)).contains(&v) {
        return Err(invalid(format!("flags = {v}: must be in 0..=4294967295")));
    }
    Ok(flag_names(v as u32))
}

/// `obj` as a length-`N` float vector; non-finite entries are kept (the tick's guard handles
/// them, as in Rust).
fn raw_vector<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    let arr = float_array(obj, name)?;
    let ro = arr.readonly();
    if ro.shape() != [N] {
        return Err(invalid(format!(
            "{name}: expected shape ({N},), got shape {:?}",
            ro.shape()
        )));
    }
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(ro.as_array().iter()) {
        *o = *x;
    }
    Ok(out)
}

fn opt_vec3(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Vector3<f64>> {
    match obj {
        Some(o) if !o.is_none() => Ok(Vector3::from(raw_vector::<3>(o, name)?)),
        _ => Ok(Vector3::zeros()),
    }
}

fn vec3_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    Ok(Vector3::from(raw_vector::<3>(obj, name)?))
}

/// How far from orthonormal (`|R^T R - I|`, entry-wise) and from `det R = 1` a rotation matrix
/// argument may be: rounding of an estimator's float64 output is far inside; a scaled matrix or a
/// reflection is far outside.
const ROTATION_TOL: f64 = 1e-6;

/// `obj` as a finite 3x3 rotation matrix (within [`ROTATION_TOL`]).
fn rotation_arg(obj: &Bound<'_, PyAny>) -> PyResult<Matrix3<f64>> {
    let m = matrix(obj, "rotation")?;
    if m.rows != 3 || m.cols != 3 {
        return Err(invalid(format!(
            "rotation: expected shape (3, 3), got shape ({}, {})",
            m.rows, m.cols
        )));
    }
    if !m.is_finite() {
        return Err(invalid(
            "rotation: every entry must be finite (no NaN or Inf)".to_owned(),
        ));
    }
    let r = Matrix3::from_row_slice(&m.data);
    let off = (r.transpose() * r - Matrix3::identity()).amax();
    let det = r.determinant();
    if !(off <= ROTATION_TOL && (det - 1.0).abs() <= ROTATION_TOL) {
        return Err(invalid(format!(
            "rotation: expected a rotation matrix (R^T R = I and det R = +1 within {ROTATION_TOL:e}), \
             got max |R^T R - I| = {off:e}, det R = {det}"
        )));
    }
    Ok(r)
}

fn state_from_row(r: &[f64; 12]) -> CoreState<f64> {
    CoreState {
        position: Vector3::new(r[0], r[1], r[2]),
        velocity: Vector3::new(r[3], r[4], r[5]),
        attitude: Vector3::new(r[6], r[7], r[8]),
        attitude_rate: Vector3::new(r[9], r[10], r[11]),
    }
}

fn state_row(s: &CoreState<f64>) -> [f64; 12] {
    let mut r = [0.0; 12];
    for (i, v) in [s.position, s.velocity, s.attitude, s.attitude_rate]
        .iter()
        .enumerate()
    {
        r[3 * i..3 * i + 3].copy_from_slice(v.as_slice());
    }
    r
}

fn reference_from_row(r: &[f64; 10]) -> CoreReference<f64> {
    CoreReference {
        position: Vector3::new(r[0], r[1], r[2]),
        velocity: Vector3::new(r[3], r[4], r[5]),
        acceleration: Vector3::new(r[6], r[7], r[8]),
        yaw: r[9],
    }
}

fn reference_row(s: &CoreReference<f64>) -> [f64; 10] {
    let mut r = [0.0; 10];
    r[0..3].copy_from_slice(s.position.as_slice());
    r[3..6].copy_from_slice(s.velocity.as_slice());
    r[6..9].copy_from_slice(s.acceleration.as_slice());
    r[9] = s.yaw;
    r
}

/// Measured vehicle state: position [m], velocity [m/s] (earth frame, z up), attitude
/// `(phi, theta, psi)` = (roll, pitch, yaw) [rad] and Euler-angle rates [rad/s]. As an array:
/// `[x, y, z, vx, vy, vz, phi, theta, psi, phidot, thetadot, psidot]` (12,).
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct State {
    pub(crate) inner: CoreState<f64>,
}

#[pymethods]
impl State {
    #[new]
    #[pyo3(signature = (position=None, velocity=None, attitude=None, attitude_rate=None))]
    fn new(
        position: Option<&Bound<'_, PyAny>>,
        velocity: Option<&Bound<'_, PyAny>>,
        attitude: Option<&Bound<'_, PyAny>>,
        attitude_rate: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Ok(Self {
            inner: CoreState {
                position: opt_vec3(position, "position")?,
                velocity: opt_vec3(velocity, "velocity")?,
                attitude: opt_vec3(attitude, "attitude")?,
                attitude_rate: opt_vec3(attitude_rate, "attitude_rate")?,
            },
        })
    }
    /// From a (12,) array `[position, velocity, attitude, attitude_rate]`.
    #[staticmethod]
    fn from_array(a: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self {
            inner: state_from_row(&raw_vector::<12>(a, "state")?),
        })
    }

    /// From an estimator's attitude quaternion `q` (body to earth, any non-zero norm: it is
    /// normalised) and body rates `(p, q, r)` [rad/s]: ZYX Euler angles from (2), Euler-angle
    /// rates by (3). `order`: `"wxyz"` (scalar first, the default) or `"xyzw"` (scalar last, as
    /// scipy's `Rotation.as_quat`). At pitch +-pi/2 the rates are not finite and the controller
    /// answers with its flagged safe command.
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
        let order = match order {
            Some(o) if !o.is_none() => string(o, "order")?,
            _ => "wxyz".to_owned(),
        };
        let v = vector::<4>(q, "q")?;
        let quaternion = match order.as_str() {
            "wxyz" => Quaternion::new(v[0], v[1], v[2], v[3]),
            "xyzw" => Quaternion::new(v[3], v[0], v[1], v[2]),
            _ => {
                return Err(invalid(format!(
                    "order: unknown quaternion order {order:?}; valid: \"wxyz\", \"xyzw\""
                )));
            }
        };
        let norm = quaternion.norm();
        if !(norm.is_finite() && norm > f64::MIN_POSITIVE) {
            return Err(invalid(format!(
                "q: must have a finite, non-zero norm (it is normalised), got norm {norm}"
            )));
        }
        Ok(Self {
            inner: CoreState::from_quaternion(
                vec3_arg(position, "position")?,
                vec3_arg(velocity, "velocity")?,
                &quaternion,
                vec3_arg(body_rate, "body_rate")?,
            ),
        })
    }

    /// From an estimator's rotation matrix `R` (body to earth, (2); orthonormal with det +1
    /// within 1e-6) and body rates `(p, q, r)` [rad/s]: ZYX Euler angles from (2), Euler-angle
    /// rates by (3).
    #[staticmethod]
    #[pyo3(signature = (position, velocity, rotation, body_rate))]
    fn from_rotation(
        position: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        rotation: &Bound<'_, PyAny>,
        body_rate: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let r = rotation_arg(rotation)?;
        Ok(Self {
            inner: CoreState::from_rotation(
                vec3_arg(position, "position")?,
                vec3_arg(velocity, "velocity")?,
                &r,
                vec3_arg(body_rate, "body_rate")?,
            ),
        })
    }
    /// Position [m].
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.position.as_slice())
    }
    /// Velocity [m/s].
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.velocity.as_slice())
    }
    /// `(phi, theta, psi)` [rad].
    #[getter]
    fn attitude<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.attitude.as_slice())
    }
    /// Euler-angle rates [rad/s].
    #[getter]
    fn attitude_rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.attitude_rate.as_slice())
    }
    /// The (12,) array.
    fn to_array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &state_row(&self.inner))
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let s = slf.get();
        let args = PyTuple::new(
            py,
            [
                s.position(py),
                s.velocity(py),
                s.attitude(py),
                s.attitude_rate(py),
            ],
        )?;
        PyTuple::new(py, [slf.get_type().into_any(), args.into_any()])
    }
    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "State(position={:?}, velocity={:?}, attitude={:?}, attitude_rate={:?})",
            s.position.as_slice(),
            s.velocity.as_slice(),
            s.attitude.as_slice(),
            s.attitude_rate.as_slice()
        )
    }
}

/// The reference at one instant: position [m], velocity [m/s], acceleration [m/s^2] (used only
/// with acceleration feed-forward) and yaw `psi_d` [rad]. As an array:
/// `[x, y, z, vx, vy, vz, ax, ay, az, yaw]` (10,).
#[pyclass(module = "quadctl._core", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct Reference {
    pub(crate) inner: CoreReference<f64>,
}

#[pymethods]
impl Reference {
    #[new]
    #[pyo3(signature = (position=None, velocity=None, acceleration=None, yaw=None))]
    fn new(
        position: Option<&Bound<'_, PyAny>>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
        yaw: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let yaw = match yaw {
            Some(o) if !o.is_none() => real(o, "yaw")?,
            _ => 0.0,
        };
        Ok(Self {
            inner: CoreReference {
                position: opt_vec3(position, "position")?,
                velocity: opt_vec3(velocity, "velocity")?,
                acceleration: opt_vec3(acceleration, "acceleration")?,
                yaw,
            },
        })
    }
    /// Hold `position` [m] with yaw 0 and no motion.
    #[staticmethod]
    fn setpoint(position: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self {
            inner: CoreReference::setpoint(Vector3::from(raw_vector::<3>(position, "position")?)),
        })
    }
    /// From a (10,) array `[position, velocity, acceleration, yaw]`.
    #[staticmethod]
    fn from_array(a: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self {
            inner: reference_from_row(&raw_vector::<10>(a, "reference")?),
        })
    }
    /// Position [m].
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.position.as_slice())
    }
    /// Velocity [m/s].
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.velocity.as_slice())
    }
    /// Acceleration [m/s^2].
    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.acceleration.as_slice())
    }
    /// Yaw [rad].
    #[getter]
    fn yaw(&self) -> f64 {
        self.inner.yaw
    }
    /// The (10,) array.
    fn to_array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &reference_row(&self.inner))
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let s = slf.get();
        let args = PyTuple::new(
            py,
            [
                s.position(py).into_any(),
                s.velocity(py).into_any(),
                s.acceleration(py).into_any(),
                s.yaw().into_pyobject(py)?.into_any(),
            ],
        )?;
        PyTuple::new(py, [slf.get_type().into_any(), args.into_any()])
    }
    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "Reference(position={:?}, velocity={:?}, acceleration={:?}, yaw={:?})",
            s.position.as_slice(),
            s.velocity.as_slice(),
            s.acceleration.as_slice(),
            s.yaw
        )
    }
}

/// One tick's command and its diagnostics.
#[pyclass(module = "quadctl._core", frozen)]
#[derive(Clone)]
pub(crate) struct Command {
    inner: CoreCommand<f64>,
}

#[pymethods]
impl Command {
    /// Commanded thrust `u1` [N].
    #[getter]
    fn thrust(&self) -> f64 {
        self.inner.wrench.thrust
    }
    /// Commanded torques `(u2, u3, u4)` [N m].
    #[getter]
    fn torque<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.wrench.torque.as_slice())
    }
    /// `u1` [N] (= thrust).
    #[getter]
    fn u1(&self) -> f64 {
        self.inner.wrench.thrust
    }
    /// `u2` roll torque [N m].
    #[getter]
    fn u2(&self) -> f64 {
        self.inner.wrench.torque.x
    }
    /// `u3` pitch torque [N m].
    #[getter]
    fn u3(&self) -> f64 {
        self.inner.wrench.torque.y
    }
    /// `u4` yaw torque [N m].
    #[getter]
    fn u4(&self) -> f64 {
        self.inner.wrench.torque.z
    }
    /// Rotor speeds squared `Omega_i^2` [rad^2/s^2] from the mixer (52).
    #[getter]
    fn rotor_speed_sq<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.rotor_speed_sq.as_slice())
    }
    /// `chi_z = [z - z_d, zdot - zdot_d]` (14).
    #[getter]
    fn chi_z<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.diagnostics.position.chi_z.as_slice())
    }
    /// `chi_p = [x - x_d, y - y_d, xdot - xdot_d, ydot - ydot_d]` (36).
    #[getter]
    fn chi_p<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.diagnostics.position.chi_p.as_slice())
    }
    /// `V_z = chi_z^T P_z chi_z`.
    #[getter]
    fn lyapunov_z(&self) -> f64 {
        self.inner.diagnostics.position.lyapunov_z
    }
    /// `V_p = chi_p^T P_p chi_p`.
    #[getter]
    fn lyapunov_p(&self) -> f64 {
        self.inner.diagnostics.position.lyapunov_p
    }
    /// Pseudo altitude input `v1` [N] (17).
    #[getter]
    fn v1(&self) -> f64 {
        self.inner.diagnostics.position.v1
    }
    /// Position input `u_p = [u11, u22]` (39).
    #[getter]
    fn u_p<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.diagnostics.position.u_p.as_slice())
    }
    /// Position-error integrals `(int e_x, int e_y, int e_z)` [m s] the law used (zero without
    /// integral action).
    #[getter]
    fn integral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.diagnostics.position.integral.as_slice())
    }
    /// `gamma_alt = T1^2 gamma_z` (19).
    #[getter]
    fn gamma_alt(&self) -> f64 {
        self.inner.diagnostics.position.gamma_alt
    }
    /// `gamma_p u1~^2` (41).
    #[getter]
    fn gamma_pos(&self) -> f64 {
        self.inner.diagnostics.position.gamma_pos
    }
    /// Reference attitude `(phi_d, theta_d, psi_d)` [rad] after the tilt limit.
    #[getter]
    fn attitude_ref<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.diagnostics.attitude_ref.as_slice())
    }
    /// Attitude error `ref - angle` [rad], yaw wrapped to (-pi, pi].
    #[getter]
    fn attitude_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.diagnostics.attitude_error.as_slice())
    }
    /// Thrust the rotors actually produce [N] after rotor-speed limits.
    #[getter]
    fn achieved_thrust(&self) -> f64 {
        self.inner.diagnostics.achieved.thrust
    }
    /// Torques the rotors actually produce [N m].
    #[getter]
    fn achieved_torque<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.diagnostics.achieved.torque.as_slice())
    }
    /// Every guard and limit that acted, as a bit set (see `quadctl.FLAGS`).
    #[getter]
    fn flags(&self) -> u32 {
        self.inner.diagnostics.flags.0
    }
    /// The names of the flags set.
    #[getter]
    fn flag_names(&self) -> Vec<String> {
        flag_names(self.inner.diagnostics.flags.0)
    }
    /// Everything as a dict (arrays for vectors).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("thrust", self.thrust())?;
        d.set_item("torque", self.torque(py))?;
        d.set_item("rotor_speed_sq", self.rotor_speed_sq(py))?;
        d.set_item("chi_z", self.chi_z(py))?;
        d.set_item("chi_p", self.chi_p(py))?;
        d.set_item("lyapunov_z", self.lyapunov_z())?;
        d.set_item("lyapunov_p", self.lyapunov_p())?;
        d.set_item("v1", self.v1())?;
        d.set_item("u_p", self.u_p(py))?;
        d.set_item("integral", self.integral(py))?;
        d.set_item("gamma_alt", self.gamma_alt())?;
        d.set_item("gamma_pos", self.gamma_pos())?;
        d.set_item("attitude_ref", self.attitude_ref(py))?;
        d.set_item("attitude_error", self.attitude_error(py))?;
        d.set_item("achieved_thrust", self.achieved_thrust())?;
        d.set_item("achieved_torque", self.achieved_torque(py))?;
        d.set_item("flags", self.flags())?;
        d.set_item("flag_names", PyList::new(py, self.flag_names())?)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!(
            "Command(thrust={:?}, torque={:?}, flags={:?})",
            self.inner.wrench.thrust,
            self.inner.wrench.torque.as_slice(),
            self.flag_names()
        )
    }
}

/// Parses a law name.
pub(crate) fn law_kind(name: &str, arg: &str) -> PyResult<LawKind> {
    LawKind::from_name(name).ok_or_else(|| {
        invalid(format!(
            "{arg}: unknown law {name:?}; valid: \"ioc\", \"lqr\", \"pd\""
        ))
    })
}

/// The core cascade for `kind`, designed from `design`, `attitude` and (PD only) `pd`.
pub(crate) fn build_core(
    kind: LawKind,
    design: &CoreDesign<f64>,
    attitude: &CoreAttitude<f64>,
    pd: Option<&quadctl_core::PdGains<f64>>,
) -> Result<CoreController<f64>, quadctl_core::DesignError> {
    let law = match (kind, pd) {
        (LawKind::Pd, Some(pd)) => PositionController::Pd(PdPosition::new(design, *pd)?),
        _ => PositionController::from_design(kind, design)?,
    };
    CoreController::new(law, *attitude)
}

/// [`build_core`] with the error as its Python exception.
pub(crate) fn build_controller(
    kind: LawKind,
    design: &CoreDesign<f64>,
    attitude: &CoreAttitude<f64>,
    pd: Option<&quadctl_core::PdGains<f64>>,
) -> PyResult<CoreController<f64>> {
    build_core(kind, design, attitude, pd).map_err(crate::errors::design)
}

/// The cascade of Figure 2: a position law (`"ioc"` inverse optimal, `"lqr"`, `"pd"`), the
/// attitude PID and the mixer. `step` runs one tick; it never fails and never returns NaN
/// (bad inputs give the safe command, flagged).
#[pyclass(module = "quadctl._core")]
pub(crate) struct Controller {
    ctl: CoreController<f64>,
    kind: LawKind,
    design: CoreDesign<f64>,
    attitude: CoreAttitude<f64>,
    pd: Option<quadctl_core::PdGains<f64>>,
}

fn state_arg(obj: &Bound<'_, PyAny>) -> PyResult<CoreState<f64>> {
    if let Ok(s) = obj.cast::<State>() {
        return Ok(s.get().inner);
    }
    Ok(state_from_row(&raw_vector::<12>(obj, "state")?))
}

fn reference_arg(obj: &Bound<'_, PyAny>) -> PyResult<CoreReference<f64>> {
    if let Ok(s) = obj.cast::<Reference>() {
        return Ok(s.get().inner);
    }
    Ok(reference_from_row(&raw_vector::<10>(obj, "reference")?))
}

fn raw_rows<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; N]>> {
    let arr = float_array(obj, name)?;
    let ro = arr.readonly();
    let shape = ro.shape().to_vec();
    match shape.as_slice() {
        [_, c] if *c == N => {}
        _ => {
            return Err(invalid(format!(
                "{name}: expected shape (N, {N}), got shape {shape:?}"
            )));
        }
    }
    let view = ro.as_array();
    let flat: Vec<f64> = view.iter().copied().collect();
    Ok(flat
        .chunks_exact(N)
        .map(|c| {
            let mut r = [0.0; N];
            r.copy_from_slice(c);
            r
        })
        .collect())
}

/// Flat columns of a batch of commands.
#[derive(Default)]
struct Batch {
    thrust: Vec<f64>,
    torque: Vec<f64>,
    rotor_speed_sq: Vec<f64>,
    chi_z: Vec<f64>,
    chi_p: Vec<f64>,
    lyapunov_z: Vec<f64>,
    lyapunov_p: Vec<f64>,
    v1: Vec<f64>,
    u_p: Vec<f64>,
    integral: Vec<f64>,
    attitude_ref: Vec<f64>,
    attitude_error: Vec<f64>,
    flags: Vec<u32>,
}

impl Batch {
    fn push(&mut self, c: &CoreCommand<f64>) {
        let d = &c.diagnostics;
        self.thrust.push(c.wrench.thrust);
        self.torque.extend_from_slice(c.wrench.torque.as_slice());
        self.rotor_speed_sq
            .extend_from_slice(c.rotor_speed_sq.as_slice());
        self.chi_z.extend_from_slice(d.position.chi_z.as_slice());
        self.chi_p.extend_from_slice(d.position.chi_p.as_slice());
        self.lyapunov_z.push(d.position.lyapunov_z);
        self.lyapunov_p.push(d.position.lyapunov_p);
        self.v1.push(d.position.v1);
        self.u_p.extend_from_slice(d.position.u_p.as_slice());
        self.integral
            .extend_from_slice(d.position.integral.as_slice());
        self.attitude_ref
            .extend_from_slice(d.attitude_ref.as_slice());
        self.attitude_error
            .extend_from_slice(d.attitude_error.as_slice());
        self.flags.push(d.flags.0);
    }
}

impl Controller {
    /// What the controller was made from: law, design, attitude PID, PD gains.
    pub(crate) fn parts(
        &self,
    ) -> (
        LawKind,
        CoreDesign<f64>,
        CoreAttitude<f64>,
        Option<quadctl_core::PdGains<f64>>,
    ) {
        (self.kind, self.design, self.attitude, self.pd)
    }
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (law=None, design=None, attitude=None, pd=None),
        text_signature = "(law='ioc', design=None, attitude=None, pd=None)")]
    fn new(
        law: Option<&Bound<'_, PyAny>>,
        design: Option<&Bound<'_, PyAny>>,
        attitude: Option<&Bound<'_, PyAny>>,
        pd: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let kind = match law {
            Some(l) if !l.is_none() => law_kind(&string(l, "law")?, "law")?,
            _ => LawKind::InverseOptimal,
        };
        let design = match design {
            Some(d) if !d.is_none() => {
                d.cast::<Design>()
                    .map_err(|_| invalid_type("design: expected a quadctl.Design".to_owned()))?
                    .get()
                    .inner
            }
            _ => CoreDesign::paper(),
        };
        let attitude = match attitude {
            Some(a) if !a.is_none() => {
                a.cast::<AttitudePidConfig>()
                    .map_err(|_| {
                        invalid_type("attitude: expected a quadctl.AttitudePidConfig".to_owned())
                    })?
                    .get()
                    .inner
            }
            _ => CoreAttitude::paper(),
        };
        let pd = match pd {
            Some(p) if !p.is_none() => {
                if kind != LawKind::Pd {
                    return Err(invalid(format!(
                        "pd: PD gains apply only to law=\"pd\", not {:?}",
                        kind.name()
                    )));
                }
                Some(
                    p.cast::<PdGains>()
                        .map_err(|_| invalid_type("pd: expected a quadctl.PdGains".to_owned()))?
                        .get()
                        .inner,
                )
            }
            _ => None,
        };
        let ctl = build_controller(kind, &design, &attitude, pd.as_ref())?;
        Ok(Self {
            ctl,
            kind,
            design,
            attitude,
            pd,
        })
    }

    /// The paper's cascade: inverse optimal law (Table 1, `Q = I`), Table 1 PID.
    #[staticmethod]
    fn paper() -> PyResult<Self> {
        let ctl = CoreController::paper().map_err(design)?;
        Ok(Self {
            ctl,
            kind: LawKind::InverseOptimal,
            design: CoreDesign::paper(),
            attitude: CoreAttitude::paper(),
            pd: None,
        })
    }

    /// The cascade for flying `vehicle`: `Design.for_vehicle(vehicle)` (integral action and
    /// feed-forward on, limits from the vehicle) and `AttitudePidConfig.for_vehicle(vehicle)`.
    #[staticmethod]
    fn for_vehicle(vehicle: &Bound<'_, PyAny>) -> PyResult<Self> {
        let v = vehicle
            .cast::<Vehicle>()
            .map_err(|_| invalid_type("vehicle: expected a quadctl.Vehicle".to_owned()))?
            .get()
            .inner;
        let ctl = CoreController::for_vehicle(&v).map_err(design)?;
        // The parts, for the getters: what `Controller::for_vehicle` is made of (a test checks
        // that a controller built from them steps identically).
        let design_ = CoreDesign::for_vehicle(&v).map_err(design)?;
        let attitude =
            CoreAttitude::for_vehicle(&v, design_.limits.max_thrust, &AttitudeSpec::default())
                .map_err(design)?;
        Ok(Self {
            ctl,
            kind: LawKind::InverseOptimal,
            design: design_,
            attitude,
            pd: None,
        })
    }

    /// The position law's name: `"ioc"`, `"lqr"` or `"pd"`.
    #[getter]
    fn law(&self) -> &'static str {
        self.kind.name()
    }
    /// The design the law was made from.
    #[getter]
    fn design(&self) -> Design {
        Design { inner: self.design }
    }
    /// The attitude PID configuration.
    #[getter]
    fn attitude(&self) -> AttitudePidConfig {
        AttitudePidConfig {
            inner: self.attitude,
        }
    }
    /// The PD gains (`law="pd"` only, else None).
    #[getter]
    fn pd(&self) -> Option<PdGains> {
        match self.kind {
            LawKind::Pd => Some(PdGains {
                inner: self.pd.unwrap_or_else(quadctl_core::PdGains::paper),
            }),
            _ => None,
        }
    }

    /// The position-error integrals `(int e_x, int e_y, int e_z)` [m s] (zero without integral
    /// action).
    #[getter]
    fn position_integral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.ctl.position_integral().as_slice())
    }

    /// Clears the PID integrators, the position integrals and their memory.
    fn reset(&mut self) {
        self.ctl.reset();
    }

    /// One tick. `state`: a `State` or a (12,) array; `reference`: a `Reference` or a (10,)
    /// array; `dt` [s]. Never raises for bad values (NaN, out of bounds, bad dt give the safe
    /// command with flags), only for bad types and shapes.
    #[pyo3(signature = (state, reference, dt))]
    fn step(
        &mut self,
        state: &Bound<'_, PyAny>,
        reference: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
    ) -> PyResult<Command> {
        let s = state_arg(state)?;
        let r = reference_arg(reference)?;
        let dt = real(dt, "dt")?;
        Ok(Command {
            inner: self.ctl.step(&s, &r, dt),
        })
    }

    /// `len(states)` ticks in a row through this controller (its PID memory carries over, as
    /// with repeated `step`), with the GIL released. `states`: (N, 12); `references`: (N, 10),
    /// or one (10,) / `Reference` for every tick; `dt` [s]. Returns a dict of arrays: thrust (N,),
    /// torque (N, 3), rotor_speed_sq (N, 4), chi_z (N, 2), chi_p (N, 4), lyapunov_z (N,),
    /// lyapunov_p (N,), v1 (N,), u_p (N, 2), integral (N, 3), attitude_ref (N, 3),
    /// attitude_error (N, 3), flags (N,) uint32.
    #[pyo3(signature = (states, references, dt))]
    fn step_batch<'py>(
        &mut self,
        py: Python<'py>,
        states: &Bound<'py, PyAny>,
        references: &Bound<'py, PyAny>,
        dt: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let states = raw_rows::<12>(states, "states")?;
        let n = states.len();
        let refs: Vec<CoreReference<f64>> = if let Ok(r) = references.cast::<Reference>() {
            vec![r.get().inner; n]
        } else {
            let arr = float_array(references, "references")?;
            if arr.ndim() == 1 {
                vec![reference_from_row(&raw_vector::<10>(references, "references")?); n]
            } else {
                let rows = raw_rows::<10>(references, "references")?;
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
        let (ctl, b) = py.detach(move || {
            let mut b = Batch::default();
            for (s, r) in states.iter().zip(&refs) {
                let cmd = ctl.step(&state_from_row(s), r, dt);
                b.push(&cmd);
            }
            (ctl, b)
        });
        self.ctl = ctl;
        let d = PyDict::new(py);
        d.set_item("thrust", PyArray1::from_vec(py, b.thrust))?;
        d.set_item("torque", arr2(py, n, 3, b.torque)?)?;
        d.set_item("rotor_speed_sq", arr2(py, n, 4, b.rotor_speed_sq)?)?;
        d.set_item("chi_z", arr2(py, n, 2, b.chi_z)?)?;
        d.set_item("chi_p", arr2(py, n, 4, b.chi_p)?)?;
        d.set_item("lyapunov_z", PyArray1::from_vec(py, b.lyapunov_z))?;
        d.set_item("lyapunov_p", PyArray1::from_vec(py, b.lyapunov_p))?;
        d.set_item("v1", PyArray1::from_vec(py, b.v1))?;
        d.set_item("u_p", arr2(py, n, 2, b.u_p)?)?;
        d.set_item("integral", arr2(py, n, 3, b.integral)?)?;
        d.set_item("attitude_ref", arr2(py, n, 3, b.attitude_ref)?)?;
        d.set_item("attitude_error", arr2(py, n, 3, b.attitude_error)?)?;
        d.set_item("flags", PyArray1::from_vec(py, b.flags))?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("Controller(law={:?})", self.kind.name())
    }
}
