//! # pardyn's C ABI
//!
//! The library's model, kinematics, dynamics and controllers behind an opaque handle, for C and
//! C++ (`include/pardyn.h`, generated from this file by cbindgen; `include/pardyn.hpp`, a small
//! RAII wrapper). Every entry point:
//! - returns a [`PardynStatus`] and writes its outputs only on success;
//! - records the error's message in the handle (`pardyn_model_last_error`): the leg, the key,
//!   the value, as the library's typed errors name them;
//! - checks every pointer for NULL, reads its inputs before it writes an output (an output may
//!   be an input), and never lets a panic unwind into C ([`PardynStatus::Internal`]).
//!
//! The kinematics and dynamics calls do not allocate on success: they are the library's fast
//! path (`pardyn::inverse_dynamics_fast`, `pardyn::forward_dynamics_fast`), whose results the
//! command line writes too.
//!
//! Threads: a handle is used by one thread at a time; `pardyn_model_clone` gives another thread
//! its own. Making and freeing handles is thread-safe.

#![deny(unsafe_op_in_unsafe_fn)]

use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use nalgebra::{Matrix6, Vector6};
use pardyn::simulate::control::{Controller, ControllerKind, Gains, Measurement, build_controller};
use pardyn::simulate::integrators::State;
use pardyn::trajectory::Sample;
use pardyn::{Error, LegKind, Model};

/// What a call returned. `PARDYN_STATUS_OK` is 0; every other value is an error, whose message
/// the handle's last error gives.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PardynStatus {
    /// Success: the outputs are written.
    Ok = 0,
    /// A pointer argument is NULL (the message names it when there is a handle to hold it).
    NullArgument = 1,
    /// An argument is out of its range: a string that is not UTF-8, an unknown preset or
    /// controller, a negative gain, a gain the controller does not take.
    InvalidArgument = 2,
    /// The model file cannot be read, or is not valid TOML for a model.
    ModelFile = 3,
    /// A model parameter is out of its physical range (the message names the key).
    InvalidModel = 4,
    /// An input is NaN or infinite.
    NonFinite = 5,
    /// The pose cannot be reached: a link misses its actuated joint's path, or the platform is
    /// on the other side of the base.
    Unreachable = 6,
    /// An actuator coordinate is outside its stroke (the message names the leg and by how much).
    OutsideStroke = 7,
    /// A singular pose: a leg singularity, a locked universal joint, θ = ±90°, a platform
    /// singularity or an inertia matrix that is not positive definite.
    Singular = 8,
    /// Forward kinematics did not converge from the guess (the message gives the residual).
    NotConverged = 9,
    /// A quantity or a result overflows f64 (inputs far beyond any mechanism's size).
    Overflow = 10,
    /// The algorithm is not written for this model's leg type.
    Unsupported = 11,
    /// A Rust panic was caught at the boundary: a bug in pardyn, to be reported.
    Internal = 12,
}

/// The leg type of a model.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PardynLegKind {
    /// Slider on a rail, universal joint, fixed-length link, spherical joint (the RCID).
    Pus = 0,
    /// Universal joint at the base, prismatic leg, spherical joint (the Gough–Stewart platform).
    Ups = 1,
    /// Crank turned by a motor on the base, link with ball joints (the servo hexapod).
    Rus = 2,
}

/// The control laws of `pardyn simulate` and `pardyn control`, one implementation for both.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PardynControllerKind {
    /// Computed torque in pose space: ẍ_r + K_d ė + K_p e through the inverse dynamics.
    ComputedTorque = 0,
    /// PD of each actuator about the reference's actuator positions, with gravity compensation.
    ActuatorPd = 1,
    /// Impedance about the reference: stiffness, damping and apparent mass.
    Impedance = 2,
    /// The inverse dynamics of the reference, open loop.
    Feedforward = 3,
}

/// `PardynGains::set`: `kp` is given.
pub const PARDYN_GAIN_KP: u32 = 1;
/// `PardynGains::set`: `kd` is given.
pub const PARDYN_GAIN_KD: u32 = 2;
/// `PardynGains::set`: `stiffness` is given.
pub const PARDYN_GAIN_STIFFNESS: u32 = 4;
/// `PardynGains::set`: `damping` is given.
pub const PARDYN_GAIN_DAMPING: u32 = 8;
/// `PardynGains::set`: `mass` is given.
pub const PARDYN_GAIN_MASS: u32 = 16;

