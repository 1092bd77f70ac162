"""The discharge-flow PI controller shared by the closed-loop examples
(flow_controller_rclpy.py over ROS 2, flow_controller_zenoh.py over Zenoh).

It holds a discharge flow set point by commanding the impeller speed: proportional plus
integral action on the flow error, in simulated time (the dt between two plant samples, from
their stamps), its output clamped to the node's command limits (read from the plant card), with
conditional integration as anti-windup: while the output is saturated, the integral only moves
in the direction that brings the output back inside the limits. So a start from rest, where the
error is large for longer than the speed ramp, does not wind the integral up and overshoot.

Gains are in rpm per (m^3/h) and rpm per (m^3/h s). The defaults suit the 2D catalogue pump
(launch_configs/node_pump_2d_control.toml, zeta 6): about 12.5 rpm per m^3/h of flow near
1200 rpm, the flow lagging a speed change by about 0.05 s. With kp = 16 and ki = 320
(ti = kp / ki = 0.05 s) a step of the set point from 75 to 100 m^3/h from the warm start
(1000 rpm at 0.2 s) saturates the command at 1500 rpm for 30 ms, overshoots the flow by 6 %
and settles within 1.5 % after 0.1 s (measured, node 7 mm, 10 ms lockstep); kp = 8, ki = 150
left it 3 % short 0.15 s after the step.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class FlowPI:
    kp: float = 16.0                # rpm per (m^3/h)
    ki: float = 320.0               # rpm per (m^3/h s)
    u_min: float = 0.0              # rpm, the node's command.min_rpm
    u_max: float = 1500.0           # rpm, the node's command.max_rpm
    sign: float = 1.0               # +1: more speed, more flow (a pump); -1 flips the action
    integral: float = 0.0           # rpm
    history: list = field(default_factory=list)

    def clamp(self, u: float) -> float:
        return min(max(u, self.u_min), self.u_max)

    def update(self, setpoint_m3h: float, flow_m3h: float, dt: float) -> float:
        """The speed command (rpm) after a sample of the flow `flow_m3h` taken `dt` simulated
        seconds after the previous one."""
        e = self.sign * (setpoint_m3h - flow_m3h)
        if flow_m3h != flow_m3h:  # NaN: no flow reading yet, hold the integral
            e = 0.0
        u_free = self.kp * e + self.integral
        saturated_high = u_free >= self.u_max and e > 0.0
        saturated_low = u_free <= self.u_min and e < 0.0
        if not (saturated_high or saturated_low):
            self.integral += self.ki * e * max(dt, 0.0)
        u = self.clamp(self.kp * e + self.integral)
        self.history.append((flow_m3h, u))
        return u


def settled_error(samples, setpoint_m3h: float, window: float):
    """(mean flow over the last `window` simulated seconds of `samples` [(t, flow_m3h)], its
    relative error against the set point, the number of samples in the window)."""
    if not samples:
        return float("nan"), float("nan"), 0
    t_end = samples[-1][0]
    w = [q for t, q in samples if t >= t_end - window - 1e-9]
    mean = sum(w) / len(w)
    return mean, (mean - setpoint_m3h) / setpoint_m3h, len(w)
