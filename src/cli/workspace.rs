//! `pardyn workspace`: the constant-orientation (or tilt-cone) workspace on a grid, its volume and
//! how it converges, what limits each boundary cell, slices as heat maps, the reachable tilt per
//! direction at a point, and the capabilities over the workspace when actuator ratings are given.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use nalgebra::{Vector3, Vector6};
use plotters::style::RGBColor;

use pardyn::Model;
use pardyn::analysis::workspace::{self, Grid, Map};
use pardyn::analysis::{self, ActuatorLimits, Criteria, Limit, MAX_CONDITION};

use super::files::write_file;
use super::plots::{self, MapPanel, Panel};
use super::{ModelArg, parse_numbers};

/// Cells the default step aims at in the finer of the two grids.
const DEFAULT_CELLS: f64 = 150_000.0;

/// The most cells of the fine grid without `--allow-large`: about 1.5 GB with the capabilities
/// and tens of CPU-seconds (each cell is assessed about 3 µs per orientation, its capability
/// another 10 µs).
const LARGE_CELLS: f64 = 4e6;

/// The memory of a cell of the map with its capability, bytes (for the refusal's estimate).
const CELL_BYTES: usize = 320;

/// Azimuths of the tilt search at `--tilt-at`.
const TILT_AZIMUTHS: usize = 72;

/// Arguments of `pardyn workspace`.
#[derive(Debug, Args)]
pub struct WorkspaceArgs {
    #[command(flatten)]
    model: ModelArg,
    /// Folder for workspace.csv, slices.png/svg, summary.txt (and tilt.csv, tilt.png/svg,
    /// capability.png/svg when asked for); pardyn's own files in it are replaced (`-o` is an old
    /// spelling, kept with a warning: elsewhere `-o` is `--output`, a file).
    #[arg(long, short_alias = 'o', default_value = "pardyn-workspace")]
    output_dir: PathBuf,
    /// The platform's orientation, `psi,theta,phi` (rad) [default: the home orientation].
    #[arg(long, value_name = "PSI,THETA,PHI")]
    orientation: Option<String>,
    /// Total-orientation workspace: the positions where every tilt up to this angle (rad) from
    /// the orientation is usable (the cone's rim and half-angle on 16 tilt axes are tested).
    #[arg(long, value_name = "RAD")]
    tilt_cone: Option<f64>,
    /// Cell edge of the grid, m [default: about 150 000 cells over the workspace's box].
    #[arg(long, value_name = "M")]
    step: Option<f64>,
    /// Allow a grid of more than 4 million cells (the command refuses it otherwise, with its
    /// size and an estimate of the memory and time it would take).
    #[arg(long)]
    allow_large: bool,
    /// The largest conditioning index κ of a usable pose (J_C with its angular columns divided by
    /// the characteristic length).
    #[arg(long, default_value_t = MAX_CONDITION)]
    max_condition: f64,
    /// Leave the strokes out: the workspace of the legs' geometry alone.
    #[arg(long)]
    ignore_strokes: bool,
    /// Keep every usable region, not only the one connected to home (the others are often the
    /// platform's mirror image through the base, or another assembly mode).
    #[arg(long)]
    all_regions: bool,
    /// Also the reachable tilt in 72 directions at this position of P, `x,y,z` (m).
    #[arg(long, value_name = "X,Y,Z")]
    tilt_at: Option<String>,
    /// Actuator force limit (N, or N·m for 6-RUS): one value, or six: adds the worst-direction
    /// force and moment over the workspace. Default: `force` in the model file's `[limits]`.
    #[arg(long, value_name = "TAU")]
    force_limit: Option<String>,
    /// Actuator speed limit (m/s, or rad/s for 6-RUS), one value or six: adds the worst-direction
    /// speeds. Default: `speed` in the model file's `[limits]`.
    #[arg(long, value_name = "QDOT")]
    speed_limit: Option<String>,
    /// With `--force-limit`: the force ratings first hold the robot's own weight at rest (see
    /// `pardyn capability --hold-weight`).
    #[arg(long)]
    hold_weight: bool,
}

/// The output files of the command, removed from the folder before a run.
const FILES: &[&str] = &[
    "workspace.csv",
    "summary.txt",
    "tilt.csv",
    "slices.png",
    "slices.svg",
    "capability.png",
    "capability.svg",
    "tilt.png",
    "tilt.svg",
];

