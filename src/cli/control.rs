//! `pardyn control`: the fixed-rate control loop over UDP ([`pardyn::control_loop`] each cycle,
//! the protocol of `docs/protocol.md`). The loop thread wakes at absolute deadlines
//! (`clock_nanosleep` with `TIMER_ABSTIME` on `CLOCK_MONOTONIC`, optionally spinning the last
//! microseconds), drains the socket, runs one cycle, sends the command and hands a telemetry row
//! to a writer thread through a lock-free ring (`rtrb`): it does no file I/O, takes no lock and
//! allocates nothing once it runs.

use std::io::Write;
use std::net::SocketAddr;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};

use pardyn::control_loop::{ControlLoop, Cycle, LoopSettings, Reason, SafeAction, check_reference};
use pardyn::number::{readable, write_shortest};
use pardyn::protocol::{Command, DropCounts, LoopState, Message, MessageType, Status};
use pardyn::realtime::{self, now, sleep_until};
use pardyn::setpoint::SmoothingLimits;
use pardyn::simulate::ControllerKind;
use pardyn::trajectory::Trajectory;
use pardyn::udp::Link;

use super::ModelArg;
use super::controller::{ControllerArgs, ControllerChoice};
use super::files::{Sink, catch_signals, interrupted};
use super::plant::read_key;
use super::run::read_trajectory;
use super::simulate::{Builtin, builtin_trajectory};

/// The safe actions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SafeChoice {
    /// Hold with damping: the gravity forces at the last good pose minus the damping times q̇.
    Hold,
    /// Zero force (drives whose brakes engage on it).
    Zero,
}

/// The command mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CommandChoice {
    /// Actuator forces, from the controller.
    Force,
    /// Actuator positions and rates of the reference, with the feedforward force.
    Position,
}

