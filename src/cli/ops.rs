//! `pardyn ops`: the paper's Table 2 next to the operation counts measured on pardyn's code.

use std::io::Write;

use anyhow::Result;
use clap::Args;

use pardyn::effort::{OpsTable, PaperCounts, Row, fast_path_rows, generic_state, operation_table};
use pardyn::scalar::{OpCounts, Tally};

use super::OutputArg;

/// Arguments of `pardyn ops`.
#[derive(Debug, Args)]
pub struct OpsArgs {
    #[command(flatten)]
    io: OutputArg,
    /// Show every operation executed, including those constant folding would remove (operations on
    /// the structural zeros and units of the generic matrix code, which a computer-algebra count omits).
    #[arg(long)]
    executed: bool,
}

fn paper_cells(p: Option<PaperCounts>) -> [String; 3] {
    match p {
        Some(p) => [p.add.to_string(), p.mul.to_string(), p.div.to_string()],
        None => ["".into(), "".into(), "".into()],
    }
}

fn pick(t: &Tally, executed: bool) -> OpCounts {
    if executed { t.executed } else { t.nontrivial }
}

fn ours_cells(t: Option<&Tally>, executed: bool) -> [String; 4] {
    match t {
        Some(t) => {
            let c = pick(t, executed);
            [
                c.add.to_string(),
                c.mul.to_string(),
                c.div.to_string(),
                (c.sqrt + c.sin + c.cos + c.tanh).to_string(),
            ]
        }
        None => ["".into(), "".into(), "".into(), "".into()],
    }
}

fn table(rows: &[Row], executed: bool, with_paper: bool) -> String {
    let mut header = vec!["".to_string()];
    if with_paper {
        header
            .extend(["paper Lagrange: add", "mult", "div", "paper GM: add", "mult", "div"].map(String::from));
    }
    header.extend(
        [
            "pardyn Lagrange: add",
            "mult",
            "div",
            "sqrt/sin/cos",
            "pardyn GM: add",
            "mult",
            "div",
            "sqrt/sin/cos",
        ]
        .map(String::from),
    );
    let mut lines: Vec<Vec<String>> = vec![header];
    for r in rows {
        if r.label == "total"
            && let Some(assembly) = assembly_row(rows, executed, with_paper)
        {
            lines.push(assembly);
        }
        let mut line = vec![r.label.to_string()];
        if with_paper {
            line.extend(paper_cells(r.paper_lagrange));
            line.extend(paper_cells(r.paper_momentum));
        }
        line.extend(ours_cells(r.lagrange.as_ref(), executed));
        line.extend(ours_cells(Some(&r.momentum), executed));
        lines.push(line);
    }
    // A column empty in every row (the Lagrange form of a fast-path-only table) is left out; an
    // empty cell of a column kept is a count that does not exist there, shown as "-".
    let kept: Vec<usize> =
        (0..lines[0].len()).filter(|&c| c == 0 || lines[1..].iter().any(|l| !l[c].is_empty())).collect();
    let lines: Vec<Vec<String>> = lines
        .iter()
        .enumerate()
        .map(|(k, l)| {
            kept.iter()
                .map(|&c| if k > 0 && c > 0 && l[c].is_empty() { "-".to_string() } else { l[c].clone() })
                .collect()
        })
        .collect();
    let widths: Vec<usize> =
        (0..lines[0].len()).map(|c| lines.iter().map(|l| l[c].chars().count()).max().unwrap_or(0)).collect();
    let mut out = String::new();
    for (k, line) in lines.iter().enumerate() {
        let cells: Vec<String> = line
            .iter()
            .zip(&widths)
            .enumerate()
            .map(|(c, (s, w))| if c == 0 { format!("{s:<w$}") } else { format!("{s:>w$}") })
            .collect();
        out += &format!("| {} |\n", cells.join(" | "));
        if k == 0 {
            let rule: Vec<String> = widths.iter().map(|w| "-".repeat(*w)).collect();
            out += &format!("|-{}-|\n", rule.join("-|-"));
        }
    }
    out
}

/// How many times the total counts a row: 6 for the per-link rows, once for the others.
fn multiplicity(label: &str) -> i64 {
    if label.starts_with("one ") { 6 } else { 1 }
}

