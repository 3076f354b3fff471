//! `pardyn check`: a trajectory (`x..phi`, optionally `t`, `dx..dphi`, `ddx..ddphi`) against every
//! limit: reach, strokes (the margin of each leg), leg and platform singularities (the worst
//! conditioning and where), and, with actuator ratings, the speeds and forces it needs; with a
//! `[drive]` that gives the motors' constants, what it asks of each motor (peak and RMS current,
//! voltage, speed: [`pardyn::drive::Duty`]). The library checks
//! ([`pardyn::analysis::check::TrajectoryCheck`]); this reads the table, prints the report, draws
//! the plot and fails (exit status 1) when the trajectory leaves a limit.

use std::fmt::Write as _;

use anyhow::{Context, Result, bail};
use clap::Args;

use pardyn::analysis::check::{History, TrajectoryCheck, Worst};
use pardyn::analysis::{self, MAX_CONDITION};
use pardyn::number::readable;

use super::table::{ACCEL, Layout, POSE, RATE, read_table};
use super::{ModelArg, six};

/// Arguments of `pardyn check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    #[command(flatten)]
    model: ModelArg,
    /// The trajectory CSV (`pardyn trajectory` writes one); `-` or omitted: standard input.
    #[arg(long, short)]
    input: Option<std::path::PathBuf>,
    /// The largest conditioning index κ accepted.
    #[arg(long, default_value_t = MAX_CONDITION)]
    max_condition: f64,
    /// Actuator force limit (N, or N·m for 6-RUS), one value or six; needs dx..dphi and
    /// ddx..ddphi (the forces are the inverse dynamics). Default: `force` in the model file's
    /// `[limits]`, checked where the trajectory has those columns.
    #[arg(long, value_name = "TAU")]
    force_limit: Option<String>,
    /// Actuator speed limit (m/s, or rad/s for 6-RUS), one value or six; needs dx..dphi.
    /// Default: `speed` in the model file's `[limits]`, checked where the trajectory has them.
    #[arg(long, value_name = "QDOT")]
    speed_limit: Option<String>,
    /// Also draw the margins along the trajectory in this folder (check.png and check.svg): the
    /// conditioning index, the nearest leg singularity, each leg's place in its stroke and, with
    /// ratings, each actuator's speed and force over its limit, against t (or the row).
    #[arg(long, value_name = "DIR")]
    plot: Option<std::path::PathBuf>,
}

/// Draws a check's margins along the trajectory (check.png and check.svg in `dir`).
fn draw(h: &History, dir: &std::path::Path, model_kind: &str, max_condition: f64, timed: bool) -> Result<()> {
    use super::plots::{Panel, figure_over, series};
    std::fs::create_dir_all(dir)?;
    let line = |v: &[f64]| h.at.iter().copied().zip(v.iter().copied()).collect::<Vec<_>>();
    let flat = |y: f64| vec![(h.at[0], y), (*h.at.last().expect("rows"), y)];
    let per_leg = |title: &str, y_label: &str, v: &[Vec<f64>; 6], bounds: &[f64]| {
        let mut series_: Vec<_> =
            (0..6).map(|i| series(&format!("leg {}", i + 1), i, line(&v[i]), false)).collect();
        series_.extend(bounds.iter().map(|&b| series("limit", 7, flat(b), true)));
        Panel { title: title.into(), y_label: y_label.into(), series: series_ }
    };
    let mut condition = vec![series("κ", 0, line(&h.condition), false)];
    // The limit is drawn where κ comes near it (a line at 1000 would flatten κ ≈ 3).
    let peak = h.condition.iter().fold(0.0_f64, |a, &b| a.max(b));
    if peak > 0.5 * max_condition {
        condition.push(series("limit", 7, flat(max_condition), true));
    }
    let mut panels = vec![
        Panel {
            title: format!("conditioning index κ of J_C D (limit {})", readable(max_condition)),
            y_label: "κ".into(),
            series: condition,
        },
        Panel {
            title: "nearest leg singularity (1 far, 0 at it)".into(),
            y_label: "smallest μ_i".into(),
            series: vec![series("min μ_i", 1, line(&h.measure), false)],
        },
        per_leg("place in the stroke (0: start, 1: end)", "fraction of the stroke", &h.stroke, &[0.0, 1.0]),
    ];
    if !h.speed[0].is_empty() {
        panels.push(per_leg("actuator speed over its limit", "|q̇_i| / limit", &h.speed, &[1.0]));
    }
    if !h.force[0].is_empty() {
        panels.push(per_leg("actuator force over its limit", "|τ_i| / limit", &h.force, &[1.0]));
    }
    let x_label = if timed { "time (s)" } else { "row" };
    figure_over(
        dir,
        "check",
        &format!("pardyn check: a {model_kind} trajectory against its limits"),
        &panels,
        2,
        x_label,
    )
}

