//! `pardyn plant`: a simulated robot on a UDP socket that speaks the control protocol
//! (`docs/protocol.md`): every period it takes the newest command from its controller,
//! integrates the model ([`pardyn::plant::Plant`]) and sends its robot state back.

use std::collections::VecDeque;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::Args;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use pardyn::number::readable;
use pardyn::plant::{Imperfections, Plant};
use pardyn::protocol::{self, Key, MAX_PACKET, Message, MessageType};
use pardyn::udp::{Link, RoundTrips};

use super::ModelArg;
use super::control::{LATENESS, MAX_TIMED, percentiles};
use super::files::{catch_signals, interrupted};

/// Arguments of `pardyn plant`.
#[derive(Debug, Args)]
pub struct PlantArgs {
    #[command(flatten)]
    model: ModelArg,
    /// Address the plant receives commands on.
    #[arg(long, default_value = "127.0.0.1:47001")]
    listen: SocketAddr,
    /// The controller's address: robot states go there, and only its commands are heard.
    #[arg(long, default_value = "127.0.0.1:47000")]
    controller: SocketAddr,
    /// Steps per second: the plant integrates one period and sends one robot state per step, Hz.
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// RK4 steps per period.
    #[arg(long, default_value_t = 4)]
    substeps: usize,
    /// Stop after this many seconds (default: run until SIGINT or SIGTERM).
    #[arg(long)]
    duration: Option<f64>,
    /// Shared key file (at least 16 bytes): every datagram carries an HMAC-SHA-256 and commands
    /// without a valid one are dropped.
    #[arg(long, value_name = "FILE")]
    key: Option<PathBuf>,
    /// Gaussian noise on the measured q, standard deviation (m, or rad for 6-RUS); the rates get
    /// it times √2 · rate.
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// The encoders' resolution: measured q rounded to multiples of it (m or rad).
    #[arg(long, default_value_t = 0.0)]
    quantization: f64,
    /// The drives' force limit: applied forces clamped to ± this (N, or N·m for 6-RUS).
    #[arg(long)]
    saturation: Option<f64>,
    /// The robot's platform mass and inertia are (1 + this) times the model's: a payload the
    /// controller does not know of.
    #[arg(long, default_value_t = 0.0)]
    payload_mismatch: f64,
    /// Each robot state is sent this long after it is measured, ms.
    #[arg(long, default_value_t = 0.0)]
    delay: f64,
    /// Each datagram, either way, is lost with this probability.
    #[arg(long, default_value_t = 0.0)]
    loss: f64,
    /// Seed of the noise and the losses.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Poll for commands without sleeping over the last microseconds before each step (its
    /// states then leave on time whatever the kernel's timer wakeups; one core busy), µs.
    #[arg(long, value_name = "US", default_value_t = 0.0)]
    spin: f64,
    /// Real-time: SCHED_FIFO priority 70, below `pardyn control --realtime`'s 80, and mlockall (a
    /// message, and a run without, when the system does not permit it).
    #[arg(long)]
    realtime: bool,
}

/// The plant's SCHED_FIFO priority under `--realtime`: below the loop's, so that on one core the
/// loop runs first.
const PLANT_PRIORITY: i32 = 70;

/// The highest step rate, Hz: a period under 100 µs is below what a user-space loop on a
/// general-purpose kernel keeps.
const MAX_RATE: f64 = 10_000.0;

/// Reads a key file.
pub fn read_key(path: &std::path::Path) -> Result<Key> {
    let bytes =
        std::fs::read(path).with_context(|| format!("cannot read the key file {}", path.display()))?;
    Key::new(&bytes).with_context(|| {
        format!(
            "the key file {} has {} bytes; a key needs at least {}",
            path.display(),
            bytes.len(),
            protocol::MIN_KEY_LEN
        )
    })
}

/// Takes every command waiting (the newest wins), timing the round trip of the state each one
/// names.
fn take_commands(
    link: &mut Link,
    lose: &mut impl FnMut() -> bool,
    plant: &mut Plant,
    trips: &mut RoundTrips,
    commands: &mut u64,
    start: Instant,
) -> Result<()> {
    let now = start.elapsed().as_secs_f64();
    link.drain(MessageType::Command, lose, |_, m| {
        if let Message::Command(c) = m {
            if let Some(s) = c.state_sequence {
                trips.answered(s, now);
            }
            plant.command(c);
            *commands += 1;
        }
    })
    .context("receiving")
}