/// The total less the rows (with their multiplicity), signed: what the whole computation adds
/// (summing the bodies' matrices) or saves (work the per-body rows repeat). `None` for a table
/// without a total.
fn assembly_row(rows: &[Row], executed: bool, with_paper: bool) -> Option<Vec<String>> {
    let total = rows.iter().find(|r| r.label == "total")?;
    let parts: Vec<&Row> = rows.iter().filter(|r| r.label != "total").collect();
    let signed =
        |c: OpCounts| [c.add as i64, c.mul as i64, c.div as i64, (c.sqrt + c.sin + c.cos + c.tanh) as i64];
    let rest = |t: &Tally, of: &dyn Fn(&Row) -> Option<Tally>| -> [String; 4] {
        let mut d = signed(pick(t, executed));
        for r in &parts {
            let part = of(r).map_or([0; 4], |p| signed(pick(&p, executed)));
            for (x, y) in d.iter_mut().zip(part) {
                *x -= multiplicity(r.label) * y;
            }
        }
        d.map(|v| if v > 0 { format!("+{v}") } else { v.to_string() })
    };
    let mut line = vec!["assembly (total - rows)".to_string()];
    if with_paper {
        line.extend(std::iter::repeat_n(String::new(), 6));
    }
    match &total.lagrange {
        Some(l) => line.extend(rest(l, &|r| r.lagrange)),
        None => line.extend(std::iter::repeat_n(String::new(), 4)),
    }
    line.extend(rest(&total.momentum, &|r| Some(r.momentum)));
    Some(line)
}

fn arithmetic(c: OpCounts) -> u64 {
    c.add + c.mul + c.div
}

/// The report, as text (pure: tested without the binary).
pub fn render(t: &OpsTable, executed: bool) -> String {
    let kind = if executed {
        "every operation executed"
    } else {
        "non-trivial operations (those constant folding does not remove: no operand a fixed 0 or ±1,\nnot all operands constants); --executed shows every operation executed"
    };
    let mut out = String::new();
    out += "Coriolis and centripetal matrices V: the paper's Table 2 (Lopes & Almeida 2008, counted with Maple,\n";
    out += "quoted from the paper) against pardyn's code counted with its operation-counting scalar.\n";
    out += &format!("pardyn counts: {kind}.\n");
    out += "The paper's total is platform + actuators + 6 x translating link + 6 x rotating link. pardyn's\n";
    out +=
        "total is one whole computation: those rows, the shared kinematics (which the paper's rows contain\n";
    out += "implicitly) and the assembly row, the total less the rows: the additions that sum the bodies'\n";
    out +=
        "matrices, less the work the whole computation does once where the per-body rows each do it (the\n";
    out +=
        "Lagrange form's Christoffel step runs once on the summed partials, so its assembly is negative).\n";
    out += "Every column adds up: rows (6 x each link row) + assembly = total.\n\n";
    out += &table(&t.coriolis, executed, true);
    let total = t.coriolis.iter().find(|r| r.label == "total");
    if let Some(Row {
        paper_lagrange: Some(pl), paper_momentum: Some(pg), lagrange: Some(l), momentum, ..
    }) = total
    {
        let paper_ratio = (pl.add + pl.mul + pl.div) as f64 / (pg.add + pg.mul + pg.div) as f64;
        let ours = arithmetic(pick(l, executed)) as f64 / arithmetic(pick(momentum, executed)) as f64;
        out += &format!(
            "\nLagrange / generalized momentum (add + mult + div of the totals): paper {paper_ratio:.2}, pardyn {ours:.2}\n"
        );
    }
    out += "\nFurther counts (pardyn only):\n\n";
    out += &table(&t.further, executed, false);
    out
}

/// The fast path's counts on every preset, and on the model when it is not one of them.
pub fn render_family(rows: &[(String, Vec<Row>)], executed: bool) -> String {
    let mut out = String::from(
        "\nThe fast path on each leg type (pardyn only; counted at a state of each task workspace):\n",
    );
    for (name, r) in rows {
        out += &format!("\n{name}:\n\n");
        out += &table(r, executed, false);
    }
    out
}

/// Runs the subcommand.
pub fn run(args: &OpsArgs) -> Result<()> {
    let model = args.io.model()?;
    let mut text = String::new();
    if model.kind() == pardyn::LegKind::Pus {
        let (x, xd, xdd) = generic_state(&model);
        text += &render(&operation_table(&model, &x, &xd, &xdd)?, args.executed);
    } else {
        text += &format!(
            "The paper's Table 2 is for the RCID's 6-PUS matrix form; this model is a {}.\n",
            model.kind().name()
        );
    }
    let mut family = vec![];
    if args.io.model.model.is_some() {
        family.push((format!("this model ({})", model.kind().name()), fast_path_rows(&model)?));
    }
    for (name, _) in pardyn::model::PRESETS {
        let m = pardyn::Model::preset(name)?;
        family.push((format!("{name} ({})", m.kind().name()), fast_path_rows(&m)?));
    }
    text += &render_family(&family, args.executed);
    args.io.write(|out| Ok(out.write_all(text.as_bytes())?))
}