/// The criteria of the command line, checked by the library ([`Criteria::new`]).
pub fn criteria(max_condition: f64, ignore_strokes: bool) -> Result<Criteria> {
    Criteria::new(max_condition, !ignore_strokes).context("--max-condition")
}

/// Runs the subcommand.
pub fn run(args: &WorkspaceArgs) -> Result<()> {
    let model = args.model.load()?;
    let criteria = criteria(args.max_condition, args.ignore_strokes)?;
    // The maps give the force and the speed: the file's resolution is not used.
    let limits = pardyn::analysis::ActuatorLimits {
        resolution: None,
        ..super::ratings(
            &model,
            args.force_limit.as_deref(),
            args.speed_limit.as_deref(),
            None,
            args.hold_weight,
        )?
    };
    let home = model.home_pose();
    let base = match &args.orientation {
        Some(t) => Vector3::from_column_slice(&parse_numbers("--orientation", t, &["psi", "theta", "phi"])?),
        None => Vector3::new(home[3], home[4], home[5]),
    };
    let tilt = args.tilt_cone.unwrap_or(0.0);
    if !(0.0..workspace::MAX_TILT).contains(&tilt) {
        bail!("--tilt-cone must be in [0, {:.4}) rad, got {tilt}", workspace::MAX_TILT);
    }
    if let Some(s) = args.step
        && !(s.is_finite() && s > 0.0)
    {
        bail!("--step must be a positive length in m, got {s}");
    }
    let tilt_at = args
        .tilt_at
        .as_deref()
        .map(|t| parse_numbers("--tilt-at", t, &["x", "y", "z"]).map(|v| Vector3::from_column_slice(&v)))
        .transpose()?;
    let dir = &args.output_dir;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create the folder {}", dir.display()))?;
    remove_earlier(dir)?;

    let orientations = workspace::cone_orientations(&base, tilt);
    let started = Instant::now();
    let fine = match args.step {
        Some(s) => {
            let bound = if args.allow_large { workspace::MAX_GRID_CELLS } else { LARGE_CELLS };
            workspace::auto_grid(&model, &orientations, &criteria, s, bound).map_err(|e| {
                let micros = (orientations.len() as f64 * 3.0 + 10.0).round();
                anyhow::anyhow!(
                    "--step {s}: {e} (about {CELL_BYTES} bytes and {micros} µs of CPU per cell), or give \
                     --allow-large (up to {:e} cells)",
                    workspace::MAX_GRID_CELLS
                )
            })?
        }
        None => workspace::grid_of_about(&model, &orientations, &criteria, DEFAULT_CELLS)?,
    };
    let coarse = Grid { min: fine.min, step: 2.0 * fine.step, counts: fine.counts.map(|n| n.div_ceil(2)) };
    let home_position = Vector3::new(home[0], home[1], home[2]);
    let region = |m: Map| if args.all_regions { (m, false) } else { m.connected_to(&home_position) };
    let (coarse_map, _) = region(workspace::map(&model, &coarse, &orientations, &criteria)?);
    let (map, connected) = region(workspace::map(&model, &fine, &orientations, &criteria)?);
    let elapsed = started.elapsed();
    // The capabilities once per usable cell, for the table and the force map.
    let caps = if limits.force.is_some() || limits.speed.is_some() {
        Some(workspace::capabilities(&model, &map, &base, &criteria, &limits))
    } else {
        None
    };

    write_file(&dir.join("workspace.csv"), |f| write_cells(f, &model, &map, &limits, caps.as_deref()))?;
    plots::heat_maps(
        dir,
        "slices",
        &slices_title(&model, tilt),
        &slices(&map, &home, &usable_label(&map), cell_colors(&map)),
    )?;
    if let (Some(caps), true) = (&caps, limits.force.is_some()) {
        let values: Vec<Option<f64>> =
            caps.iter().map(|c| c.and_then(|c| c.force).map(|e| e.value)).collect();
        let (lo, hi) =
            values.iter().flatten().fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
        plots::heat_maps(
            dir,
            "capability",
            &format!(
                "{}: worst-direction force{}, {} (blue) to {} N (yellow)",
                model_name(&model),
                if limits.hold_weight { " with its weight held" } else { "" },
                pardyn::number::readable(lo),
                pardyn::number::readable(hi)
            ),
            &slices(&map, &home, "usable (colour: worst-direction force)", |n| match values[n] {
                Some(v) => plots::scale_color((v - lo) / (hi - lo).max(f64::MIN_POSITIVE)),
                None => limit_color(map.cells[n].limit),
            }),
        )?;
    }
    let tilts = match &tilt_at {
        Some(p) => {
            let t = workspace::tilt_limits(&model, p, &base, TILT_AZIMUTHS, &criteria)?;
            write_file(&dir.join("tilt.csv"), |f| {
                writeln!(f, "azimuth,tilt,limit")?;
                for l in &t {
                    let limit = l.limit.map_or("none".to_string(), |l| l.to_string());
                    writeln!(f, "{},{},{limit}", l.azimuth, l.tilt)?;
                }
                Ok(())
            })?;
            let points = t.iter().map(|l| (l.azimuth.to_degrees(), l.tilt.to_degrees())).collect();
            let panel = Panel {
                title: format!("reachable tilt at ({}, {}, {}) m", p.x, p.y, p.z),
                y_label: "tilt (deg)".into(),
                series: vec![plots::series("largest tilt", 0, points, false)],
            };
            plots::figure_over(dir, "tilt", "Reachable tilt per direction", &[panel], 1, "azimuth (deg)")?;
            Some(t)
        }
        None => None,
    };
    let mut summary =
        summary(&model, &map, &coarse_map, tilt, &base, &criteria, elapsed.as_secs_f64(), tilts.as_deref());
    if !args.all_regions && !connected {
        summary += "warning: home is not usable here, so every usable region is kept\n";
    }
    write_file(&dir.join("summary.txt"), |f| Ok(f.write_all(summary.as_bytes())?))?;
    super::say(&format!("{summary}results in {}\n", dir.display()))?;
    Ok(())
}

