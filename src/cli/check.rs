//! `pardyn check`: a trajectory (`x..phi`, optionally `t`, `dx..dphi`, `ddx..ddphi`) against every
//! limit: reach, strokes (the margin of each leg), leg and platform singularities (the worst
//! conditioning and where), and, with actuator ratings, the speeds and forces it needs; with a
//! `[drive]` that gives the motors' constants, what it asks of each motor (peak and RMS current,
//! voltage, speed: [`pardyn::drive::Duty`]). It prints the report and fails (exit status 1) when
//! the trajectory leaves a limit.

use std::fmt::Write as _;

use anyhow::{Result, bail};
use clap::Args;

use pardyn::analysis::{self, MAX_CONDITION};
use pardyn::number::readable;
use pardyn::{PoseKinematics, Workspace, inverse_dynamics};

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

/// The quantities of every row, for the plot.
#[derive(Default)]
struct History {
    /// t, or the row number where the trajectory has no t.
    at: Vec<f64>,
    condition: Vec<f64>,
    measure: Vec<f64>,
    /// (q_i − q_min) / (q_max − q_min) per leg.
    stroke: [Vec<f64>; 6],
    speed: [Vec<f64>; 6],
    force: [Vec<f64>; 6],
}

impl History {
    fn draw(&self, dir: &std::path::Path, model_kind: &str, max_condition: f64, timed: bool) -> Result<()> {
        use super::plots::{Panel, figure_over, series};
        std::fs::create_dir_all(dir)?;
        let line = |v: &[f64]| self.at.iter().copied().zip(v.iter().copied()).collect::<Vec<_>>();
        let flat = |y: f64| vec![(self.at[0], y), (*self.at.last().expect("rows"), y)];
        let per_leg = |title: &str, y_label: &str, v: &[Vec<f64>; 6], bounds: &[f64]| {
            let mut series_: Vec<_> =
                (0..6).map(|i| series(&format!("leg {}", i + 1), i, line(&v[i]), false)).collect();
            series_.extend(bounds.iter().map(|&b| series("limit", 7, flat(b), true)));
            Panel { title: title.into(), y_label: y_label.into(), series: series_ }
        };
        let mut condition = vec![series("κ", 0, line(&self.condition), false)];
        // The limit is drawn where κ comes near it (a line at 1000 would flatten κ ≈ 3).
        let peak = self.condition.iter().fold(0.0_f64, |a, &b| a.max(b));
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
                series: vec![series("min μ_i", 1, line(&self.measure), false)],
            },
            per_leg(
                "place in the stroke (0: start, 1: end)",
                "fraction of the stroke",
                &self.stroke,
                &[0.0, 1.0],
            ),
        ];
        if !self.speed[0].is_empty() {
            panels.push(per_leg("actuator speed over its limit", "|q̇_i| / limit", &self.speed, &[1.0]));
        }
        if !self.force[0].is_empty() {
            panels.push(per_leg("actuator force over its limit", "|τ_i| / limit", &self.force, &[1.0]));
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
}

/// The worst value of a quantity along the trajectory and where.
#[derive(Debug, Clone, Copy)]
struct Worst {
    value: f64,
    line: u64,
    t: Option<f64>,
    leg: usize,
}