/// Where a worst value is, as the report says it.
fn where_(w: &Worst) -> String {
    match w.t {
        Some(t) => format!("line {} (t = {} s)", w.line, readable(t)),
        None => format!("line {}", w.line),
    }
}

/// Where a peak is, as the report says it.
fn peak_where(p: &pardyn::drive::Peak) -> String {
    match p.t {
        Some(t) => format!("line {} (t = {} s)", p.line, readable(t)),
        None => format!("line {}", p.line),
    }
}

/// The motors' lines of the report, and the ratings the trajectory exceeds.
fn motor_report(report: &mut String, failures: &mut Vec<String>, duty: &pardyn::drive::Duty) -> Result<()> {
    let d = duty.drive();
    let rms = duty.rms_current();
    writeln!(report, "motors (the [drive] section):")?;
    for i in 0..6 {
        // " (x % of the rating)" where the drive gives the rating.
        let pct = |v: f64, r: Option<[f64; 6]>, unit: &str| {
            r.map_or(String::new(), |r| format!(" ({:.1} % of {} {unit})", 100.0 * v / r[i], readable(r[i])))
        };
        writeln!(
            report,
            "  actuator {}: peak current {} A{} at {}, RMS current {} A{}, peak voltage {} V{}, peak speed {} rad/s{}",
            i + 1,
            readable(duty.current[i].value),
            pct(duty.current[i].value, d.current_peak, "A"),
            peak_where(&duty.current[i]),
            readable(rms[i]),
            pct(rms[i], d.current_continuous, "A continuous"),
            readable(duty.voltage[i].value),
            pct(duty.voltage[i].value, d.voltage, "V"),
            readable(duty.speed[i].value),
            pct(duty.speed[i].value, d.speed, "rad/s"),
        )?;
    }
    writeln!(
        report,
        "  electrical energy: {} J drawn, {} J regenerated",
        readable(duty.drawn),
        readable(duty.regenerated)
    )?;
    for e in duty.exceeded() {
        let what = match e.rating {
            "current_peak" => "its peak current",
            "current_continuous" => "its continuous current (RMS over the trajectory)",
            "voltage" => "the bus voltage (the speed-torque envelope)",
            _ => "its rated speed",
        };
        let unit = match e.rating {
            "voltage" => "V",
            "speed" => "rad/s",
            _ => "A",
        };
        let at = e.at.map_or(String::new(), |p| format!(" at {}", peak_where(&p)));
        failures.push(format!(
            "actuator {} needs {} {unit}, above {what} drive.{} = {} {unit}{at}",
            e.actuator,
            readable(e.value),
            e.rating,
            readable(e.limit)
        ));
    }
    Ok(())
}

