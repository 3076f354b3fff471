//! The drives over a motion: peaks, RMS currents and the ratings a motion exceeds (`pardyn check`,
//! `simulate`); the drive itself, its mechanics, transmission and electrics are the core's
//! ([`pardyn_core::drive`]).

pub use pardyn_core::drive::*;

use nalgebra::Vector6;

/// The largest value of a quantity over a motion, and where (the caller's line and time).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Peak {
    /// The largest |value|.
    pub value: f64,
    /// The input line (or record) where it is reached.
    pub line: u64,
    /// Its time, s, where the motion is timed.
    pub t: Option<f64>,
}

impl Peak {
    fn raise(&mut self, value: f64, line: u64, t: Option<f64>) {
        if value.abs() > self.value {
            *self = Peak { value: value.abs(), line, t };
        }
    }
}

/// A drive rating that a motion exceeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exceedance {
    /// The `[drive]` key of the rating: `current_peak`, `current_continuous` (against the RMS
    /// current), `voltage`, `speed`.
    pub rating: &'static str,
    /// The actuator, 1..6.
    pub actuator: usize,
    /// What the motion needs (A, V or rad/s).
    pub value: f64,
    /// The rating.
    pub limit: f64,
    /// Where, for a peak (none for the RMS current, a figure of the whole motion).
    pub at: Option<Peak>,
}

/// What a motion asks of the drives, sample by sample ([`Duty::add`]): each motor's peak and RMS
/// current, largest voltage and speed, and the electrical energy drawn from the supply and fed
/// back into it. The RMS and the energies integrate over time by the trapezoidal rule (over the
/// sample index where the motion has no time).
#[derive(Debug, Clone, PartialEq)]
pub struct Duty {
    drive: Drive,
    /// |I| per actuator, A.
    pub current: [Peak; 6],
    /// |U| per actuator, V.
    pub voltage: [Peak; 6],
    /// |ω_m| per actuator, rad/s.
    pub speed: [Peak; 6],
    /// ∫ max(U I, 0) dt summed over the actuators, J.
    pub drawn: f64,
    /// ∫ max(−U I, 0) dt summed over the actuators, J (what a regenerative supply takes back).
    pub regenerated: f64,
    /// ∫ I² dt per actuator, A²·s.
    current2: [f64; 6],
    /// The span of time covered, s.
    duration: f64,
    /// The previous sample: t, I_i, U_i I_i.
    last: Option<(f64, [f64; 6], [f64; 6])>,
}

impl Duty {
    /// An empty duty for `drive`, which must give `torque_constant` and `resistance`.
    pub fn new(drive: &Drive) -> Result<Self, MissingKey> {
        drive.motor(0, 0.0, 0.0)?;
        Ok(Duty {
            drive: drive.clone(),
            current: [Peak::default(); 6],
            voltage: [Peak::default(); 6],
            speed: [Peak::default(); 6],
            drawn: 0.0,
            regenerated: 0.0,
            current2: [0.0; 6],
            duration: 0.0,
            last: None,
        })
    }

    /// Adds the sample at time `t` (s; the sample index for an untimed motion), from input line
    /// `line`, with joint forces `tau` and rates `q_dot`; returns its motors.
    pub fn add(
        &mut self,
        t: f64,
        line: u64,
        timed: bool,
        tau: &Vector6<f64>,
        q_dot: &Vector6<f64>,
    ) -> [MotorPoint; 6] {
        let motors = self.drive.motors(tau, q_dot).expect("checked by Duty::new");
        let at = timed.then_some(t);
        let mut current = [0.0; 6];
        let mut power = [0.0; 6];
        for (i, m) in motors.iter().enumerate() {
            self.current[i].raise(m.current, line, at);
            self.voltage[i].raise(m.voltage, line, at);
            self.speed[i].raise(m.speed, line, at);
            current[i] = m.current;
            power[i] = m.electrical_power;
        }
        if let Some((t0, c0, p0)) = self.last {
            let dt = t - t0;
            self.duration += dt;
            for i in 0..6 {
                self.current2[i] += 0.5 * (c0[i] * c0[i] + current[i] * current[i]) * dt;
                self.drawn += 0.5 * (p0[i].max(0.0) + power[i].max(0.0)) * dt;
                self.regenerated += 0.5 * ((-p0[i]).max(0.0) + (-power[i]).max(0.0)) * dt;
            }
        }
        self.last = Some((t, current, power));
        motors
    }

    /// The RMS current of each actuator over the motion, A (the peak where it is one sample).
    pub fn rms_current(&self) -> [f64; 6] {
        std::array::from_fn(|i| {
            if self.duration > 0.0 {
                (self.current2[i] / self.duration).sqrt()
            } else {
                self.current[i].value
            }
        })
    }

    /// The drive's ratings the motion exceeds (those it gives): the peak current, the RMS current
    /// against the continuous one, the voltage against the bus (the speed–torque envelope) and
    /// the motor speed, per actuator.
    pub fn exceeded(&self) -> Vec<Exceedance> {
        let d = &self.drive;
        let rms = self.rms_current();
        let mut out = vec![];
        for i in 0..6 {
            let peaks = [
                ("current_peak", d.current_peak, self.current[i]),
                ("voltage", d.voltage, self.voltage[i]),
                ("speed", d.speed, self.speed[i]),
            ];
            for (rating, limit, peak) in peaks {
                if let Some(limit) = limit.map(|l| l[i]).filter(|&l| peak.value > l) {
                    out.push(Exceedance {
                        rating,
                        actuator: i + 1,
                        value: peak.value,
                        limit,
                        at: Some(peak),
                    });
                }
            }
            if let Some(limit) = d.current_continuous.map(|l| l[i]).filter(|&l| rms[i] > l) {
                out.push(Exceedance {
                    rating: "current_continuous",
                    actuator: i + 1,
                    value: rms[i],
                    limit,
                    at: None,
                });
            }
        }
        out
    }

    /// The drive.
    pub fn drive(&self) -> &Drive {
        &self.drive
    }
}