/// Arguments of `pardyn control`.
#[derive(Debug, Args)]
pub struct ControlArgs {
    #[command(flatten)]
    model: ModelArg,
    #[command(flatten)]
    control: ControllerArgs,
    /// The reference: a trajectory CSV (t, x..phi, optionally the rates and accelerations).
    #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["builtin", "setpoints"])]
    trajectory: Option<PathBuf>,
    /// A built-in reference when no file is given [default: hold].
    #[arg(long, value_enum, conflicts_with = "setpoints")]
    builtin: Option<Builtin>,
    /// Live setpoints: the source's address (only its setpoints are heard), smoothed within the
    /// --smooth-* limits; the loop holds its start pose until the first and runs until a signal
    /// or --duration.
    #[arg(long, value_name = "ADDR")]
    setpoints: Option<SocketAddr>,
    /// The address setpoints are received on.
    #[arg(long, default_value = "127.0.0.1:47002", value_name = "ADDR", requires = "setpoints")]
    setpoint_listen: SocketAddr,
    /// Streaming: once setpoints have come, none for this long is a fault, ms.
    #[arg(long, default_value_t = 250.0, value_name = "MS", requires = "setpoints")]
    setpoint_watchdog: f64,
    /// The smoothed setpoints' limits on x, y, z: speed, acceleration, jerk (m/s, m/s², m/s³).
    #[arg(long, default_value = "0.5,5,50", value_name = "V,A,J", requires = "setpoints")]
    smooth_linear: String,
    /// The smoothed setpoints' limits on ψ, θ, φ: speed, acceleration, jerk (rad/s, rad/s²,
    /// rad/s³).
    #[arg(long, default_value = "1,10,100", value_name = "V,A,J", requires = "setpoints")]
    smooth_angular: String,
    /// The robot's address (commands go there; only its robot states are heard).
    #[arg(long, default_value = "127.0.0.1:47001")]
    robot: SocketAddr,
    /// The address the loop receives robot states on (and sends from).
    #[arg(long, default_value = "127.0.0.1:47000")]
    listen: SocketAddr,
    /// Cycles per second, Hz (100 to 4000).
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// Run time, s [default: the reference's duration].
    #[arg(long)]
    duration: Option<f64>,
    /// No fresh robot state for this long trips the watchdog, ms.
    #[arg(long, default_value_t = 50.0)]
    watchdog: f64,
    /// What the loop commands after a fault, a signal and at the end.
    #[arg(long, value_enum, default_value = "hold")]
    safe_action: SafeChoice,
    /// The commands: forces, or positions for drives that close their own position loop (the
    /// reference's actuator positions and rates with the feedforward force; with `--controller
    /// feedforward`).
    #[arg(long, value_enum, default_value = "force")]
    command: CommandChoice,
    /// How long the safe action is sent after a signal or the end before the loop exits, s (at
    /// most 1: two seconds after a signal the program ends whatever it is doing).
    #[arg(long, default_value_t = 0.2)]
    ramp: f64,
    /// Actuator force limit (N, or N·m for 6-RUS), one value or six: commands are clamped to it
    /// [default: `force` in the model file's `[limits]`, else none].
    #[arg(long, value_name = "TAU")]
    force_limit: Option<String>,
    /// Actuator speed limit (m/s, or rad/s for 6-RUS), one value or six: faster is a fault
    /// [default: `speed` in the model file's `[limits]`, else none].
    #[arg(long, value_name = "QDOT")]
    speed_limit: Option<String>,
    /// Shared key file (at least 16 bytes): every datagram carries an HMAC-SHA-256, and robot
    /// states without a valid one are dropped.
    #[arg(long, value_name = "FILE")]
    key: Option<PathBuf>,
    /// A monitor's address: the loop's status (state, reason, counters) goes there --status-rate
    /// times a second and once at the end.
    #[arg(long, value_name = "ADDR")]
    status: Option<SocketAddr>,
    /// Status messages per second, Hz (at most the loop's rate).
    #[arg(long, default_value_t = 10.0, value_name = "HZ")]
    status_rate: f64,
    /// Telemetry CSV: one row per cycle (written by a separate thread).
    #[arg(long, value_name = "FILE.csv")]
    telemetry: Option<PathBuf>,
    /// Spin the last microseconds before each deadline instead of sleeping (less jitter, one core
    /// busy).
    #[arg(long, default_value_t = 0.0, value_name = "US")]
    spin: f64,
    /// Real-time: SCHED_FIFO priority 80 and mlockall (a message, and a run without, when the
    /// system does not permit it).
    #[arg(long)]
    realtime: bool,
    /// Pin the loop thread to this CPU.
    #[arg(long, value_name = "N")]
    cpu: Option<usize>,
    /// The machine's floor: the loop's clock alone (the same deadlines, sleep and spin), no
    /// socket and no cycle, for --duration s [default 10]; prints the same lateness figures.
    #[arg(long)]
    bare: bool,
}

/// The bare loop of `--bare`: the lateness of the clock alone.
fn bare_loop(args: &ControlArgs, period: f64, spin: f64) -> Result<()> {
    let duration = args.duration.unwrap_or(10.0);
    if !(duration.is_finite() && duration > 0.0) {
        bail!("--duration must be a positive number of seconds, got {duration}");
    }
    catch_signals();
    for note in realtime::setup(args.realtime.then_some(LOOP_PRIORITY), args.cpu) {
        eprintln!("pardyn control: {note}");
    }
    let n = (duration * args.rate).ceil() as usize;
    let mut lateness = Vec::with_capacity(n);
    let start = now();
    for k in 0..n {
        if interrupted() {
            break;
        }
        let deadline = start + k as f64 * period;
        sleep_until(deadline, spin);
        lateness.push(now() - deadline);
    }
    let misses = lateness.iter().filter(|&&l| l > period).count();
    eprintln!(
        "pardyn control --bare: {} cycles at {} Hz, spin {} µs; {misses} cycles late by more than a period; \
         lateness {}",
        lateness.len(),
        readable(args.rate),
        readable(args.spin),
        percentiles(&mut lateness, &LATENESS),
    );
    Ok(())
}