fn model_name(model: &Model) -> &'static str {
    model.kind().name()
}

fn remove_earlier(dir: &Path) -> Result<()> {
    for name in FILES {
        let path = dir.join(name);
        match std::fs::remove_file(&path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(e).with_context(|| format!("cannot remove the earlier {}", path.display())),
        }
    }
    Ok(())
}

/// The usable cells and the boundary cells that are not: `x,y,z,usable,limit,condition` and,
/// with ratings, the worst-direction capabilities at the base orientation.
fn write_cells(
    f: &mut super::files::Sink,
    model: &Model,
    map: &Map,
    limits: &ActuatorLimits,
    caps: Option<&[Option<analysis::Capability>]>,
) -> Result<()> {
    let mut header = String::from("x,y,z,usable,boundary,limit,limit_leg,condition");
    if limits.force.is_some() {
        header.push_str(",force,moment");
    }
    let payload = limits.gives_payload(model);
    if payload {
        header.push_str(",payload");
    }
    if limits.speed.is_some() {
        header.push_str(",speed,angular_speed");
    }
    writeln!(f, "{header}")?;
    let mut line = String::new();
    for n in 0..map.cells.len() {
        let (usable, boundary) = (map.usable(n), map.is_boundary(n));
        if !usable && !boundary {
            continue;
        }
        let p = map.grid.centre(map.grid.cell(n));
        let cell = &map.cells[n];
        line.clear();
        let limit = cell.limit.map_or("none", |l| l.kind());
        let leg = cell.limit.and_then(|l| l.leg()).map_or(String::new(), |l| l.to_string());
        let condition = cell.condition.map_or(String::new(), |k| k.to_string());
        line.push_str(&format!(
            "{},{},{},{},{},{limit},{leg},{condition}",
            p.x, p.y, p.z, usable as u8, boundary as u8
        ));
        if let Some(caps) = caps {
            let cap = caps[n];
            let value = |e: Option<analysis::Extreme>| e.map_or(String::new(), |e| e.value.to_string());
            if limits.force.is_some() {
                line.push_str(&format!(
                    ",{},{}",
                    value(cap.and_then(|c| c.force)),
                    value(cap.and_then(|c| c.moment))
                ));
            }
            if payload {
                let mass = cap.and_then(|c| c.payload).map_or(String::new(), |(m, _)| m.to_string());
                line.push_str(&format!(",{mass}"));
            }
            if limits.speed.is_some() {
                line.push_str(&format!(
                    ",{},{}",
                    value(cap.and_then(|c| c.speed)),
                    value(cap.and_then(|c| c.angular_speed))
                ));
            }
        }
        writeln!(f, "{line}")?;
    }
    Ok(())
}