/// A controller's gains: those whose bit is in `set` are used, the others take the model's
/// defaults (as the command line's options do). Computed torque takes `kp` (1/s²) and `kd`
/// (1/s); actuator PD `kp` (N/m) and `kd` (N·s/m); impedance `stiffness` (N/m), `damping`
/// (N·s/m) and `mass` (kg), about the axes times the characteristic length squared.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct PardynGains {
    /// Proportional gain.
    pub kp: f64,
    /// Derivative gain.
    pub kd: f64,
    /// Impedance stiffness.
    pub stiffness: f64,
    /// Impedance damping.
    pub damping: f64,
    /// Impedance apparent mass.
    pub mass: f64,
    /// Which gains are given: `PARDYN_GAIN_KP | PARDYN_GAIN_KD | ...`.
    pub set: u32,
}

/// What a model is, read once: its leg type, home pose, strokes and size.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct PardynModelInfo {
    /// The leg type.
    pub kind: PardynLegKind,
    /// The home pose (m, rad).
    pub home: [f64; 6],
    /// Each actuator's stroke start (m; rad for a 6-RUS crank).
    pub stroke_min: [f64; 6],
    /// Each actuator's stroke end.
    pub stroke_max: [f64; 6],
    /// The moving mass: platform and payload (kg).
    pub moving_mass: f64,
    /// The characteristic length ℓ that scales angles to lengths (m).
    pub characteristic_length: f64,
}

/// A validated, immutable model and the last error of the calls made with it. Opaque to C.
pub struct PardynModel {
    model: Model,
    last_error: Option<CString>,
}

/// A controller of a model, with its own copy of the model and its last error. Opaque to C.
pub struct PardynController {
    controller: Box<dyn Controller>,
    last_error: Option<CString>,
}

/// An error on its way to C: the status and the message for the handle.
struct Failure {
    status: PardynStatus,
    message: String,
}

impl Failure {
    fn new(status: PardynStatus, message: impl Into<String>) -> Self {
        Failure { status, message: message.into() }
    }
}

/// The status of each of the library's errors.
fn status_of(e: &Error) -> PardynStatus {
    use PardynStatus as S;
    match e {
        Error::InvalidModel { .. } => S::InvalidModel,
        Error::ModelFile(_) => S::ModelFile,
        Error::NonFinite { .. } => S::NonFinite,
        Error::Unreachable { .. } | Error::BelowBase { .. } => S::Unreachable,
        Error::OutsideStroke { .. } => S::OutsideStroke,
        Error::LegSingular { .. }
        | Error::JointLock { .. }
        | Error::EulerSingular { .. }
        | Error::PlatformSingular { .. }
        | Error::IllConditioned { .. }
        | Error::SingularInertia { .. } => S::Singular,
        Error::NotConverged { .. } => S::NotConverged,
        Error::Overflow { .. } | Error::ResultOverflow { .. } => S::Overflow,
        Error::Unsupported { .. } => S::Unsupported,
        Error::InvalidInput { .. } => S::InvalidArgument,
        // A variant added later: still an error, still named by its message.
        _ => S::InvalidArgument,
    }
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::new(status_of(&e), e.to_string())
    }
}

type Outcome = Result<(), Failure>;

/// The message of a caught panic.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into());
    format!("internal error in pardyn (please report it): {what}")
}

/// Runs `f` with the panic guard, turning a panic into a failure.
fn guarded<T>(f: impl FnOnce() -> Result<T, Failure>) -> Result<T, Failure> {
    catch_unwind(AssertUnwindSafe(f))
        .unwrap_or_else(|payload| Err(Failure::new(PardynStatus::Internal, panic_message(&*payload))))
}

fn c_message(message: &str) -> CString {
    CString::new(message.replace('\0', "\u{fffd}")).expect("the NULs are replaced")
}

/// Runs `f` on the handle's model and records its error in the handle.
///
/// # Safety
/// `handle` is NULL or a live handle of `pardyn_model_*`, used by this thread alone.
unsafe fn with_model(handle: *mut PardynModel, f: impl FnOnce(&Model) -> Outcome) -> PardynStatus {
    // SAFETY: the caller's contract.
    let Some(handle) = (unsafe { handle.as_mut() }) else {
        return PardynStatus::NullArgument;
    };
    let outcome = guarded(|| f(&handle.model));
    record(&mut handle.last_error, outcome)
}