/// Runs the subcommand.
pub fn run(args: &CheckArgs) -> Result<()> {
    let model = args.model.load()?;
    analysis::condition_bound(args.max_condition).context("--max-condition")?;
    // A flag's rating, else the model file's (`cli::ratings`); only a flag's asks for the
    // columns it needs.
    let limits =
        super::ratings(&model, args.force_limit.as_deref(), args.speed_limit.as_deref(), None, false)?;
    let (force, speed) = (limits.force, limits.speed);
    let layout = Layout {
        required: POSE.to_vec(),
        optional: vec![vec!["t"], RATE.to_vec(), ACCEL.to_vec()],
        outputs: vec![],
        ..Default::default()
    };
    let unit = model.kind().coordinate_unit();
    let strokes: Vec<[f64; 2]> = (0..6).map(|i| model.stroke(i)).collect();
    let mut check = TrajectoryCheck::new(&model, force, speed, args.plot.is_some());
    let source = super::files::source(args.input.as_deref())?;
    read_table(source, &layout, None, |line, row, _| {
        let t = row.group(0).map(|g| g[0]);
        let (rate, accel) = (row.group(1).map(|r| six(r, 0)), row.group(2).map(|a| six(a, 0)));
        Ok(check.add(line, t, &six(row.values(), 0), rate.as_ref(), accel.as_ref())?)
    })?;
    let rows = check.samples;
    if rows == 0 {
        bail!("the trajectory has no rows");
    }
    let mut failures: Vec<String> =
        check.unreachable.iter().map(|(line, e)| format!("line {line}: {e}")).collect();
    let (condition, measure, margin) = (check.condition, check.measure, check.margin);
    let (speed_ratio, force_ratio) = (check.speed_ratio, check.force_ratio);
    let (has_rates, has_accel) = (check.has_rates, check.has_accel);

    let mut report = String::new();
    writeln!(report, "pardyn check: {rows} poses of a {} model", model.kind().name())?;
    if !failures.is_empty() {
        writeln!(report, "poses the mechanism cannot take:")?;
        for f in &failures {
            writeln!(report, "  {f}")?;
        }
    }
    writeln!(
        report,
        "worst conditioning index: {} at {} (limit {})",
        readable(condition.value),
        where_(&condition),
        readable(args.max_condition)
    )?;
    if condition.value > args.max_condition {
        failures.push(format!(
            "the conditioning index reaches {} at {}",
            readable(condition.value),
            where_(&condition)
        ));
    }
    writeln!(
        report,
        "nearest leg singularity: leg {}, measure {} at {}",
        measure.leg,
        readable(measure.value),
        where_(&measure)
    )?;
    writeln!(report, "stroke margins (distance to the nearer end):")?;
    for (i, m) in margin.iter().enumerate() {
        let [lo, hi] = strokes[i];
        writeln!(
            report,
            "  leg {}: {} {unit} ({:.1} % of the stroke) at {}",
            i + 1,
            readable(m.value),
            100.0 * m.value / (hi - lo),
            where_(m)
        )?;
        if m.value < -pardyn::kinematics::STROKE_RELATIVE_TOLERANCE * (hi - lo) {
            failures.push(format!(
                "leg {} leaves its stroke by {} {unit} at {}",
                i + 1,
                readable(-m.value),
                where_(m)
            ));
        }
    }
    for (name, limit, flag, ratio, needs, has, unit) in [
        ("speed", speed, args.speed_limit.is_some(), speed_ratio, "dx..dphi", has_rates, format!("{unit}/s")),
        (
            "force",
            force,
            args.force_limit.is_some(),
            force_ratio,
            "dx..dphi and ddx..ddphi",
            has_rates && has_accel,
            model.kind().force_unit().into(),
        ),
    ] {
        let Some(limit) = limit else { continue };
        if !has {
            if flag {
                bail!("--{name}-limit needs the columns {needs} in every row");
            }
            writeln!(
                report,
                "{name} not checked against the model file's [limits]: no {needs} in every row"
            )?;
            continue;
        }
        writeln!(
            report,
            "largest {name}: leg {}, {} {unit}, {:.1} % of its limit at {}",
            ratio.leg,
            readable(ratio.value * limit[ratio.leg.max(1) - 1]),
            100.0 * ratio.value,
            where_(&ratio)
        )?;
        if ratio.value > 1.0 {
            failures.push(format!(
                "leg {} needs {:.1} % of its {name} limit at {}",
                ratio.leg,
                100.0 * ratio.value,
                where_(&ratio)
            ));
        }
    }
    match &check.duty {
        Ok(_) if !(has_rates && has_accel) => writeln!(
            report,
            "motors not checked against the model's [drive]: no dx..dphi and ddx..ddphi in every row"
        )?,
        Ok(duty) => motor_report(&mut report, &mut failures, duty)?,
        Err(why) if !why.is_empty() => {
            writeln!(report, "motors not checked against the model's [drive]: {why} (and resistance)")?
        }
        Err(_) => {}
    }
    if let Some(dir) = &args.plot {
        // Rows the mechanism cannot take have no values: the plot shows the rows it can.
        if let Some(h) = check.history.as_ref().filter(|h| !h.at.is_empty()) {
            draw(h, dir, model.kind().name(), args.max_condition, check.timed)?;
        }
    }
    super::say(&report)?;
    if failures.is_empty() {
        super::say("verdict: within every limit\n")?;
        Ok(())
    } else {
        bail!("the trajectory leaves its limits: {}", failures.join("; "))
    }
}