fn slices_title(model: &Model, tilt: f64) -> String {
    if tilt > 0.0 {
        format!(
            "{} total-orientation workspace (tilt cone {:.1} deg): slices through home",
            model_name(model),
            tilt.to_degrees()
        )
    } else {
        format!("{} constant-orientation workspace: slices through home", model_name(model))
    }
}

/// The colour of each kind of limit.
fn limit_color(limit: Option<Limit>) -> RGBColor {
    match limit {
        None => RGBColor(33, 145, 140),
        Some(Limit::Reach(_)) => RGBColor(225, 225, 225),
        Some(Limit::Stroke(_)) => RGBColor(244, 165, 130),
        Some(Limit::LegSingularity(_)) => RGBColor(253, 219, 120),
        Some(Limit::JointLock(_)) => RGBColor(230, 190, 90),
        Some(Limit::WrongSide) => RGBColor(160, 160, 160),
        Some(Limit::EulerSingularity) => RGBColor(180, 210, 170),
        Some(Limit::PlatformSingularity) => RGBColor(194, 165, 207),
        Some(Limit::Conditioning) => RGBColor(241, 182, 218),
        Some(Limit::Unconnected) => RGBColor(200, 220, 235),
    }
}

/// The legend of the usable cells: the range of κ.
fn usable_label(map: &Map) -> String {
    match map.condition_range() {
        Some((lo, hi)) => format!(
            "usable: conditioning {} (blue) to {} (yellow)",
            pardyn::number::readable((lo * 100.0).round() / 100.0),
            pardyn::number::readable((hi * 100.0).round() / 100.0)
        ),
        None => "usable".into(),
    }
}

/// The colour of cell n: usable cells by κ on a log scale over the map's range (found once),
/// the others by their limit.
fn cell_colors(map: &Map) -> impl Fn(usize) -> RGBColor + '_ {
    let (lo, hi) = map.condition_range().unwrap_or((1.0, 2.0));
    let span = (hi / lo).ln().max(f64::MIN_POSITIVE);
    move |n| match map.cells[n].condition {
        Some(k) => plots::scale_color((k / lo).ln() / span),
        None => limit_color(map.cells[n].limit),
    }
}

/// Three slices through the cell nearest home: z (x–y plane), y (x–z), x (y–z).
fn slices(map: &Map, home: &Vector6<f64>, usable: &str, color: impl Fn(usize) -> RGBColor) -> Vec<MapPanel> {
    let g = &map.grid;
    let index = |k: usize| (((home[k] - g.min[k]) / g.step).floor().max(0.0) as usize).min(g.counts[k] - 1);
    let at = [index(0), index(1), index(2)];
    let names = ["x", "y", "z"];
    let mut present = std::collections::BTreeSet::new();
    let mut panels: Vec<MapPanel> = [(2usize, 0usize, 1usize), (1, 0, 2), (0, 1, 2)]
        .iter()
        .map(|&(fixed, a, b)| {
            let mut cells = Vec::new();
            for i in 0..g.counts[a] {
                for j in 0..g.counts[b] {
                    let mut c = at;
                    c[a] = i;
                    c[b] = j;
                    let n = g.index(c);
                    present.insert(map.cells[n].limit.map(|l| l.kind()));
                    let lo = |axis: usize, k: usize| g.min[axis] + k as f64 * g.step;
                    cells.push(([lo(a, i), lo(b, j), lo(a, i + 1), lo(b, j + 1)], color(n)));
                }
            }
            MapPanel {
                title: format!("{} = {:.4} m", names[fixed], g.centre(at)[fixed]),
                x_label: format!("{} (m)", names[a]),
                y_label: format!("{} (m)", names[b]),
                cells,
                legend: vec![],
            }
        })
        .collect();
    let kinds = [
        (None, usable),
        (Some(Limit::Reach(0)), "reach"),
        (Some(Limit::Stroke(0)), "stroke"),
        (Some(Limit::LegSingularity(0)), "leg singularity"),
        (Some(Limit::JointLock(0)), "joint lock"),
        (Some(Limit::WrongSide), "wrong side of the base"),
        (Some(Limit::EulerSingularity), "Euler singularity"),
        (Some(Limit::PlatformSingularity), "platform singularity"),
        (Some(Limit::Conditioning), "conditioning"),
        (Some(Limit::Unconnected), "usable, not connected to home"),
    ];
    panels[0].legend = kinds
        .iter()
        .filter(|(l, _)| present.contains(&l.map(|l| l.kind())))
        .map(|(l, name)| (name.to_string(), limit_color(*l)))
        .collect();
    panels
}