/// The status of an outcome, its message kept in `last_error` (cleared on success, which
/// frees a previous message and allocates nothing).
fn record(last_error: &mut Option<CString>, outcome: Outcome) -> PardynStatus {
    match outcome {
        Ok(()) => {
            *last_error = None;
            PardynStatus::Ok
        }
        Err(failure) => {
            *last_error = Some(c_message(&failure.message));
            failure.status
        }
    }
}

/// Six doubles from a C array.
///
/// # Safety
/// `p` is NULL or points to 6 readable doubles.
unsafe fn read6(p: *const f64, name: &str) -> Result<Vector6<f64>, Failure> {
    if p.is_null() {
        return Err(Failure::new(PardynStatus::NullArgument, format!("`{name}` is NULL")));
    }
    // SAFETY: the caller's contract.
    Ok(Vector6::from_column_slice(unsafe { std::slice::from_raw_parts(p, 6) }))
}

/// An optional six doubles (NULL: none).
///
/// # Safety
/// `p` is NULL or points to 6 readable doubles.
unsafe fn read6_optional(p: *const f64, name: &str) -> Result<Option<Vector6<f64>>, Failure> {
    // SAFETY: the caller's contract.
    if p.is_null() { Ok(None) } else { unsafe { read6(p, name) }.map(Some) }
}

/// Fails on a NULL output before anything is computed.
fn need(p: *mut f64, name: &str) -> Outcome {
    if p.is_null() {
        Err(Failure::new(PardynStatus::NullArgument, format!("`{name}` is NULL")))
    } else {
        Ok(())
    }
}

/// Writes the values to a C array of their length.
///
/// # Safety
/// `p` is not NULL and points to `values.len()` writable doubles.
unsafe fn write(p: *mut f64, values: &[f64]) {
    // SAFETY: the caller's contract; `values` is Rust's own memory, so the two do not overlap.
    unsafe { ptr::copy_nonoverlapping(values.as_ptr(), p, values.len()) }
}

/// A 6 × 6 matrix row-major into a C array of 36.
///
/// # Safety
/// As [`write`], for 36 doubles.
unsafe fn write_row_major(p: *mut f64, m: &Matrix6<f64>) {
    // SAFETY: the caller's contract.
    unsafe { write(p, m.transpose().as_slice()) }
}

/// A UTF-8 string from C.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
unsafe fn read_str<'a>(p: *const c_char, name: &str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(Failure::new(PardynStatus::NullArgument, format!("`{name}` is NULL")));
    }
    // SAFETY: the caller's contract.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|e| Failure::new(PardynStatus::InvalidArgument, format!("`{name}` is not UTF-8: {e}")))
}

/// Copies `message` into the caller's buffer, truncated at a character boundary to fit with its
/// NUL.
///
/// # Safety
/// `buffer` is NULL or has `len` writable bytes.
unsafe fn copy_message(message: &str, buffer: *mut c_char, len: usize) {
    if buffer.is_null() || len == 0 {
        return;
    }
    let mut n = message.len().min(len - 1);
    while !message.is_char_boundary(n) {
        n -= 1;
    }
    // SAFETY: n + 1 ≤ len bytes of the caller's buffer; the message is Rust's own memory.
    unsafe {
        ptr::copy_nonoverlapping(message.as_ptr().cast::<c_char>(), buffer, n);
        *buffer.add(n) = 0;
    }
}

/// Makes a model handle from `make`, or reports why not in the caller's buffer.
///
/// # Safety
/// `out` is NULL or writable; `error` NULL or `error_len` writable bytes.
unsafe fn new_model(
    out: *mut *mut PardynModel,
    error: *mut c_char,
    error_len: usize,
    make: impl FnOnce() -> Result<Model, Failure>,
) -> PardynStatus {
    let made = if out.is_null() {
        Err(Failure::new(PardynStatus::NullArgument, "`model` (the handle's address) is NULL"))
    } else {
        guarded(make)
    };
    match made {
        Ok(model) => {
            let handle = Box::into_raw(Box::new(PardynModel { model, last_error: None }));
            // SAFETY: checked not NULL above; the caller's contract.
            unsafe { *out = handle };
            PardynStatus::Ok
        }
        Err(failure) => {
            // SAFETY: the caller's contract.
            unsafe { copy_message(&failure.message, error, error_len) };
            failure.status
        }
    }
}

