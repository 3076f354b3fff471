//! `pardyn forward-kinematics`: actuator positions `l1..l6` → pose `x,y,z,psi,theta,phi`, by
//! Newton–Raphson from the home pose, or from the guess columns `x..phi` when the input has them;
//! with `--all`, every real assembly mode, one output row each
//! ([`pardyn::kinematics::assembly`]). The solution is the guess's assembly mode, found by
//! continuation from the guess's own leg lengths ([`pardyn::kinematics::forward_kinematics_in_mode`]);
//! the column `same_mode` is 1 for it, and 0 where the path meets a platform singularity and the
//! solution is Newton's, possibly of another mode; `--strict` makes that an error.

use anyhow::Result;
use clap::Args;

use pardyn::kinematics::assembly::assembly_modes;
use pardyn::kinematics::{ForwardKinematicsOptions, PoseKinematics, forward_kinematics_in_mode};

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
    /// Refuse a row whose guess's assembly mode is not found (`same_mode` 0): an error naming the
    /// line, instead of Newton's solution.
    #[arg(long, conflicts_with = "all")]
    strict: bool,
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
        let layout = Layout {
            required: names.iter().map(String::as_str).collect(),
            optional: vec![],
            outputs,
            ..Default::default()
        };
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
    let mut outputs: Vec<String> = POSE.iter().map(|s| s.to_string()).collect();
    outputs.push("same_mode".into());
    let layout = Layout {
        required: names.iter().map(String::as_str).collect(),
        optional: vec![POSE.to_vec()],
        outputs,
        ..Default::default()
    };
    let max_condition = args.io.condition_bound()?;
    let options = ForwardKinematicsOptions { tolerance: args.tolerance, ..Default::default() };
    args.io.run(
        &layout,
        || (),
        |_, row, out| {
            let guess = row.group(0).map_or(model.home_pose(), |g| six(g, 0));
            let (x, same) = forward_kinematics_in_mode(&model, &six(row.values(), 0), &guess, &options)?;
            PoseKinematics::new(&model, &x)?.check_condition(max_condition)?;
            if args.strict && !same {
                anyhow::bail!(
                    "forward kinematics found no pose of the guess's assembly mode (the path from the guess's \
                     leg lengths meets a platform singularity); Newton's solution {:?} may be of another \
                     mode: give a closer guess",
                    x.as_slice()
                );
            }
            out[..6].copy_from_slice(x.as_slice());
            out[6] = f64::from(u8::from(same));
            Ok(())
        },
    )
}
