//! `pardyn excite`: an exciting trajectory for identification, as the CSV that
//! `pardyn simulate --trajectory` (or a real robot) follows ([`pardyn::identification::excite`]).

use std::io::Write;

use anyhow::{Result, anyhow, bail};
use clap::Args;

use pardyn::identification::{ExciteSettings, check_search_size, excite};
use pardyn::number::readable;

use super::OutputArg;
use super::trajectory::write_trajectory;

/// Arguments of `pardyn excite`.
#[derive(Debug, Args)]
pub struct ExciteArgs {
    #[command(flatten)]
    io: OutputArg,
    /// The period of the Fourier series, s.
    #[arg(long, default_value_t = 10.0)]
    period: f64,
    /// Harmonics per pose coordinate.
    #[arg(long, default_value_t = 5)]
    harmonics: usize,
    /// Whole periods written.
    #[arg(long, default_value_t = 2)]
    periods: usize,
    /// Fraction of the task workspace the motion may use, in (0, 1].
    #[arg(long, default_value_t = 0.8)]
    amplitude: f64,
    /// Largest actuator speed, m/s (rad/s for 6-RUS).
    #[arg(long)]
    speed_limit: Option<f64>,
    /// Largest actuator force of the model, N (N·m for 6-RUS).
    #[arg(long)]
    force_limit: Option<f64>,
    /// Random candidates of the search (then 2× as many refinements of the best).
    #[arg(long, default_value_t = 100)]
    candidates: usize,
    /// Seed of the search: the same seed gives the same trajectory.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Sample rate of the CSV, Hz.
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// Allow more than 100 harmonics, 10 000 candidates or 10 million rows (refused otherwise:
    /// the search's time grows with harmonics × candidates).
    #[arg(long)]
    allow_large: bool,
}

/// Runs the subcommand.
pub fn run(args: &ExciteArgs) -> Result<()> {
    if !(args.rate.is_finite() && args.rate > 0.0) || args.periods == 0 {
        bail!("--rate must be positive and --periods at least 1, got {} Hz and {}", args.rate, args.periods);
    }
    for (name, v) in [("--speed-limit", args.speed_limit), ("--force-limit", args.force_limit)] {
        if v.is_some_and(|v| !(v.is_finite() && v > 0.0)) {
            bail!("{name} must be a positive number");
        }
    }
    check_search_size(args.harmonics, args.candidates, args.allow_large).map_err(|e| anyhow!("{e}"))?;
    super::trajectory::check_rows(args.period * args.periods as f64, args.rate, args.allow_large)?;
    let model = args.io.model()?;
    let settings = ExciteSettings {
        period: args.period,
        harmonics: args.harmonics,
        amplitude: args.amplitude,
        speed_limit: args.speed_limit,
        force_limit: args.force_limit,
        candidates: args.candidates,
        refinements: 2 * args.candidates,
        seed: args.seed,
    };
    let mut found = excite(&model, &settings).map_err(|e| anyhow!(e))?;
    found.trajectory.duration = args.periods as f64 * args.period;
    let f = &found.trajectory;
    args.io.write(|sink| write_trajectory(sink, f, args.rate))?;
    let unit = model.kind();
    let mut err = std::io::stderr();
    writeln!(
        err,
        "exciting trajectory: {} harmonics of a {} s period, {} periods; condition number of the base regressor {} \
         ({} of {} candidates feasible); peak actuator speed {} {}/s, peak force {} {}",
        args.harmonics,
        args.period,
        args.periods,
        readable(found.condition),
        found.feasible,
        args.candidates,
        readable(found.peak_speed),
        unit.coordinate_unit(),
        readable(found.peak_force),
        unit.force_unit()
    )?;
    Ok(())
}