#[allow(clippy::too_many_arguments)]
fn summary(
    model: &Model,
    map: &Map,
    coarse: &Map,
    tilt: f64,
    base: &Vector3<f64>,
    criteria: &Criteria,
    seconds: f64,
    tilts: Option<&[workspace::TiltLimit]>,
) -> String {
    use pardyn::number::readable;
    let g = &map.grid;
    let mut s = String::new();
    let kind = if tilt > 0.0 {
        format!(
            "total-orientation workspace over a tilt cone of {} rad ({:.2} deg)",
            readable(tilt),
            tilt.to_degrees()
        )
    } else {
        "constant-orientation workspace".to_string()
    };
    s += &format!("pardyn workspace: {} model, {kind}\n", model_name(model));
    s += &format!(
        "orientation psi, theta, phi = {}, {}, {} rad; usable: reach, {}leg, Euler and platform singularities, \
         conditioning index <= {}\n",
        readable(base.x),
        readable(base.y),
        readable(base.z),
        if criteria.strokes { "strokes, " } else { "" },
        readable(criteria.max_condition)
    );
    let max = g.max();
    s += &format!(
        "grid: {} x {} x {} cells of {} m over x [{}, {}], y [{}, {}], z [{}, {}] m ({:.2} s)\n",
        g.counts[0],
        g.counts[1],
        g.counts[2],
        readable(g.step),
        readable(g.min.x),
        readable(max.x),
        readable(g.min.y),
        readable(max.y),
        readable(g.min.z),
        readable(max.z),
        seconds
    );
    let (v, b) = (map.volume(), map.boundary_volume());
    let (vc, bc) = (coarse.volume(), coarse.boundary_volume());
    s += &format!("volume: {} m^3 (boundary cells {} m^3 bound its error)\n", readable(v), readable(b));
    s += &format!(
        "convergence: at twice the step {} m^3 (bound {} m^3); the change {} m^3 is {:.2} % of the volume\n",
        readable(vc),
        readable(bc),
        readable(v - vc),
        if v > 0.0 { 100.0 * (v - vc).abs() / v } else { 0.0 }
    );
    if map.clipped() {
        s += "warning: usable cells touch the grid's edge: the workspace extends beyond it\n";
    }
    if let Some((lo, hi)) = map.condition_range() {
        s += &format!("conditioning index over the workspace: {} to {}\n", readable(lo), readable(hi));
    }
    let boundary: Vec<usize> =
        (0..map.cells.len()).filter(|&n| !map.usable(n) && map.is_boundary(n)).collect();
    let mut counts = std::collections::BTreeMap::new();
    for &n in &boundary {
        if let Some(l) = map.cells[n].limit {
            *counts.entry(l).or_insert(0usize) += 1;
        }
    }
    let mut counts: Vec<_> = counts.into_iter().collect();
    counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    s += &format!("what limits the {} boundary cells outside the workspace:\n", boundary.len());
    for (l, c) in counts {
        s += &format!("  {l}: {c} ({:.1} %)\n", 100.0 * c as f64 / boundary.len().max(1) as f64);
    }
    if let Some(t) = tilts {
        let worst = t.iter().fold(None::<&workspace::TiltLimit>, |w, l| match w {
            Some(w) if w.tilt <= l.tilt => Some(w),
            _ => Some(l),
        });
        if let Some(w) = worst {
            s += &format!(
                "reachable tilt in {} directions: smallest {:.3} deg towards azimuth {:.1} deg ({})\n",
                t.len(),
                w.tilt.to_degrees(),
                w.azimuth.to_degrees(),
                w.limit.map_or("nothing up to the search's end".to_string(), |l| l.to_string())
            );
        }
    }
    s
}