/// The model of a TOML model file (`pardyn model` prints one to edit), or, for a path of the
/// form `preset:NAME`, the built-in preset (rcid, hexaglide, gough-stewart, servo-hexapod), as
/// the command line's `--model` reads it.
///
/// On success `*model` is a new handle, to be freed with `pardyn_model_free`. On an error,
/// `*model` is left as it was and the message (naming the file and the key) is copied into
/// `error`, truncated to `error_len` bytes with its NUL; `error` may be NULL.
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `model` NULL or writable; `error` NULL or
/// `error_len` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_model_from_file(
    path: *const c_char,
    model: *mut *mut PardynModel,
    error: *mut c_char,
    error_len: usize,
) -> PardynStatus {
    // SAFETY: the caller's contract.
    unsafe {
        new_model(model, error, error_len, || {
            let path = read_str(path, "path")?;
            if let Some(name) = path.strip_prefix("preset:") {
                return preset(name);
            }
            let text = std::fs::read_to_string(path).map_err(|e| {
                Failure::new(PardynStatus::ModelFile, format!("cannot read the model file {path}: {e}"))
            })?;
            Model::from_toml(&text).map_err(|e| {
                let status = status_of(&e);
                Failure::new(status, format!("model file {path}: {e}"))
            })
        })
    }
}

fn preset(name: &str) -> Result<Model, Failure> {
    Model::preset(name).map_err(|e| Failure::new(PardynStatus::InvalidArgument, e.to_string()))
}

/// The model of a model file's text (TOML). Otherwise as `pardyn_model_from_file`.
///
/// # Safety
/// As `pardyn_model_from_file`, with `toml` for `path`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_model_from_toml(
    toml: *const c_char,
    model: *mut *mut PardynModel,
    error: *mut c_char,
    error_len: usize,
) -> PardynStatus {
    // SAFETY: the caller's contract.
    unsafe { new_model(model, error, error_len, || Ok(Model::from_toml(read_str(toml, "toml")?)?)) }
}

/// A built-in preset by name: `rcid`, `hexaglide`, `gough-stewart`, `servo-hexapod`.
/// Otherwise as `pardyn_model_from_file`.
///
/// # Safety
/// As `pardyn_model_from_file`, with `name` for `path`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_model_preset(
    name: *const c_char,
    model: *mut *mut PardynModel,
    error: *mut c_char,
    error_len: usize,
) -> PardynStatus {
    // SAFETY: the caller's contract.
    unsafe { new_model(model, error, error_len, || preset(read_str(name, "name")?)) }
}

/// A new handle of the same model, for another thread (the model is copied; its last error
/// starts empty).
///
/// # Safety
/// `model` is NULL or a live handle; `copy` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_model_clone(
    model: *const PardynModel,
    copy: *mut *mut PardynModel,
) -> PardynStatus {
    // SAFETY: the caller's contract.
    let Some(source) = (unsafe { model.as_ref() }) else {
        return PardynStatus::NullArgument;
    };
    // SAFETY: the caller's contract.
    unsafe { new_model(copy, ptr::null_mut(), 0, || Ok(source.model.clone())) }
}

/// Frees a handle of `pardyn_model_from_file`, `_from_toml`, `_preset` or `_clone`. NULL is
/// ignored. Controllers made from it keep their own copy of the model.
///
/// # Safety
/// `model` is NULL or a live handle, not used again.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_model_free(model: *mut PardynModel) {
    if !model.is_null() {
        // SAFETY: made by Box::into_raw in new_model; the caller's contract.
        drop(unsafe { Box::from_raw(model) });
    }
}

/// The message of the handle's last failed call ("" after a success), valid until the next
/// call with the handle. NULL for a NULL handle.
///
/// # Safety
/// `model` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_model_last_error(model: *const PardynModel) -> *const c_char {
    // SAFETY: the caller's contract.
    match unsafe { model.as_ref() } {
        None => ptr::null(),
        Some(m) => m.last_error.as_deref().unwrap_or(c"").as_ptr(),
    }
}