impl Worst {
    fn new(start: f64) -> Self {
        Worst { value: start, line: 0, t: None, leg: 0 }
    }
    /// Raises the worst ratio to the largest |values_i| / limit_i of this row if it is larger.
    fn raise(&mut self, values: &nalgebra::Vector6<f64>, limit: &[f64; 6], line: u64, t: Option<f64>) {
        for (i, (v, l)) in values.iter().zip(limit).enumerate() {
            let r = v.abs() / l;
            if r > self.value {
                *self = Worst { value: r, line, t, leg: i + 1 };
            }
        }
    }
    fn where_(&self) -> String {
        match self.t {
            Some(t) => format!("line {} (t = {} s)", self.line, readable(t)),
            None => format!("line {}", self.line),
        }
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
    super::workspace::criteria(args.max_condition, false)?;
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
    let mut rows = 0u64;
    let mut failures: Vec<String> = Vec::new();
    let mut condition = Worst::new(0.0);
    let mut measure = Worst::new(f64::INFINITY);
    let mut margin = [Worst::new(f64::INFINITY); 6];
    let mut speed_ratio = Worst::new(0.0);
    let mut force_ratio = Worst::new(0.0);
    let (mut has_rates, mut has_accel) = (true, true);
    let mut ws = Workspace::<f64>::new(&model);
    // The motors' duty, where the drive gives what it needs (else why not, for the report).
    let mut duty = match model.drive() {
        Some(d) => pardyn::drive::Duty::new(d).map_err(|k| format!("the drive gives no {}", k.0)),
        None => Err(String::new()),
    };
    let mut history = History::default();
    let mut timed = true;
    let source = super::files::source(args.input.as_deref())?;
    read_table(source, &layout, None, |line, row, _| {
        rows += 1;
        let t = row.group(0).map(|g| g[0]);
        timed &= t.is_some();
        let x = six(row.values(), 0);
        let at = |value: f64, leg: usize| Worst { value, line, t, leg };
        let pk = match PoseKinematics::new_ignoring_stroke(&model, &x) {
            Ok(pk) => pk,
            Err(e) => {
                if failures.len() < 10 {
                    failures.push(format!("line {line}: {e}"));
                }
                return Ok(());
            }
        };
        let c = analysis::conditioning(&model, &pk);
        if args.plot.is_some() {
            history.at.push(t.unwrap_or(rows as f64));
            history.condition.push(c.condition);
            history.measure.push(c.weakest_leg().1);
            for (i, &[lo, hi]) in strokes.iter().enumerate() {
                history.stroke[i].push((pk.l[i] - lo) / (hi - lo));
            }
        }
        if c.condition > condition.value {
            condition = at(c.condition, 0);
        }
        let (leg, mu) = c.weakest_leg();
        if mu < measure.value {
            measure = at(mu, leg);
        }
        for (i, (&[lo, hi], worst)) in strokes.iter().zip(margin.iter_mut()).enumerate() {
            let m = (pk.l[i] - lo).min(hi - pk.l[i]);
            if m < worst.value {
                *worst = at(m, i + 1);
            }
        }
        has_rates &= row.group(1).is_some();
        has_accel &= row.group(2).is_some();
        if let (Some(limit), Some(rate)) = (speed, row.group(1)) {
            let q_dot = pk.j_e() * six(rate, 0);
            speed_ratio.raise(&q_dot, &limit, line, t);
            if args.plot.is_some() {
                (0..6).for_each(|i| history.speed[i].push(q_dot[i].abs() / limit[i]));
            }
        }
        if let (Some(rate), Some(accel)) = (row.group(1), row.group(2))
            && (force.is_some() || duty.is_ok())
        {
            let f = *inverse_dynamics(&model, &mut ws, &x, &six(rate, 0), &six(accel, 0), None)?;
            if let Some(limit) = force {
                force_ratio.raise(&f.tau, &limit, line, t);
                if args.plot.is_some() {
                    (0..6).for_each(|i| history.force[i].push(f.tau[i].abs() / limit[i]));
                }
            }
            if let Ok(duty) = duty.as_mut() {
                duty.add(t.unwrap_or(rows as f64), line, t.is_some(), &f.tau, &ws.rates.l_dot);
            }
        }
        Ok(())
    })?;
    if rows == 0 {
        bail!("the trajectory has no rows");
    }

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
        condition.where_(),
        readable(args.max_condition)
    )?;
    if condition.value > args.max_condition {
        failures.push(format!(
            "the conditioning index reaches {} at {}",
            readable(condition.value),
            condition.where_()
        ));
    }
    writeln!(
        report,
        "nearest leg singularity: leg {}, measure {} at {}",
        measure.leg,
        readable(measure.value),
        measure.where_()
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
            m.where_()
        )?;
        if m.value < -pardyn::kinematics::STROKE_RELATIVE_TOLERANCE * (hi - lo) {
            failures.push(format!(
                "leg {} leaves its stroke by {} {unit} at {}",
                i + 1,
                readable(-m.value),
                m.where_()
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
            ratio.where_()
        )?;
        if ratio.value > 1.0 {
            failures.push(format!(
                "leg {} needs {:.1} % of its {name} limit at {}",
                ratio.leg,
                100.0 * ratio.value,
                ratio.where_()
            ));
        }
    }
    match &duty {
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
        if !history.at.is_empty() {
            history.draw(dir, model.kind().name(), args.max_condition, timed)?;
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
