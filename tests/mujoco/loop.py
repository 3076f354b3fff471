"""`pardyn control` against the MuJoCo plant (python/examples/mujoco_plant.py): the loop closed
over UDP on 127.0.0.1 around an engine not written here.

    python tests/mujoco/loop.py PARDYN_BINARY WORKDIR

For a preset, the MJCF of `pardyn export-mjcf` is the robot; the loop runs computed torque on
the built-in circle for a few seconds at 500 Hz (a Python plant on this two-core machine keeps
that rate; at 1 kHz it runs late under load). From the loop's telemetry and the plant's own log
of every state it sent (joined on the state's sequence number), it checks:
- the loop's pose (pardyn's forward kinematics of MuJoCo's actuator coordinates) against the
  platform's pose in MuJoCo for the same state, which no pardyn code computed;
- MuJoCo's platform against the reference the loop was tracking, with the state's lag taken out
  (the reference of the cycle at the state's own time), and the loop never leaving `running`.
Exits 1 when a bound is left.

Both processes run under SCHED_FIFO where the system permits it (`--realtime`), and a run is
judged only when both kept their deadlines, and its tracking only when the loop had a state of
its own in nearly every cycle: the loop's telemetry and the plant's log of when it sent each
state say how late each was and which cycles held the command of the last. A stalled process
is not the loop's error: the plant applies a command computed from a state tens of
milliseconds old and the platform leaves the circle by more than the bound (seen on a loaded
machine: 84 of 1,602 cycles late by more than a period, a 19 ms stall, 0.64 mm from the
reference), or the watchdog trips, as it should. Such a run is made again, up to ATTEMPTS
times; when none could be judged the test fails, saying so.
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from crosscheck import rotation  # noqa: E402  (the paper's eq. 4)

HERE = Path(__file__).resolve().parent
PLANT = HERE.parent.parent / "python" / "examples" / "mujoco_plant.py"

# The loop's rate and the plant's RK4 steps per period.
RATE = 500.0
SUBSTEPS = 2
SECONDS = 3.0
# MuJoCo holds the loop closures softly (the export's solimp/solref): the platform it integrates
# is off the rigid closure of its own actuator coordinates by the constraint violation, which
# on these presets under the circle's loads is a small fraction of a micrometre;
# pardyn's forward kinematics solves the rigid closure to 1e-12 (measured 0.03 um and 8e-8 rad
# apart). The bound on the distance between the two poses of P is 1e-6 m, and 1e-6 rad on the
# rotation.
FK_AGREEMENT = 1e-6
# Tracking: computed torque with the default gains on pardyn's model of a robot that MuJoCo
# integrates with soft loop constraints (accelerations 1e-3 apart, the cross-check's figure) and
# one or two periods of command delay (the plant applies a command at its next deadline, so the
# two processes' phase decides): measured 7.4-20 um RMS (14-43 um at worst) on the Gough-Stewart,
# 2-6 um (2-7 um) on the servo hexapod. Bound: 0.1 mm RMS, 0.5 mm at worst (planted: drives 10 % weak
# in the plant give 0.27 mm RMS on the servo hexapod, 1.0 mm on the Gough-Stewart).
TRACKING_RMS = 1e-4
TRACKING_MAX = 5e-4
# A run is too loaded to judge when a process stalled for more than STALL_PERIODS periods (the
# watchdog trips at 25) or more than LATE_FRACTION of its cycles were late by more than a
# period. Measured on this two-core machine without other work, under SCHED_FIFO: at most a
# few cycles late, the longest 1-3 ms; at normal priority beside eight busy processes: 41-63
# late, stalls of 7 ms and watchdog trips.
STALL_PERIODS = 4
LATE_FRACTION = 0.02
# Nor is a run that leaves the tracking bound while more than HELD_FRACTION of the loop's
# cycles had no state of their own (the plant's state came after the loop's read, and the loop
# held the command of the last): the bound is for one or two periods of command delay, not
# three. Measured: 1-6 such cycles on a quiet machine; a CI run with neither process late (the
# plant once by 3.1 ms) held 111 of 1,500 on the Gough-Stewart and tracked 116 um RMS, 281 um at
# worst; a loaded one held 46-104 in four runs and tracked 7-41 um RMS, within the bound.
HELD_FRACTION = 0.02
ATTEMPTS = 4
RUNNING = 1
# Telemetry reasons: 0 none, 9 stopped (the end of --duration); any other is a fault.
REASONS_OK = {0, 9}


def angle_between(a, b):
    c = (np.trace(a.T @ b) - 1.0) / 2.0
    return math.acos(max(-1.0, min(1.0, c)))


def table(path):
    lines = Path(path).read_text().splitlines()
    head = lines[0].split(",")
    return head, [[float(v) if v else math.nan for v in line.split(",")] for line in lines[1:]]


def run(binary, workdir, preset, port):
    xml = workdir / f"{preset}.xml"
    subprocess.run([binary, "export-mjcf", "--model", f"preset:{preset}", "--output", str(xml)], check=True)
    plant_log, tel = workdir / f"{preset}-plant.csv", workdir / f"{preset}-telemetry.csv"
    control_addr, plant_addr = f"127.0.0.1:{port}", f"127.0.0.1:{port + 1}"
    plant = subprocess.Popen(
        [sys.executable, str(PLANT), str(xml), "--listen", plant_addr, "--controller", control_addr,
         "--rate", str(RATE), "--substeps", str(SUBSTEPS), "--duration", str(SECONDS + 3.0), "--log", str(plant_log),
         "--realtime"],
        stderr=subprocess.PIPE, text=True,
    )
    # MuJoCo loads the model and the plant binds its socket (a second on a quiet machine, more
    # under load: a fixed wait let the loop start first and report the watchdog).
    ready = plant.stderr.readline()
    if "listening on" not in ready:
        raise SystemExit(f"{preset}: the MuJoCo plant did not start: {ready}{plant.stderr.read()}")
    control = subprocess.run(
        [binary, "control", "--model", f"preset:{preset}", "--robot", plant_addr, "--listen", control_addr,
         "--rate", str(RATE), "--builtin", "circle", "--duration", str(SECONDS), "--telemetry", str(tel),
         "--realtime"],
        capture_output=True, text=True,
    )
    plant.terminate()
    _, plant_err = plant.communicate(timeout=10)
    if control.returncode != 0:
        print(control.stderr, plant_err)
        raise SystemExit(f"{preset}: pardyn control against the MuJoCo plant exited {control.returncode}")
    summary = control.stderr.strip().splitlines()[-1]

    ph, prows = table(plant_log)
    by_sequence = {int(r[ph.index("sequence")]): r for r in prows}
    th, trows = table(tel)
    c = {n: th.index(n) for n in th}
    pose, ref = ["x", "y", "z", "psi", "theta", "phi"], ["ref_x", "ref_y", "ref_z", "ref_psi", "ref_theta", "ref_phi"]
    # The reference as a function of the loop's time, to take it at the state's own time.
    times = np.array([r[c["t"]] for r in trows])
    refs = np.array([[r[c[n]] for n in ref] for r in trows])
    # t0: the median over the run of the loop's time of taking state n less n / RATE. (The time
    # the loop took a state at is not the state's: a plant late by a step catches up with two
    # states back to back, and the loop takes the second one period early.)
    running = [r for r in trows if int(r[c["state"]]) == RUNNING]
    t0 = float(np.median([r[c["t"]] - r[c["state_age"]] - r[c["state_sequence"]] / RATE for r in running]))
    fk_worst, fk_angle, errors, reasons, fresh = 0.0, 0.0, [], set(), 0
    for r in trows:
        reasons.add(int(r[c["reason"]]))
        if int(r[c["state"]]) != RUNNING:
            continue
        p = by_sequence[int(r[c["state_sequence"]])]
        p_mj = np.array(p[2:5])
        r_mj = np.array(p[5:14]).reshape(3, 3)
        x = [r[c[n]] for n in pose]
        fk_worst = max(fk_worst, float(np.linalg.norm(p_mj - np.array(x[:3]))))
        fk_angle = max(fk_angle, angle_between(r_mj, rotation(*x[3:])))
        # A cycle without a state of its own holds the command of the last (`pardyn control`).
        fresh += r[c["state_age"]] == 0.0
        # The reference of the moment the state is of: the plant integrates one period and sends
        # state n at its n-th deadline, so on the loop's clock that is t0 + n / RATE.
        t_state = t0 + r[c["state_sequence"]] / RATE
        ref_then = np.array([np.interp(t_state, times, refs[:, k]) for k in range(3)])
        errors.append(float(np.linalg.norm(p_mj - ref_then)))
    errors = np.array(errors)
    rms, worst = float(np.sqrt(np.mean(errors**2))), float(errors.max())
    # How late each process was over the running part of the run: the loop's own `late`, and
    # the plant's time of sending state n against its first running state's time + n periods.
    period = 1.0 / RATE
    loop_late = np.array([r[c["late"]] for r in running])
    sequences = [int(r[c["state_sequence"]]) for r in running]
    sent = np.array([by_sequence[n][ph.index("t_ns")] * 1e-9 for n in range(min(sequences), max(sequences) + 1)])
    plant_late = sent - sent[0] - np.arange(len(sent)) * period
    plant_late -= min(0.0, float(plant_late.min()))
    load, lateness = [], []
    for who, late in [("the loop", loop_late), ("the plant", plant_late)]:
        many, stall = int(np.sum(late > period)), float(late.max())
        lateness.append(f"{who} {many} of {len(late)} cycles late by more than a period, {stall * 1e3:.1f} ms at worst")
        if stall > STALL_PERIODS * period or many > LATE_FRACTION * len(late):
            load.append(lateness[-1])
    print(f"{preset}: {len(errors)} running cycles against MuJoCo at {RATE:.0f} Hz ({len(errors) - fresh} without a "
          f"new state); pardyn's pose of MuJoCo's q "
          f"within {fk_worst * 1e6:.2f} um and {fk_angle:.1e} rad of MuJoCo's platform; MuJoCo's platform "
          f"{rms * 1e6:.1f} um RMS ({worst * 1e6:.1f} um at worst) from the reference")
    print(f"  {summary[:200]}...")
    print(f"  {'; '.join(lateness)}")
    if load:
        print(f"  too loaded to judge: {'; '.join(load)}")
        return None
    failures = []
    if reasons - REASONS_OK:
        failures.append(f"the loop's reasons were {sorted(reasons)} (docs/protocol.md: a fault)")
    if len(errors) < 0.8 * RATE * SECONDS:
        failures.append(f"only {len(errors)} running cycles")
    if fresh < 0.5 * len(errors):
        failures.append(f"only {fresh} of {len(errors)} cycles had a state of their own")
    if fk_worst > FK_AGREEMENT or fk_angle > FK_AGREEMENT:
        failures.append(f"forward kinematics {fk_worst:.2e} m, {fk_angle:.2e} rad from MuJoCo's platform")
    if rms > TRACKING_RMS or worst > TRACKING_MAX:
        held = len(errors) - fresh
        # Only the tracking is excused: any other failure of the run stands.
        if held > HELD_FRACTION * len(errors) and not failures:
            print(f"  too loaded to judge: tracking {rms:.2e} m RMS with {held} of {len(errors)} cycles without a new state")
            return None
        failures.append(f"tracking {rms:.2e} m RMS, {worst:.2e} m at worst")
    return failures


def main():
    binary, workdir = sys.argv[1], Path(sys.argv[2])
    workdir.mkdir(parents=True, exist_ok=True)
    failures = []
    for k, preset in enumerate(["gough-stewart", "servo-hexapod"]):
        for attempt in range(ATTEMPTS):
            judged = run(binary, workdir, preset, 47300 + 10 * k + 2 * attempt)
            if judged is not None:
                failures += [f"{preset}: {f}" for f in judged]
                break
        else:
            failures.append(f"{preset}: the machine was too loaded to judge a run in {ATTEMPTS} attempts")
    for f in failures:
        print("FAILED", f)
    if failures:
        raise SystemExit(1)
    print("the loop tracks the reference against the MuJoCo plant on 2 presets")


if __name__ == "__main__":
    main()