/// A short description of a status (a `PardynStatus`), static ("outside the stroke"); "an
/// unknown status" for another value.
#[unsafe(no_mangle)]
pub extern "C" fn pardyn_status_name(status: i32) -> *const c_char {
    use PardynStatus as S;
    // Compared as integers: a value that is no variant must not become a Rust enum.
    let known = [
        S::Ok,
        S::NullArgument,
        S::InvalidArgument,
        S::ModelFile,
        S::InvalidModel,
        S::NonFinite,
        S::Unreachable,
        S::OutsideStroke,
        S::Singular,
        S::NotConverged,
        S::Overflow,
        S::Unsupported,
        S::Internal,
    ];
    let Some(status) = known.into_iter().find(|s| *s as i32 == status) else {
        return c"an unknown status".as_ptr();
    };
    let name: &'static CStr = match status {
        S::Ok => c"ok",
        S::NullArgument => c"a NULL argument",
        S::InvalidArgument => c"an invalid argument",
        S::ModelFile => c"the model file cannot be read",
        S::InvalidModel => c"an invalid model",
        S::NonFinite => c"an input is not finite",
        S::Unreachable => c"the pose is unreachable",
        S::OutsideStroke => c"outside the stroke",
        S::Singular => c"a singular pose",
        S::NotConverged => c"forward kinematics did not converge",
        S::Overflow => c"overflow",
        S::Unsupported => c"not written for this leg type",
        S::Internal => c"an internal error",
    };
    name.as_ptr()
}

/// pardyn's version, static ("0.1.0").
#[unsafe(no_mangle)]
pub extern "C" fn pardyn_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// The model's leg type, home pose, strokes, moving mass and characteristic length.
///
/// # Safety
/// `model` is NULL or a live handle; `info` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_model_info(
    model: *mut PardynModel,
    info: *mut PardynModelInfo,
) -> PardynStatus {
    // SAFETY: the caller's contract.
    unsafe {
        with_model(model, |m| {
            if info.is_null() {
                return Err(Failure::new(PardynStatus::NullArgument, "`info` is NULL"));
            }
            let kind = match m.kind() {
                LegKind::Pus => PardynLegKind::Pus,
                LegKind::Ups => PardynLegKind::Ups,
                LegKind::Rus => PardynLegKind::Rus,
            };
            let home = m.home_pose();
            *info = PardynModelInfo {
                kind,
                home: std::array::from_fn(|i| home[i]),
                stroke_min: std::array::from_fn(|i| m.stroke(i)[0]),
                stroke_max: std::array::from_fn(|i| m.stroke(i)[1]),
                moving_mass: m.moving_mass(),
                characteristic_length: m.mechanism().characteristic_length,
            };
            Ok(())
        })
    }
}

/// Inverse kinematics: the actuator coordinates `q` (m; rad for a 6-RUS crank) of the pose `x`,
/// each in its stroke and away from the leg singularities.
///
/// # Safety
/// `model` is NULL or a live handle; `x` NULL or 6 readable doubles; `q` NULL or 6 writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_inverse_kinematics(
    model: *mut PardynModel,
    x: *const f64,
    q: *mut f64,
) -> PardynStatus {
    // SAFETY: the caller's contract.
    unsafe {
        with_model(model, |m| {
            let x = read6(x, "x")?;
            need(q, "q")?;
            let l = pardyn::inverse_kinematics(m, &x)?;
            write(q, l.as_slice());
            Ok(())
        })
    }
}

/// Forward kinematics: the pose `x` of the actuator coordinates `q`, by Newton's method from
/// `guess` (NULL: the home pose) to 1e-12 m in q, in at most 50 iterations; the result is the
/// assembly mode Newton reaches from the guess, verified by its residual. In a loop, pass the
/// previous cycle's pose.
///
/// # Safety
/// `model` is NULL or a live handle; `q` and `guess` NULL or 6 readable doubles; `x` NULL or 6
/// writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_forward_kinematics(
    model: *mut PardynModel,
    q: *const f64,
    guess: *const f64,
    x: *mut f64,
) -> PardynStatus {
    // SAFETY: the caller's contract.
    unsafe {
        with_model(model, |m| {
            let q = read6(q, "q")?;
            let guess = read6_optional(guess, "guess")?.unwrap_or_else(|| m.home_pose());
            need(x, "x")?;
            let options = pardyn::kinematics::ForwardKinematicsOptions::default();
            let pose = pardyn::kinematics::forward_kinematics_from(m, &q, &guess, &options)?;
            write(x, pose.as_slice());
            Ok(())
        })
    }
}

