//! `pardyn inverse-dynamics`: pose, velocity and acceleration (and optionally an external wrench)
//! → actuator forces `tau1..tau6` and the actuator motion `l, dl, ddl`; `--breakdown` adds the
//! share of each body group, of gravity and of the wrench.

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
    /// tau_links_translation, tau_links_rotation), tau_gravity1..6, tau_wrench1..6 and, where the
    /// model has a [friction] section, tau_friction1..6.
    #[arg(long)]
    breakdown: bool,
}

/// Runs the subcommand.
pub fn run(args: &InverseDynamicsArgs) -> Result<()> {
    let model = args.io.model.load()?;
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
    let layout = Layout { required: [POSE, RATE, ACCEL].concat(), optional: vec![WRENCH.to_vec()], outputs };
    args.io.run(
        &layout,
        || Workspace::new(&model),
        |ws, row, out| {
            let v = row.values();
            let wrench = row.group(0).map(|w| six(w, 0));
            let (x, x_dot, x_ddot) = (six(v, 0), six(v, 6), six(v, 12));
            if !args.breakdown {
                // The fast path, with the actuators' motion it computes on its way.
                let (tau, m) = inverse_dynamics_with_motion(&model, &x, &x_dot, &x_ddot, wrench.as_ref())?;
                for (slot, part) in out.chunks_exact_mut(6).zip([&tau, &m.q, &m.q_dot, &m.q_ddot]) {
                    slot.copy_from_slice(part.as_slice());
                }
                return Ok(());
            }
            let f = *inverse_dynamics(&model, ws, &x, &x_dot, &x_ddot, wrench.as_ref())?;
            let parts = [&f.tau, &ws.pose.l, &ws.rates.l_dot, &ws.l_ddot];
            let breakdown = f.shares(&model).map(|(_, share)| share);
            for (slot, part) in out.chunks_exact_mut(6).zip(parts.into_iter().chain(breakdown)) {
                slot.copy_from_slice(part.as_slice());
            }
            Ok(())
        },
    )
}
