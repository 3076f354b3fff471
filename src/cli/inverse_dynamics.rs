//! `pardyn inverse-dynamics`: pose, velocity and acceleration (and optionally an external wrench)
//! → actuator forces `tau1..tau6` and the actuator motion `l, dl, ddl`; `--breakdown` adds the
//! share of each body group, of gravity and of the wrench.

use anyhow::Result;
use clap::Args;

use pardyn::{Workspace, inverse_dynamics};

use super::table::{ACCEL, Layout, POSE, RATE, WRENCH, numbered, process};
use super::{Io, six};

/// Arguments of `pardyn inverse-dynamics`.
#[derive(Debug, Args)]
pub struct InverseDynamicsArgs {
    #[command(flatten)]
    io: Io,
    /// Also write the share of each part of the model: tau_platform1..6, then the inertial share
    /// of each leg body group of the type (6-PUS tau_actuators, tau_links_translation,
    /// tau_links_rotation; 6-UPS tau_cylinders, tau_pistons; 6-RUS tau_cranks,
    /// tau_links_translation, tau_links_rotation), tau_gravity1..6, tau_wrench1..6.
    #[arg(long)]
    breakdown: bool,
}

/// The column prefixes written by `--breakdown` for a model whose leg body groups are `groups`.
pub fn breakdown_columns(groups: &[&str]) -> Vec<String> {
    let mut out = vec!["tau_platform".to_string()];
    out.extend(groups.iter().map(|g| format!("tau_{g}")));
    out.extend(["tau_gravity".to_string(), "tau_wrench".to_string()]);
    out
}

/// Runs the subcommand.
pub fn run(args: &InverseDynamicsArgs) -> Result<()> {
    let model = args.io.model()?;
    let mut outputs = numbered("tau");
    for prefix in ["l", "dl", "ddl"] {
        outputs.extend(numbered(prefix));
    }
    let groups = model.mechanism().groups();
    if args.breakdown {
        for prefix in breakdown_columns(groups) {
            outputs.extend(numbered(&prefix));
        }
    }
    let layout = Layout { required: [POSE, RATE, ACCEL].concat(), optional: vec![WRENCH.to_vec()], outputs };
    let mut ws = Workspace::new(&model);
    process(args.io.reader()?, args.io.writer()?, &layout, |row| {
        let v = row.values();
        let wrench = row.group(0).map(|w| six(w, 0));
        let f = *inverse_dynamics(&model, &mut ws, &six(v, 0), &six(v, 6), &six(v, 12), wrench.as_ref())?;
        let mut out = Vec::with_capacity(60);
        for part in [&f.tau, &ws.pose.l, &ws.rates.l_dot, &ws.l_ddot] {
            out.extend_from_slice(part.as_slice());
        }
        if args.breakdown {
            out.extend_from_slice(f.platform.as_slice());
            for part in &f.legs[..groups.len()] {
                out.extend_from_slice(part.as_slice());
            }
            out.extend_from_slice(f.gravity.as_slice());
            out.extend_from_slice(f.wrench.as_slice());
        }
        Ok(out)
    })
}