/// The Jacobians at the pose `x`, 6 × 6 row-major: `j_c` maps the platform's twist [v; ω] (in
/// {B}) to the actuator rates, q̇ = J_C [v; ω] (eq. 5), and `j_e` the pose rates, q̇ = J_E ẋ
/// (eq. 6). Either may be NULL when it is not wanted.
///
/// # Safety
/// `model` is NULL or a live handle; `x` NULL or 6 readable doubles; `j_c` and `j_e` NULL or 36
/// writable doubles each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_jacobians(
    model: *mut PardynModel,
    x: *const f64,
    j_c: *mut f64,
    j_e: *mut f64,
) -> PardynStatus {
    // SAFETY: the caller's contract.
    unsafe {
        with_model(model, |m| {
            let x = read6(x, "x")?;
            let pk = pardyn::kinematics::PoseKinematics::new(m, &x)?;
            if !j_c.is_null() {
                write_row_major(j_c, &pk.j_c);
            }
            if !j_e.is_null() {
                write_row_major(j_e, &pk.j_e());
            }
            Ok(())
        })
    }
}

/// Inverse dynamics: the actuator forces `tau` (N; N·m for a 6-RUS crank) that give the
/// platform the motion (x, ẋ, ẍ) under an external `wrench` [F; M] on the platform (in {B}, at
/// its centre; NULL: none), with the model's friction and drives. The fast path: no allocation.
///
/// # Safety
/// `model` is NULL or a live handle; `x`, `x_dot`, `x_ddot`, `wrench` NULL or 6 readable
/// doubles; `tau` NULL or 6 writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_inverse_dynamics(
    model: *mut PardynModel,
    x: *const f64,
    x_dot: *const f64,
    x_ddot: *const f64,
    wrench: *const f64,
    tau: *mut f64,
) -> PardynStatus {
    // SAFETY: the caller's contract.
    unsafe {
        with_model(model, |m| {
            let (x, x_dot, x_ddot) = (read6(x, "x")?, read6(x_dot, "x_dot")?, read6(x_ddot, "x_ddot")?);
            let wrench = read6_optional(wrench, "wrench")?;
            need(tau, "tau")?;
            let forces = pardyn::inverse_dynamics_fast(m, &x, &x_dot, &x_ddot, wrench.as_ref())?;
            write(tau, forces.as_slice());
            Ok(())
        })
    }
}

/// Forward dynamics: the platform's acceleration `x_ddot` at (x, ẋ) under the actuator forces
/// `tau` and an external `wrench` (NULL: none). The fast path: no allocation.
///
/// # Safety
/// `model` is NULL or a live handle; `x`, `x_dot`, `tau`, `wrench` NULL or 6 readable doubles;
/// `x_ddot` NULL or 6 writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_forward_dynamics(
    model: *mut PardynModel,
    x: *const f64,
    x_dot: *const f64,
    tau: *const f64,
    wrench: *const f64,
    x_ddot: *mut f64,
) -> PardynStatus {
    // SAFETY: the caller's contract.
    unsafe {
        with_model(model, |m| {
            let (x, x_dot, tau) = (read6(x, "x")?, read6(x_dot, "x_dot")?, read6(tau, "tau")?);
            let wrench = read6_optional(wrench, "wrench")?;
            need(x_ddot, "x_ddot")?;
            let acc = pardyn::forward_dynamics_fast(m, &x, &x_dot, &tau, wrench.as_ref())?;
            write(x_ddot, acc.as_slice());
            Ok(())
        })
    }
}