/// Runs the subcommand.
pub fn run(args: &PlantArgs) -> Result<()> {
    if !(args.rate.is_finite() && args.rate > 0.0 && args.rate <= MAX_RATE) {
        bail!("--rate must be in (0, {MAX_RATE}] Hz, got {}", args.rate);
    }
    if args.substeps == 0 || args.substeps > 1000 {
        bail!("--substeps must be in 1..=1000, got {}", args.substeps);
    }
    if let Some(d) = args.duration
        && !(d.is_finite() && d > 0.0)
    {
        bail!("--duration must be a positive number of seconds, got {d}");
    }
    for (name, v) in [("--noise", args.noise), ("--quantization", args.quantization), ("--delay", args.delay)]
    {
        if !(v.is_finite() && v >= 0.0) {
            bail!("{name} must be a non-negative number, got {v}");
        }
    }
    if !(0.0..1.0).contains(&args.loss) {
        bail!("--loss must be a probability in [0, 1), got {}", args.loss);
    }
    if !(args.spin.is_finite() && args.spin >= 0.0 && args.spin * 1e-6 < 1.0 / args.rate) {
        bail!("--spin must be a non-negative number of µs shorter than the period, got {}", args.spin);
    }
    let spin = Duration::from_secs_f64(args.spin * 1e-6);
    if args.saturation.is_some_and(|v| !(v.is_finite() && v > 0.0)) {
        bail!("--saturation must be a positive force");
    }
    if !(args.payload_mismatch.is_finite() && args.payload_mismatch > -1.0) {
        bail!("--payload-mismatch must be more than -1, got {}", args.payload_mismatch);
    }
    let key = args.key.as_deref().map(read_key).transpose()?;
    let model = args.model.load()?.with_platform_scaled(1.0 + args.payload_mismatch)?;
    let mut link = Link::bind(args.listen, args.controller, key)
        .with_context(|| format!("cannot listen on {}", args.listen))?;
    catch_signals();
    for note in pardyn::realtime::setup(args.realtime.then_some(PLANT_PRIORITY), None) {
        eprintln!("pardyn plant: {note}");
    }
    let imperfections = Imperfections {
        noise: args.noise,
        quantization: args.quantization,
        saturation: args.saturation,
        rate: args.rate,
        seed: args.seed,
    };
    let mut plant = Plant::with_imperfections(model, imperfections);
    let mut losses = StdRng::seed_from_u64(args.seed.wrapping_add(1));
    let mut lost = 0u64;
    // Whether the next datagram, either way, is lost (`--loss`).
    let mut lose = || {
        let gone = args.loss > 0.0 && losses.random::<f64>() < args.loss;
        lost += u64::from(gone);
        gone
    };
    // Robot states waiting out the delay: (when to send, the datagram).
    let delay_steps = (args.delay * 1e-3 * args.rate).round() as usize;
    let mut queue: VecDeque<(u64, [u8; MAX_PACKET], usize)> = VecDeque::with_capacity(delay_steps + 2);
    let period = 1.0 / args.rate;
    let steps = args.duration.map(|d| (d * args.rate).round() as u64);
    let mut out = [0u8; MAX_PACKET];
    let (mut commands, mut late) = (0u64, 0u64);
    // Round trips of the states of the last second (at least the delay's and a margin), for the
    // first ten minutes.
    let window = (args.rate as usize).max(delay_steps + 64);
    let mut trips = RoundTrips::new(window, (MAX_TIMED * args.rate) as usize);
    let start = Instant::now();
    let mut step = 0u64;
    let mut failure = None;
    while !interrupted() && steps.is_none_or(|n| step < n) {
        // Every datagram waiting: the newest valid command wins.
        take_commands(&mut link, &mut lose, &mut plant, &mut trips, &mut commands, start)?;
        let state = plant.advance(period, args.substeps).and_then(|()| plant.robot_state());
        let state = match state {
            Ok(s) => s,
            Err(e) => {
                failure = Some(e);
                break;
            }
        };
        let measured = start.elapsed();
        trips.sent(link.sequence(), measured.as_secs_f64());
        let n = link.encode(&Message::RobotState(state), measured.as_nanos() as u64, &mut out);
        queue.push_back((step + delay_steps as u64, out, n));
        while queue.front().is_some_and(|(due, ..)| *due <= step) {
            let (_, datagram, n) = queue.pop_front().expect("checked");
            if !lose() {
                link.send_datagram(&datagram[..n]).context("sending the robot state")?;
            }
        }
        step += 1;
        let deadline = start + Duration::from_secs_f64(step as f64 * period);
        if Instant::now().saturating_duration_since(deadline) > Duration::from_secs_f64(period) {
            late += 1;
        }
        // Until the next step, each command is taken (and timed) as it comes; within the last
        // `spin` the socket is polled without sleeping.
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            if link.wait(left.saturating_sub(spin)).context("waiting for commands")? {
                take_commands(&mut link, &mut lose, &mut plant, &mut trips, &mut commands, start)?;
            }
        }
    }
    let x = plant.state().x;
    let answered = trips.samples().len();
    eprintln!(
        "plant: {step} steps at {} Hz (t = {} s), {commands} commands used, {}, {late} steps late by more \
         than a period, {lost} datagrams lost on purpose (--loss); round trip from a state's measurement to \
         the command that answers it {} ({answered} states answered); final pose [{}]{}",
        readable(args.rate),
        readable(plant.t),
        link.dropped,
        if answered > 0 { percentiles(trips.samples(), &LATENESS) } else { "not measured".to_string() },
        x.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(", "),
        if interrupted() { " (stopped by a signal)" } else { "" }
    );
    if let Some(e) = failure {
        bail!("the plant stopped at t = {} s: {e}", readable(plant.t));
    }
    Ok(())
}
