//! `pardyn trajectory`: writes a built-in trajectory as CSV (t, pose, rates, accelerations), the
//! format `pardyn simulate --trajectory` and `pardyn inverse-dynamics` read.

use std::io::Write;

use anyhow::{Result, anyhow, bail};
use clap::Args;

use pardyn::number::shortest;
use pardyn::trajectory::check_reachable;

use super::OutputArg;
use super::simulate::{Builtin, builtin_trajectory};
use super::table::{ACCEL, POSE, RATE};

/// Arguments of `pardyn trajectory`.
#[derive(Debug, Args)]
pub struct TrajectoryArgs {
    #[command(flatten)]
    io: OutputArg,
    /// Which trajectory.
    #[arg(long, value_enum, default_value = "tour")]
    builtin: Builtin,
    /// z offset of the `hold` trajectory from home, m.
    #[arg(long, default_value_t = 0.0)]
    hold_offset: f64,
    /// Sample rate, Hz.
    #[arg(long, default_value_t = 100.0)]
    rate: f64,
    /// Allow more than 10 million rows (about 3 GB of CSV; refused otherwise).
    #[arg(long)]
    allow_large: bool,
}

/// Refuses a table of `rows` rows above [`pardyn::trajectory::LARGE_SAMPLES`] unless `allow`,
/// with its size in CSV.
pub fn check_rows(duration: f64, rate: f64, allow: bool) -> Result<()> {
    pardyn::trajectory::check_samples(duration, rate, allow).map_err(|e| {
        anyhow::anyhow!("{e}; the CSV would be about {}", super::human_bytes(duration * rate * 300.0))
    })
}

/// Runs the subcommand.
pub fn run(args: &TrajectoryArgs) -> Result<()> {
    if !(args.rate.is_finite() && args.rate > 0.0) {
        bail!("--rate must be a positive number of Hz, got {}", args.rate);
    }
    let model = args.io.model()?;
    let trajectory = builtin_trajectory(&model, args.builtin, args.hold_offset)?;
    check_rows(trajectory.duration(), args.rate, args.allow_large)?;
    check_reachable(&model, trajectory.as_ref(), 1.0 / args.rate).map_err(|e| anyhow!("{e}"))?;
    args.io.write(|sink| write_trajectory(sink, trajectory.as_ref(), args.rate))
}

/// The samples of `trajectory` every 1/`rate` s, as CSV (t, pose, rates, accelerations).
pub fn write_trajectory(
    sink: &mut impl Write,
    trajectory: &dyn pardyn::trajectory::Trajectory,
    rate: f64,
) -> Result<()> {
    let mut out = csv::Writer::from_writer(sink);
    let mut header = vec!["t".to_string()];
    for names in [&POSE, &RATE, &ACCEL] {
        header.extend(names.iter().map(|s| s.to_string()));
    }
    out.write_record(&header)?;
    for (t, s) in pardyn::trajectory::sampled(trajectory, rate) {
        let mut row = vec![shortest(t)];
        for v in [&s.x, &s.x_dot, &s.x_ddot] {
            row.extend(v.iter().map(|&x| shortest(x + 0.0)));
        }
        out.write_record(&row)?;
    }
    out.flush()?;
    Ok(())
}
