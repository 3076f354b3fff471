//! `pardyn capability`: per pose `x,y,z,psi,theta,phi`, the conditioning index, the Type-II and
//! Type-I measures, and, for the actuator ratings given, the worst-direction force, moment,
//! speeds and the resolution errors ([`pardyn::analysis::capability`]).

use anyhow::{Result, bail};
use clap::Args;

use pardyn::PoseKinematics;
use pardyn::analysis::{self, Extreme};

use super::table::{Layout, POSE};
use super::{RowIo, six};

/// Arguments of `pardyn capability`.
#[derive(Debug, Args)]
pub struct CapabilityArgs {
    #[command(flatten)]
    io: RowIo,
    /// Actuator force limit (N, or N·m for 6-RUS), one value or six: adds the largest pure force
    /// through P and moment about P in their worst directions (`force, force_ux..uz, force_leg`,
    /// `moment, …`). Default: `force` in the model file's `[limits]`.
    #[arg(long, value_name = "TAU")]
    force_limit: Option<String>,
    /// Actuator speed limit (m/s, or rad/s for 6-RUS), one value or six: adds the largest
    /// translation and angular speed in their worst directions (`speed, …`, `angular_speed, …`).
    /// Default: `speed` in the model file's `[limits]`.
    #[arg(long, value_name = "QDOT")]
    speed_limit: Option<String>,
    /// Actuator position resolution (m, or rad for 6-RUS), one value or six: adds the largest
    /// position and orientation errors it allows (`position_error` m, `orientation_error` rad).
    /// Default: `resolution` in the model file's `[limits]`.
    #[arg(long, value_name = "DQ")]
    resolution: Option<String>,
    /// With `--force-limit`: the actuators first hold the robot's own weight at rest, and the
    /// force and moment are what is left, in a signed worst direction; adds `payload` (kg, the
    /// largest mass at P held at rest) and `payload_leg`.
    #[arg(long)]
    hold_weight: bool,
}

fn extreme_columns(name: &str) -> Vec<String> {
    ["", "_ux", "_uy", "_uz", "_leg"].iter().map(|s| format!("{name}{s}")).collect()
}

fn push_extreme(out: &mut Vec<f64>, e: Option<Extreme>) {
    if let Some(e) = e {
        out.extend([e.value, e.direction.x, e.direction.y, e.direction.z, e.leg as f64]);
    }
}

/// Runs the subcommand.
pub fn run(args: &CapabilityArgs) -> Result<()> {
    let model = args.io.model.load()?;
    let limits = super::ratings(
        &model,
        args.force_limit.as_deref(),
        args.speed_limit.as_deref(),
        args.resolution.as_deref(),
        args.hold_weight,
    )?;
    if limits.force.is_none() && limits.speed.is_none() && limits.resolution.is_none() {
        bail!(
            "give at least one rating: --force-limit, --speed-limit or --resolution, or a [limits] section in \
             the model file"
        );
    }
    let mut outputs: Vec<String> = ["condition", "line_condition", "leg_measure", "leg_measure_leg"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    if limits.force.is_some() {
        outputs.extend(extreme_columns("force"));
        outputs.extend(extreme_columns("moment"));
        if limits.gives_payload(&model) {
            outputs.extend(["payload".to_string(), "payload_leg".to_string()]);
        }
    }
    if limits.speed.is_some() {
        outputs.extend(extreme_columns("speed"));
        outputs.extend(extreme_columns("angular_speed"));
    }
    if limits.resolution.is_some() {
        outputs.extend(["position_error".to_string(), "orientation_error".to_string()]);
    }
    let layout = Layout { required: POSE.to_vec(), optional: vec![], outputs, ..Default::default() };
    args.io.run(
        &layout,
        || Vec::with_capacity(32),
        |values, row, out| {
            let pk = PoseKinematics::new(&model, &six(row.values(), 0))?;
            let c = analysis::conditioning(&model, &pk);
            let cap = analysis::capability(&model, &pk, &limits);
            let (leg, measure) = c.weakest_leg();
            values.clear();
            values.extend([c.condition, c.line_condition, measure, leg as f64]);
            push_extreme(values, cap.force);
            push_extreme(values, cap.moment);
            values.extend(cap.payload.iter().flat_map(|&(mass, leg)| [mass, leg as f64]));
            push_extreme(values, cap.speed);
            push_extreme(values, cap.angular_speed);
            values.extend(cap.position_error);
            values.extend(cap.orientation_error);
            out.copy_from_slice(values);
            Ok(())
        },
    )
}
