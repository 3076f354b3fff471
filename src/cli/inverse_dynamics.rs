//! `pardyn inverse-dynamics`: pose, velocity and acceleration (and optionally an external wrench)
//! → actuator forces `tau1..tau6` and the actuator motion `l, dl, ddl`; `--breakdown` adds the
//! share of each body group, of gravity and of the wrench; `--motor` the drives' motor torque,
//! speed, current, voltage, powers and copper loss.

use anyhow::Result;
use clap::Args;

use pardyn::dynamics::fast::inverse_dynamics_with_motion;
use pardyn::{Workspace, inverse_dynamics};

use super::table::{ACCEL, Layout, POSE, RATE, WRENCH, numbered};
use super::{RowIo, six};

/// Arguments of `pardyn inverse-dynamics`.
#[derive(Debug, Args)]
pub struct InverseDynamicsArgs {
    #[command(flatten)]
    io: RowIo,
    /// Also write the share of each part of the model: tau_platform1..6, then the inertial share
    /// of each leg body group of the type (6-PUS tau_actuators, tau_links_translation,
    /// tau_links_rotation; 6-UPS tau_cylinders, tau_pistons; 6-RUS tau_cranks,
    /// tau_links_translation, tau_links_rotation), tau_gravity1..6, tau_wrench1..6, where the
    /// model has a [friction] section tau_friction1..6 and, where its [drive] has rotor inertia,
    /// tau_rotors1..6 (the rotors' J_r q̈).
    #[arg(long)]
    breakdown: bool,
    /// Also write each drive's motor ([drive] section: needs torque_constant and resistance):
    /// motor_torque1..6 (N·m), motor_speed1..6 (rad/s), current1..6 (A), voltage1..6 (V),
    /// mechanical_power1..6 (the motor shaft's, W), electrical_power1..6 (W, negative while it
    /// regenerates) and copper_loss1..6 (W).
    #[arg(long)]
    motor: bool,
}

/// The `--motor` columns, in order, with the field of [`pardyn::drive::MotorPoint`] each writes.
const MOTOR_COLUMNS: [&str; 7] = [
    "motor_torque",
    "motor_speed",
    "current",
    "voltage",
    "mechanical_power",
    "electrical_power",
    "copper_loss",
];

fn motor_values(m: &pardyn::drive::MotorPoint) -> [f64; 7] {
    [m.torque, m.speed, m.current, m.voltage, m.mechanical_power, m.electrical_power, m.copper_loss]
}

/// Runs the subcommand.
pub fn run(args: &InverseDynamicsArgs) -> Result<()> {
    let model = args.io.model.load()?;
    let max_condition = args.io.condition_bound()?;
    let mut outputs = numbered("tau");
    for prefix in ["l", "dl", "ddl"] {
        outputs.extend(numbered(prefix));
    }
    if args.breakdown {
        let zero = pardyn::ActuatorForces::<f64>::default();
        for (name, _) in zero.shares(&model) {
            outputs.extend(numbered(&format!("tau_{name}")));
        }
    }
    let drive = if args.motor {
        let drive = model.drive().ok_or_else(|| {
            anyhow::anyhow!("--motor needs the model's [drive] section (ratio, torque_constant, resistance)")
        })?;
        pardyn::drive::Duty::new(drive)
            .map_err(|k| anyhow::anyhow!("--motor needs drive.{} in the model's [drive] section", k.0))?;
        for name in MOTOR_COLUMNS {
            outputs.extend(numbered(name));
        }
        Some(drive)
    } else {
        None
    };
    // The motor columns of a row after its other outputs.
    let motors = |out: &mut [f64], tau: &nalgebra::Vector6<f64>, q_dot: &nalgebra::Vector6<f64>| {
        let Some(d) = drive else { return };
        let start = out.len() - 6 * MOTOR_COLUMNS.len();
        let points = d.motors(tau, q_dot).expect("checked above");
        for (i, p) in points.iter().enumerate() {
            for (k, v) in motor_values(p).into_iter().enumerate() {
                out[start + 6 * k + i] = v;
            }
        }
    };
    let layout = Layout {
        required: [POSE, RATE, ACCEL].concat(),
        optional: vec![WRENCH.to_vec()],
        outputs,
        ..Default::default()
    };
    args.io.run(
        &layout,
        || Workspace::new(&model),
        |ws, row, out| {
            let v = row.values();
            let wrench = row.group(0).map(|w| six(w, 0));
            let (x, x_dot, x_ddot) = (six(v, 0), six(v, 6), six(v, 12));
            if !args.breakdown {
                // The fast path, with the actuators' motion it computes on its way.
                let (tau, m) = inverse_dynamics_with_motion(
                    &model,
                    &x,
                    &x_dot,
                    &x_ddot,
                    wrench.as_ref(),
                    max_condition,
                )?;
                for (slot, part) in out.chunks_exact_mut(6).zip([&tau, &m.q, &m.q_dot, &m.q_ddot]) {
                    slot.copy_from_slice(part.as_slice());
                }
                motors(out, &tau, &m.q_dot);
                return Ok(());
            }
            let f = *inverse_dynamics(&model, ws, &x, &x_dot, &x_ddot, wrench.as_ref())?;
            ws.pose.check_condition(max_condition)?;
            let parts = [&f.tau, &ws.pose.l, &ws.rates.l_dot, &ws.l_ddot];
            let breakdown = f.shares(&model).map(|(_, share)| share);
            for (slot, part) in out.chunks_exact_mut(6).zip(parts.into_iter().chain(breakdown)) {
                slot.copy_from_slice(part.as_slice());
            }
            motors(out, &f.tau, &ws.rates.l_dot);
            Ok(())
        },
    )
}
