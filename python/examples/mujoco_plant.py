"""A simulated robot in MuJoCo that speaks pardyn's UDP protocol (docs/protocol.md): the second
plant, an engine not written here, for `pardyn control` to be tested against.

    pardyn export-mjcf --model preset:gough-stewart --output robot.xml
    python3 python/examples/mujoco_plant.py robot.xml [--listen 127.0.0.1:47001]
        [--controller 127.0.0.1:47000] [--rate 1000] [--substeps 2] [--duration 10] [--log plant.csv]
        [--realtime]
    pardyn control --model preset:gough-stewart --builtin circle --duration 5

The exported model is the robot: its actuated joints `q1..q6` read the actuator coordinates q_i
(their `ref` is the home value), its actuators apply the commanded forces (clamped to the
export's force ratings, as drives are), and MuJoCo integrates the whole tree with its loop
constraints (RK4, `--substeps` steps per period). Every period it takes the newest command of its
controller (force, position with the drives' own PD, safe hold or zero force), steps, and sends
the actuators' q, q-dot and applied forces back; until the first command comes the robot stands
on its brakes (nothing is integrated). `--log` writes, for every state sent, its timestamp and
sequence number and the platform's pose as MuJoCo has it (position of P in {B}, m, and the
rotation matrix row by row), for a test to compare with what the controller made of the state.
`--realtime` runs the plant under SCHED_FIFO (priority 70, below `pardyn control --realtime`'s
80), so that other work on the machine does not make its states late; where the system does not
permit it, it says so and runs at normal priority.

Needs `mujoco` and `numpy` (pip install mujoco); the protocol's encoding is protocol_client.py's.
"""

import argparse
import os
import signal
import socket
import struct
import sys
import time

import mujoco
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from protocol_client import COMMAND, MODES, ROBOT_STATE, address, decode, encode  # noqa: E402

FLAG_TAU_MEASURED = 1
MODE_NAMES = {v: k for k, v in MODES.items()}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("model", help="the MJCF of `pardyn export-mjcf`")
    p.add_argument("--listen", default="127.0.0.1:47001")
    p.add_argument("--controller", default="127.0.0.1:47000")
    p.add_argument("--rate", type=float, default=1000.0, help="states sent per second (Hz)")
    p.add_argument("--substeps", type=int, default=2, help="RK4 steps per period")
    p.add_argument("--duration", type=float, default=10.0, help="s, then the plant ends")
    p.add_argument("--kp", type=float, default=2.0e4, help="position mode's drive gain (N/m or N m/rad)")
    p.add_argument("--kd", type=float, default=300.0, help="position mode's drive damping")
    p.add_argument("--log")
    p.add_argument("--realtime", action="store_true", help="SCHED_FIFO priority 70 where permitted")
    a = p.parse_args()
    if a.realtime:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(70))
        except (OSError, AttributeError) as e:
            print(f"mujoco plant: SCHED_FIFO not permitted ({e}): running at normal priority", file=sys.stderr)

    m = mujoco.MjModel.from_xml_path(a.model)
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    m.opt.timestep = 1.0 / (a.rate * a.substeps)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    joints = [m.joint(f"q{i}") for i in range(1, 7)]
    qpos = [j.qposadr[0] for j in joints]
    qvel = [j.dofadr[0] for j in joints]
    free = m.joint("platform_x").qposadr[0]
    platform = m.body("platform").id

    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(address(a.listen))
    s.setblocking(False)
    controller = address(a.controller)
    print(f"mujoco plant: listening on {a.listen}, sending to {a.controller}", file=sys.stderr, flush=True)
    log = open(a.log, "w") if a.log else None
    if log:
        log.write("t_ns,sequence,x,y,z," + ",".join(f"r{i}{j}" for i in range(3) for j in range(3)) + "\n")
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))

    period_ns = int(round(1e9 / a.rate))
    start = time.monotonic_ns()
    deadline = start
    end = start + int(a.duration * 1e9)
    command, sequence, last_command, counts = None, 0, None, {"states": 0, "commands": 0, "dropped": 0}
    while not stop and deadline < end:
        # The newest command: every datagram that came since the last period.
        while True:
            try:
                datagram, sender = s.recvfrom(2048)
            except BlockingIOError:
                break
            try:
                if sender != controller:
                    raise ValueError("peer")
                kind, _, seq, _, payload = decode(datagram)
                if kind != COMMAND:
                    raise ValueError("type")
                if last_command is not None and not 0 < (seq - last_command) % 2**32 < 2**31:
                    raise ValueError("sequence")
            except ValueError:
                counts["dropped"] += 1
                continue
            last_command = seq
            mode, values = payload[0], struct.unpack_from("<18d", payload, 8)
            command = (MODE_NAMES.get(mode), np.array(values[0:6]), np.array(values[6:12]), np.array(values[12:18]))
            counts["commands"] += 1
        q = np.array([d.qpos[k] for k in qpos])
        q_dot = np.array([d.qvel[k] for k in qvel])
        if command is not None:
            mode, tau, q_ref, q_dot_ref = command
            if mode in ("force", "safe-hold"):
                d.ctrl[:] = tau
            elif mode == "position":
                d.ctrl[:] = tau + a.kp * (q_ref - q) + a.kd * (q_dot_ref - q_dot)
            else:
                d.ctrl[:] = 0.0
            for _ in range(a.substeps):
                mujoco.mj_step(m, d)
            q = np.array([d.qpos[k] for k in qpos])
            q_dot = np.array([d.qvel[k] for k in qvel])
        # The forces the actuators apply (the commanded ones within the ratings).
        tau_applied = np.array(d.actuator_force[:6]) if command is not None else np.zeros(6)
        now = time.monotonic_ns()
        payload = struct.pack("<18d", *q, *q_dot, *tau_applied)
        flags = FLAG_TAU_MEASURED if command is not None else 0
        s.sendto(encode(ROBOT_STATE, flags, sequence, now, payload), controller)
        if log:
            pose = [*d.qpos[free : free + 3], *d.xmat[platform]]
            log.write(",".join(map(repr, [now, sequence, *map(float, pose)])) + "\n")
        sequence = (sequence + 1) % 2**32
        counts["states"] += 1
        deadline += period_ns
        pause = deadline - time.monotonic_ns()
        if pause > 0:
            time.sleep(pause / 1e9)
    if log:
        log.close()
    print(
        f"mujoco plant: {counts['states']} states sent, {counts['commands']} commands heard, "
        f"{counts['dropped']} datagrams dropped, t = {d.time:.3f} s simulated",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
