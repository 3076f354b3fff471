//! pardyn-core on bare metal: the RCID as a `static` (in flash, no file, no allocator) and the
//! body of a 1 kHz control loop, run for one second of a reference motion under QEMU.
//!
//! Each cycle: the reference pose and its rates at t (a 5 mm circle with a 0.1 rad turn about
//! z, at 1 Hz); inverse kinematics and the actuators' rates of the reference; the inverse
//! dynamics (the feedforward force); and an actuator PD about the reference with the
//! feedforward on top, τ = τ_ff + K_p (q_r − q) + K_d (q̇_r − q̇), from the measured actuators
//! (here the previous cycle's reference, as a robot one period behind). Every 50th cycle prints
//! one CSV row through semihosting: the state, then `fw_tau*` (the inverse dynamics), `fw_l*`
//! (the actuator positions) and `cmd*` (the PD's command). `.ci/run` feeds the rows to `pardyn
//! inverse-dynamics` and compares `fw_tau*` and `fw_l*` with its `tau*` and `l*`.
//!
//! To run it: `cargo run --release` here (with Debian's qemu-system-arm and rustup's
//! thumbv7em-none-eabihf target). To put it on a board: the board's memory.x, and the robot's
//! model in `RCID`'s place (`pardyn model --preset NAME` prints a preset's numbers).

#![no_std]
#![no_main]

use core::fmt::{self, Write};

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use nalgebra::{Matrix3, Vector3, Vector6};
use pardyn_core::dynamics::fast::inverse_dynamics_with_motion;
use pardyn_core::legs::{Legs, Link, Mechanism, PusLeg};
use pardyn_core::platform::Platform;
use pardyn_core::{Model, Result, math};

/// The RCID (Lopes & Almeida 2008, Table 1; `pardyn model --preset rcid`): six vertical rails,
/// 97.98 mm links, 70 mm strokes, a 0.6 kg platform.
static RCID: Model = Model::new(
    Mechanism {
        legs: Legs::Pus([
            leg([0.07727406610312547, 0.02070552360820166], [0.020000000000000004, 0.034641016151377546]),
            leg([-0.020705523608201652, 0.07727406610312547], [0.020000000000000004, 0.034641016151377546]),
            leg([-0.056568542494923796, 0.05656854249492381], [-0.04, 4.898587196589413e-18]),
            leg([-0.05656854249492383, -0.05656854249492377], [-0.04, 4.898587196589413e-18]),
            leg([-0.02070552360820172, -0.07727406610312545], [0.020000000000000004, -0.034641016151377546]),
            leg([0.07727406610312547, -0.02070552360820166], [0.020000000000000004, -0.034641016151377546]),
        ]),
        // ℓ, the mean distance of the platform joints from P (r_P): it scales the conditioning
        // checks only.
        characteristic_length: 0.04,
        home: Vector6::new(0.0, 0.0, 0.11326598111308579, 0.0, 0.0, 0.0),
        joint_axes: [Vector3::new(0.0, 0.0, 0.0); 6],
    },
    Platform {
        mass: 0.6,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0004, 0.0, 0.0, 0.0, 0.0004, 0.0, 0.0, 0.0, 0.00075),
    },
    Vector3::new(0.0, 0.0, -9.81),
    None,
    None,
);

/// One RCID leg: its rail point b_i and platform joint p_i (x, y; both in their planes).
const fn leg(base: [f64; 2], platform: [f64; 2]) -> PusLeg {
    PusLeg {
        base: Vector3::new(base[0], base[1], 0.0),
        rail: Vector3::new(0.0, 0.0, 1.0),
        platform: Vector3::new(platform[0], platform[1], 0.0),
        stroke: [0.0, 0.07],
        elbow: 1.0,
        slider_mass: 0.15,
        link: Link::new(0.09798, 0.05, 0.04899, [1e-6, 4e-5]),
        joint_axis: None,
    }
}

/// The loop's rate, Hz.
const RATE: f64 = 1000.0;
/// Actuator PD gains: N/m and N·s/m (about 14 Hz on the RCID's 0.25 kg per actuator).
const KP: f64 = 3000.0;
const KD: f64 = 40.0;