/// One cycle's telemetry.
#[derive(Debug, Clone, Copy, Default)]
struct Row {
    t: f64,
    late: f64,
    compute: f64,
    io: f64,
    age: f64,
    /// The robot state's sequence number and its sender's timestamp, s.
    sequence: Option<(u32, f64)>,
    q: [f64; 6],
    q_dot: [f64; 6],
    x: [f64; 6],
    x_ref: [f64; 6],
    tau: [f64; 6],
    state: u8,
    reason: u8,
    saturated: bool,
}

/// Cycles of telemetry the ring holds: 4 s at 4 kHz, for a writer held up by a slow disk.
const RING: usize = 16_384;

/// The loop's SCHED_FIFO priority under `--realtime`.
const LOOP_PRIORITY: i32 = 80;

/// The value at fraction `p` of sorted `v` (nearest rank).
fn percentile(v: &[f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let k = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    v[k]
}

/// Times (s), sorted here, at the fractions `at` as "p50 1.23 µs, p99 …, max … µs" (1.0 is
/// the max).
pub(super) fn percentiles(v: &mut [f64], at: &[f64]) -> String {
    v.sort_by(f64::total_cmp);
    let name = |p: f64| if p == 1.0 { "max".to_string() } else { format!("p{}", readable(100.0 * p)) };
    at.iter().map(|&p| format!("{} {:.2} µs", name(p), percentile(v, p) * 1e6)).collect::<Vec<_>>().join(", ")
}

/// The lateness, compute and I/O times are kept for this long at most, s: a run until a signal
/// keeps its first ten minutes.
pub(super) const MAX_TIMED: f64 = 600.0;

/// The unspecified address of `to`'s family (a socket that reaches a monitor off this machine).
fn unspecified(to: &SocketAddr) -> std::net::IpAddr {
    if to.is_ipv4() { std::net::Ipv4Addr::UNSPECIFIED.into() } else { std::net::Ipv6Addr::UNSPECIFIED.into() }
}

/// A `V,A,J` triple of positive limits.
fn smoothing(option: &str, text: &str) -> Result<[f64; 3]> {
    let names = ["speed", "acceleration", "jerk"];
    let v = super::parse_numbers(option, text, &names)?;
    if let Some(k) = (0..3).find(|&k| !(v[k].is_finite() && v[k] > 0.0)) {
        bail!("{option}: the {} limit must be a positive number, got {}", names[k], v[k]);
    }
    Ok([v[0], v[1], v[2]])
}

/// The lateness fractions every summary gives.
pub(super) const LATENESS: [f64; 4] = [0.5, 0.99, 0.999, 1.0];

fn write_rows(mut sink: Sink, mut rx: rtrb::Consumer<Row>) -> Result<usize> {
    let mut head = vec!["t", "late", "compute", "io", "state_age", "state_sequence", "state_time"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    for prefix in ["q", "dq", "x_", "ref_", "tau"] {
        let names: Vec<String> = match prefix {
            "x_" | "ref_" => ["x", "y", "z", "psi", "theta", "phi"]
                .iter()
                .map(|n| if prefix == "x_" { n.to_string() } else { format!("ref_{n}") })
                .collect(),
            p => (1..=6).map(|i| format!("{p}{i}")).collect(),
        };
        head.extend(names);
    }
    head.extend(["state", "reason", "saturated"].map(String::from));
    writeln!(sink, "{}", head.join(","))?;
    let mut line = Vec::with_capacity(1024);
    let mut rows = 0;
    loop {
        match rx.pop() {
            Ok(r) => {
                line.clear();
                // Before the first robot state its age is unknown: an empty field.
                for (k, v) in [r.t, r.late, r.compute, r.io, r.age].iter().enumerate() {
                    if k > 0 {
                        line.push(b',');
                    }
                    if v.is_finite() {
                        write_shortest(&mut line, *v);
                    }
                }
                match r.sequence {
                    Some((n, stamp)) => {
                        write!(line, ",{n},")?;
                        write_shortest(&mut line, stamp);
                    }
                    None => line.extend_from_slice(b",,"),
                }
                for a in [&r.q, &r.q_dot, &r.x, &r.x_ref, &r.tau] {
                    for v in a {
                        line.push(b',');
                        write_shortest(&mut line, *v);
                    }
                }
                line.extend_from_slice(
                    format!(",{},{},{}\n", r.state, r.reason, u8::from(r.saturated)).as_bytes(),
                );
                sink.write_all(&line)?;
                rows += 1;
            }
            Err(_) if rx.is_abandoned() => break,
            Err(_) => std::thread::sleep(std::time::Duration::from_millis(2)),
        }
    }
    sink.commit()?;
    Ok(rows)
}

/// Runs the subcommand.
pub fn run(args: &ControlArgs) -> Result<()> {
    if !(args.rate.is_finite() && (100.0..=4000.0).contains(&args.rate)) {
        bail!("--rate must be in [100, 4000] Hz, got {}", args.rate);
    }
    if !(args.watchdog.is_finite() && args.watchdog > 0.0) {
        bail!("--watchdog must be a positive number of ms, got {}", args.watchdog);
    }
    for (name, v) in [("--ramp", args.ramp), ("--spin", args.spin)] {
        if !(v.is_finite() && v >= 0.0) {
            bail!("{name} must be a non-negative number, got {v}");
        }
    }
    if args.ramp > 1.0 {
        bail!("--ramp must be at most 1 s (two seconds after a signal the program ends), got {}", args.ramp);
    }
    let period = 1.0 / args.rate;
    if args.spin * 1e-6 >= period {
        bail!("--spin {} µs must be shorter than the period ({} µs)", args.spin, readable(period * 1e6));
    }
    if args.bare {
        return bare_loop(args, period, args.spin * 1e-6);
    }
    let key = args.key.as_deref().map(read_key).transpose()?;
    let model = args.model.load()?;
    let reference: Option<Box<dyn Trajectory>> = match (&args.trajectory, args.setpoints) {
        (_, Some(_)) => None,
        (Some(p), None) => Some(Box::new(read_trajectory(p)?)),
        (None, None) => Some(builtin_trajectory(&model, args.builtin.unwrap_or(Builtin::Hold), 0.0)?),
    };
    let duration = match (args.duration, &reference) {
        (Some(d), _) => d,
        (None, Some(r)) => r.duration(),
        (None, None) => f64::INFINITY, // streaming: until a signal
    };
    if !(duration > 0.0) || (duration.is_infinite() && args.duration.is_some()) {
        bail!("--duration must be a positive number of seconds, got {duration}");
    }
    if !(args.setpoint_watchdog.is_finite() && args.setpoint_watchdog > 0.0) {
        bail!("--setpoint-watchdog must be a positive number of ms, got {}", args.setpoint_watchdog);
    }
    let mut settings = LoopSettings::for_model(&model);
    settings.watchdog = args.watchdog * 1e-3;
    settings.setpoint_watchdog = args.setpoint_watchdog * 1e-3;
    settings.safe_action = match args.safe_action {
        SafeChoice::Hold => SafeAction::Hold,
        SafeChoice::Zero => SafeAction::Zero,
    };
    if let Some(t) = &args.force_limit {
        settings.force_limit = Some(super::parse_per_actuator("--force-limit", t)?);
    }
    if let Some(t) = &args.speed_limit {
        settings.speed_limit = Some(super::parse_per_actuator("--speed-limit", t)?);
    }
    if args.command == CommandChoice::Position {
        if args.control.controller != ControllerChoice::Feedforward {
            bail!(
                "--command position sends the reference's positions with the feedforward force: it takes \
                 --controller feedforward (the drives close the position loop), not {}",
                ControllerKind::from(args.control.controller).name()
            );
        }
        settings.position_mode = true;
    }
    let controller = args.control.build(&model)?;
    let name = controller.name();
    let mut lp = match reference {
        Some(r) => {
            if let Err(fault) = check_reference(&model, &settings, r.as_ref(), period) {
                bail!("the reference cannot be commanded: {fault}; nothing was sent");
            }
            ControlLoop::new(model, controller, r, settings)
        }
        None => {
            let limits = SmoothingLimits {
                linear: smoothing("--smooth-linear", &args.smooth_linear)?,
                angular: smoothing("--smooth-angular", &args.smooth_angular)?,
            };
            ControlLoop::streaming(model, controller, &limits, period, settings)?
        }
    };

    let mut link = Link::bind(args.listen, args.robot, key.clone())
        .with_context(|| format!("cannot listen on {}", args.listen))?;
    let mut monitor = match args.status {
        Some(to) => {
            if !(args.status_rate.is_finite() && args.status_rate > 0.0 && args.status_rate <= args.rate) {
                bail!("--status-rate must be in (0, --rate] Hz, got {}", args.status_rate);
            }
            // From loopback to a monitor on this machine, else from any interface.
            let local = SocketAddr::new(if to.ip().is_loopback() { to.ip() } else { unspecified(&to) }, 0);
            Some(
                Link::bind(local, to, key.clone())
                    .with_context(|| format!("cannot open a socket for --status {to}"))?,
            )
        }
        None => None,
    };
    let status_every = (args.rate / args.status_rate).round().max(1.0) as u64;
    let mut source = match args.setpoints {
        Some(from) => Some(
            Link::bind(args.setpoint_listen, from, key)
                .with_context(|| format!("cannot listen for setpoints on {}", args.setpoint_listen))?,
        ),
        None => None,
    };
    let inputs: Vec<&std::path::Path> = args.trajectory.iter().map(PathBuf::as_path).collect();
    let sink = args.telemetry.as_deref().map(|p| Sink::open(Some(p), &inputs)).transpose()?;
    let (mut tx, rx) = rtrb::RingBuffer::<Row>::new(RING);
    let writer = sink.map(|s| std::thread::spawn(move || write_rows(s, rx)));
    catch_signals();
    for note in realtime::setup(args.realtime.then_some(LOOP_PRIORITY), args.cpu) {
        eprintln!("pardyn control: {note}");
    }

    // Preallocated before the loop: one entry per cycle, for the first ten minutes at most.
    let cycles_planned = ((duration.min(MAX_TIMED) + args.ramp) * args.rate).ceil() as usize + 16;
    let mut lateness = Vec::with_capacity(cycles_planned);
    let mut compute = Vec::with_capacity(cycles_planned);
    let mut io_time = Vec::with_capacity(cycles_planned);
    let mut error_sq = [0.0_f64; 2];
    let mut running_cycles = 0u64;
    let (mut states, mut misses, mut saturations, mut ring_full) = (0u64, 0u64, 0u64, 0u64);
    let mut setpoints = 0u64;
    let start = now();
    let mut stop_at: Option<f64> = None;
    let mut k = 0u64;
    // The newest robot state's sequence number and the robot's clock when it sent it (s): the
    // state the cycle uses.
    let mut state_sequence: Option<(u32, f64)> = None;
    let spin = args.spin * 1e-6;
    loop {
        let deadline = start + k as f64 * period;
        sleep_until(deadline, spin);
        let woke = now();
        let late = woke - deadline;
        let t = woke - start;
        if late > period {
            misses += 1;
        }
        // Every datagram waiting: robot states from the robot only, the newest kept.
        link.drain(
            MessageType::RobotState,
            || false,
            |h, m| {
                if let Message::RobotState(s) = m {
                    lp.receive(s, t);
                    state_sequence = Some((h.sequence, h.timestamp_ns as f64 * 1e-9));
                    states += 1;
                }
            },
        )
        .context("receiving")?;
        if let Some(source) = source.as_mut() {
            source
                .drain(
                    MessageType::Setpoint,
                    || false,
                    |_, m| {
                        if let Message::Setpoint(sp) = m {
                            lp.receive_setpoint(&sp, t);
                            setpoints += 1;
                        }
                    },
                )
                .context("receiving setpoints")?;
        }
        if stop_at.is_none() && (interrupted() || t >= duration) {
            lp.stop(Reason::Stop);
            stop_at = Some(t);
        }
        if stop_at.is_none() && lp.state() == LoopState::Safe {
            stop_at = Some(t); // a fault: the safe action for the ramp, then exit
        }
        let received = now();
        let c: Cycle = lp.cycle(t);
        let computed = now();
        if let Some(cmd) = c.command {
            // Named by the state it answers, so that the robot can time the round trip.
            let cmd = Command { state_sequence: state_sequence.map(|(s, _)| s), ..cmd };
            link.send(&Message::Command(cmd), (t * 1e9) as u64).context("sending the command")?;
        }
        let spent = computed - received;
        let io = (received - woke) + (now() - computed);
        if lateness.len() < lateness.capacity() {
            lateness.push(late);
            compute.push(spent);
            io_time.push(io);
        }
        if c.state == LoopState::Running {
            running_cycles += 1;
            let e = c.x - c.x_ref;
            error_sq[0] += e.fixed_rows::<3>(0).norm_squared();
            error_sq[1] += e.fixed_rows::<3>(3).norm_squared();
        }
        saturations += u64::from(c.saturated);
        let row = Row {
            t,
            late,
            compute: spent,
            io,
            age: c.state_age,
            sequence: state_sequence,
            q: c.q.into(),
            q_dot: c.q_dot.into(),
            x: c.x.into(),
            x_ref: c.x_ref.into(),
            tau: c.tau.into(),
            state: c.state as u8,
            reason: c.reason as u8,
            saturated: c.saturated,
        };
        if writer.is_some() && tx.push(row).is_err() {
            ring_full += 1;
        }
        k += 1;
        let last = stop_at.is_some_and(|s| t - s >= args.ramp);
        if let Some(monitor) = monitor.as_mut()
            && (k.is_multiple_of(status_every) || last)
        {
            let dropped = link.dropped + source.as_ref().map_or_else(DropCounts::default, |s| s.dropped);
            let status = Status {
                state: if last { LoopState::Stopped } else { c.state },
                reason: lp.reason() as u8,
                cycles: k,
                deadline_misses: misses,
                states,
                dropped,
            };
            monitor.send(&Message::Status(status), (t * 1e9) as u64).context("sending the status")?;
        }
        if last {
            break;
        }
    }
    let reason = lp.reason();
    drop(tx);
    let rows = match writer {
        Some(w) => Some(w.join().map_err(|_| anyhow::anyhow!("the telemetry writer panicked"))??),
        None => None,
    };
    let rms = |s: f64| if running_cycles > 0 { (s / running_cycles as f64).sqrt() } else { 0.0 };
    eprintln!(
        "pardyn control: {name}, {k} cycles at {} Hz over {} s; {states} robot states, {misses} cycles late \
         by more than a period; lateness {}; cycle compute {}; socket I/O {}; tracking RMS {:.4} mm, {:.4} deg \
         over {running_cycles} running cycles; {saturations} cycles clamped; {}; telemetry {}{}; ended: {}",
        readable(args.rate),
        readable((k as f64 * period * 1e3).round() / 1e3),
        percentiles(&mut lateness, &LATENESS),
        percentiles(&mut compute, &[0.5, 0.99, 1.0]),
        percentiles(&mut io_time, &[0.5, 1.0]),
        rms(error_sq[0]) * 1e3,
        rms(error_sq[1]).to_degrees(),
        link.dropped,
        rows.map_or("not written".to_string(), |r| format!("{r} rows")),
        if ring_full > 0 {
            format!(" ({ring_full} rows lost: the writer fell behind)")
        } else {
            String::new()
        },
        if interrupted() && reason == Reason::Stop { "stopped by a signal" } else { reason.describe() }
    );
    if let Some(source) = &source {
        eprintln!(
            "pardyn control: {setpoints} setpoints from {}, {} refused (beyond the strokes' soft limits or the \
             conditioning bound); {}",
            args.setpoints.expect("a source"),
            lp.setpoints_rejected(),
            source.dropped
        );
    }
    if states == 0 {
        bail!(
            "no robot state came from {} ({} datagrams dropped): is the robot there, at that address, with \
             the same key?",
            args.robot,
            link.dropped.total()
        );
    }
    if reason != Reason::Stop {
        bail!("the loop stopped in its safe action: {}", reason.describe());
    }
    Ok(())
}
