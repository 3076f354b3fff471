//! `pardyn forward-kinematics`: actuator positions `l1..l6` → pose `x,y,z,psi,theta,phi`, by
//! Newton–Raphson from the home pose, or from the guess columns `x..phi` when the input has them;
//! with `--all`, every real assembly mode, one output row each
//! ([`pardyn::kinematics::assembly`]).

use anyhow::Result;
use clap::Args;

use pardyn::kinematics::assembly::assembly_modes;
use pardyn::kinematics::{ForwardKinematicsOptions, forward_kinematics_from};

use super::table::{Layout, POSE, numbered};
use super::{RowIo, six};

/// Whether the note on a special instance has been written (once per run).
static WARNED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Arguments of `pardyn forward-kinematics`.
#[derive(Debug, Args)]
pub struct ForwardKinematicsArgs {
    #[command(flatten)]
    io: RowIo,
    /// Convergence tolerance on max |l_i(x) − l_i|, m.
    #[arg(long, default_value_t = 1e-12)]
    tolerance: f64,
    /// Every real assembly mode: one row per solution, with `solution` (1, 2, … in order of the
    /// distance from home), `branch_ok` (1 where every leg's elbow is the model's, so that inverse
    /// kinematics gives l back), `condition` (the conditioning index) and `residual` (m). A row
    /// with no real solution writes none. Poses near a singularity are written too.
    #[arg(long, conflicts_with = "tolerance")]
    all: bool,
}

/// Runs the subcommand.
pub fn run(args: &ForwardKinematicsArgs) -> Result<()> {
    if !(args.tolerance.is_finite() && args.tolerance > 0.0) {
        anyhow::bail!("--tolerance must be a positive number of metres, got {}", args.tolerance);
    }
    let model = args.io.model.load()?;
    let names = numbered("l");
    if args.all {
        let mut outputs: Vec<String> = vec!["solution".into()];
        outputs.extend(POSE.iter().map(|s| s.to_string()));
        outputs.extend(["branch_ok", "condition", "residual"].map(String::from));
        let layout =
            Layout { required: names.iter().map(String::as_str).collect(), optional: vec![], outputs };
        return args.io.run_rows(
            &layout,
            || (),
            |_, row, values| {
                let (modes, solutions) = assembly_modes(&model, &six(row.values(), 0))?;
                if solutions.lost > 0 && !WARNED.swap(true, std::sync::atomic::Ordering::Relaxed) {
                    eprintln!(
                        "pardyn: note: {} of the 40 paths of a general 6-6 platform went to infinity or met \
                         for this model (its joints are symmetric or coplanar, so it has fewer \
                         isolated solutions); the modes written are every real one the paths reach, \
                         and each is certified",
                        solutions.lost
                    );
                }
                for (k, m) in modes.iter().enumerate() {
                    values.push((k + 1) as f64);
                    values.extend(m.x.iter());
                    values.extend([m.branch_ok as u8 as f64, m.condition, m.assembly.residual]);
                }
                Ok(())
            },
        );
    }
    let layout = Layout {
        required: names.iter().map(String::as_str).collect(),
        optional: vec![POSE.to_vec()],
        outputs: POSE.iter().map(|s| s.to_string()).collect(),
    };
    let options = ForwardKinematicsOptions { tolerance: args.tolerance, ..Default::default() };
    args.io.run(
        &layout,
        || (),
        |_, row, out| {
            let guess = row.group(0).map_or(model.home_pose(), |g| six(g, 0));
            let x = forward_kinematics_from(&model, &six(row.values(), 0), &guess, &options)?;
            out.copy_from_slice(x.as_slice());
            Ok(())
        },
    )
}