/// The reference at t: pose, rates and accelerations (closed form).
fn reference(t: f64) -> [Vector6<f64>; 3] {
    let (r, a, w) = (0.005, 0.1, 2.0 * core::f64::consts::PI);
    let (s, c) = math::sin_cos(w * t);
    let z = RCID.home_pose()[2];
    [
        Vector6::new(r * s, r * c - r, z, a * s, 0.0, 0.0),
        Vector6::new(r * w * c, -r * w * s, 0.0, a * w * c, 0.0, 0.0),
        Vector6::new(-r * w * w * s, -r * w * w * c, 0.0, -a * w * w * s, 0.0, 0.0),
    ]
}

/// What one cycle computes.
struct Cycle {
    tau_ff: Vector6<f64>,
    q_ref: Vector6<f64>,
    q_dot_ref: Vector6<f64>,
    command: Vector6<f64>,
}

/// The loop body: the reference's actuator motion and feedforward, and the PD command from the
/// measured actuators. No allocation, no panic: an unreachable or singular reference is an
/// error for the caller's safe action.
fn cycle(model: &Model, t: f64, q: &Vector6<f64>, q_dot: &Vector6<f64>) -> Result<Cycle> {
    let [x, x_dot, x_ddot] = reference(t);
    let (tau_ff, motion) = inverse_dynamics_with_motion(model, &x, &x_dot, &x_ddot, None, f64::INFINITY)?;
    let command = tau_ff + (motion.q - q) * KP + (motion.q_dot - q_dot) * KD;
    Ok(Cycle { tau_ff, q_ref: motion.q, q_dot_ref: motion.q_dot, command })
}

/// One CSV row's text, on the stack.
struct Line {
    bytes: [u8; 1024],
    len: usize,
}

impl Write for Line {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        let slot = self.bytes.get_mut(self.len..end).ok_or(fmt::Error)?;
        slot.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

fn row(t: f64, state: &[Vector6<f64>; 3], c: &Cycle) -> Result<(), fmt::Error> {
    let mut line = Line { bytes: [0; 1024], len: 0 };
    // `{:e}` is the shortest text that reads back as the same double.
    write!(line, "{t:e}")?;
    for v in state.iter().chain([&c.tau_ff, &c.q_ref, &c.command]) {
        for e in v.iter() {
            write!(line, ",{e:e}")?;
        }
    }
    hprintln!("{}", core::str::from_utf8(&line.bytes[..line.len]).map_err(|_| fmt::Error)?);
    Ok(())
}

#[entry]
// Semihosting's exit ends QEMU; on a board without a debugger the core halts in the loop.
#[allow(clippy::empty_loop)]
fn main() -> ! {
    hprintln!(
        "t,x,y,z,psi,theta,phi,dx,dy,dz,dpsi,dtheta,dphi,ddx,ddy,ddz,ddpsi,ddtheta,ddphi,\
         fw_tau1,fw_tau2,fw_tau3,fw_tau4,fw_tau5,fw_tau6,fw_l1,fw_l2,fw_l3,fw_l4,fw_l5,fw_l6,\
         cmd1,cmd2,cmd3,cmd4,cmd5,cmd6"
    );
    // The measured actuators: the reference one period behind, starting on it.
    let mut status = debug::EXIT_SUCCESS;
    let (mut q, mut q_dot) = match cycle(&RCID, 0.0, &Vector6::zeros(), &Vector6::zeros()) {
        Ok(c) => (c.q_ref, c.q_dot_ref),
        Err(_) => (Vector6::zeros(), Vector6::zeros()),
    };
    for k in 0..=1000u32 {
        let t = f64::from(k) / RATE;
        match cycle(&RCID, t, &q, &q_dot) {
            Ok(c) => {
                if k % 50 == 0 && row(t, &reference(t), &c).is_err() {
                    status = debug::EXIT_FAILURE;
                }
                (q, q_dot) = (c.q_ref, c.q_dot_ref);
            }
            Err(e) => {
                // The loop's safe action would start here; the example stops.
                hprintln!("cycle {}: {}", k, e);
                status = debug::EXIT_FAILURE;
                break;
            }
        }
    }
    debug::exit(status);
    loop {}
}

#[panic_handler]
#[allow(clippy::empty_loop)]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panic: {}", info);
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}