/// A controller of `kind` (a `PardynControllerKind`) for the model with `gains` (NULL: the
/// model's defaults; see `PardynGains`). On success `*controller` is a new handle, to be freed with
/// `pardyn_controller_free`; on an error the model's last error names the gain.
///
/// # Safety
/// `model` is NULL or a live handle; `gains` NULL or readable; `controller` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_controller_new(
    model: *mut PardynModel,
    kind: i32,
    gains: *const PardynGains,
    controller: *mut *mut PardynController,
) -> PardynStatus {
    // SAFETY: the caller's contract.
    unsafe {
        with_model(model, |m| {
            if controller.is_null() {
                return Err(Failure::new(PardynStatus::NullArgument, "`controller` is NULL"));
            }
            let gains = gains.as_ref().copied().unwrap_or_default();
            let bit = |b: u32, v: f64| (gains.set & b != 0).then_some(v);
            let lib_gains = Gains {
                kp: bit(PARDYN_GAIN_KP, gains.kp),
                kd: bit(PARDYN_GAIN_KD, gains.kd),
                stiffness: bit(PARDYN_GAIN_STIFFNESS, gains.stiffness),
                damping: bit(PARDYN_GAIN_DAMPING, gains.damping),
                mass: bit(PARDYN_GAIN_MASS, gains.mass),
            };
            // Compared as integers: a value that is no variant must not become a Rust enum.
            use PardynControllerKind as K;
            let kind = [
                (K::ComputedTorque, ControllerKind::ComputedTorque),
                (K::ActuatorPd, ControllerKind::ActuatorPd),
                (K::Impedance, ControllerKind::Impedance),
                (K::Feedforward, ControllerKind::Feedforward),
            ]
            .into_iter()
            .find(|(k, _)| *k as i32 == kind)
            .map(|(_, lib)| lib)
            .ok_or_else(|| {
                Failure::new(
                    PardynStatus::InvalidArgument,
                    format!("`kind` {kind} is no PardynControllerKind (0 to 3)"),
                )
            })?;
            let made = build_controller(m, kind, &lib_gains)?;
            *controller = Box::into_raw(Box::new(PardynController { controller: made, last_error: None }));
            Ok(())
        })
    }
}

/// One control step at time `t` (s): the actuator forces `tau` from the measured pose and rate
/// (`x`, `x_dot`), the reference (`x_ref`, `x_dot_ref`, `x_ddot_ref`) and the wrench the
/// platform's force/torque sensor measures (NULL: none). The same implementation as `pardyn
/// simulate` and `pardyn control`; limits and safety checks are the caller's (or the loop's).
///
/// # Safety
/// `controller` is NULL or a live handle used by this thread alone; every array NULL or 6
/// doubles (`tau` writable).
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn pardyn_controller_step(
    controller: *mut PardynController,
    t: f64,
    x: *const f64,
    x_dot: *const f64,
    x_ref: *const f64,
    x_dot_ref: *const f64,
    x_ddot_ref: *const f64,
    wrench: *const f64,
    tau: *mut f64,
) -> PardynStatus {
    // SAFETY: the caller's contract.
    let Some(handle) = (unsafe { controller.as_mut() }) else {
        return PardynStatus::NullArgument;
    };
    let law = &mut handle.controller;
    let outcome = guarded(|| {
        // SAFETY: the caller's contract.
        let (state, reference, wrench) = unsafe {
            let state = State { x: read6(x, "x")?, x_dot: read6(x_dot, "x_dot")? };
            let reference = Sample {
                x: read6(x_ref, "x_ref")?,
                x_dot: read6(x_dot_ref, "x_dot_ref")?,
                x_ddot: read6(x_ddot_ref, "x_ddot_ref")?,
            };
            (state, reference, read6_optional(wrench, "wrench")?.unwrap_or_else(Vector6::zeros))
        };
        need(tau, "tau")?;
        if !t.is_finite() {
            return Err(Error::NonFinite { field: "t", value: t }.into());
        }
        let forces = law.control(&Measurement {
            t,
            state: &state,
            reference: &reference,
            wrench: &wrench,
            kinematics: None,
        })?;
        // SAFETY: checked not NULL; the caller's contract.
        unsafe { write(tau, forces.as_slice()) };
        Ok(())
    });
    record(&mut handle.last_error, outcome)
}

/// The message of the controller's last failed step ("" after a success), valid until its next
/// call. NULL for a NULL handle.
///
/// # Safety
/// `controller` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_controller_last_error(controller: *const PardynController) -> *const c_char {
    // SAFETY: the caller's contract.
    match unsafe { controller.as_ref() } {
        None => ptr::null(),
        Some(c) => c.last_error.as_deref().unwrap_or(c"").as_ptr(),
    }
}

/// Frees a controller. NULL is ignored.
///
/// # Safety
/// `controller` is NULL or a live handle, not used again.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pardyn_controller_free(controller: *mut PardynController) {
    if !controller.is_null() {
        // SAFETY: made by Box::into_raw in pardyn_controller_new; the caller's contract.
        drop(unsafe { Box::from_raw(controller) });
    }
}
