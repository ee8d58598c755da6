"""Battery SPKF of paper 5.1.3 on the equivalent circuit of eq 7-9, with R0 and Q tracked as slow states.

x = [SoC, i_d, R0, c, rho] with c the ratio of the capacity to the health record's Q and rho the rate at
which R0 rises; input the measured pack current I (positive discharging), output the measured terminal
voltage:

    SoC+ = SoC - I dt / (c Q)                             (eq 7, coulomb counting)
    i_d+ = i_d + (I - i_d) (1 - exp(-dt / (R_d C_d)))     (eq 8, exact for I held over dt)
    R0+  = R0 + rho T (1 - exp(-dt / T)) + w_R0,   c+ = c + w_c   (random walks: the pack ages, paper 4.5)
    rho+ = rho exp(-dt / T) + w_rho                       (a rise that ends at a memoryless time of mean T)
    V    = V_ocv(SoC) - R_d i_d - R0 I                    (eq 9)

R0 and c start from the health record with its uncertainty. At take-off the current steps from zero
to tens of amperes and the instant voltage drop R0 I separates R0 from the SoC; c shows as coulomb
counting that disagrees with the voltage over a larger span of charge. Keeping both as states (rather
than fixed parameters) is what keeps the SoC variance honest when the pack is not what the record says.
Process noise on SoC: the current sensor's noise through eq 7; the walks ``r0_walk`` and
``capacity_walk`` per sqrt(s). Measurement noise: the voltage sensor's plus the current sensor's times
R0 (the input noise seen at the output). A change test on the voltage innovations (battery_change.py)
lets R0 walk faster while it flags a cell going bad.

rho is a first-order Gauss-Markov process of time constant T (the pack's ``r0_rise_time``): the expected
rate of a rise decays as the chance that it still goes on, for an end that comes at a memoryless time. Its
stationary sd is ``r0_rate`` for a healthy pack, so small that R0 only walks, and the change test's
``fault_r0_rate`` while it flags: the filter then learns how fast the resistance rises, and the cloud
flies that rise on (cloud_planner_node.prediction) instead of holding R0 where it is.

The flag comes some readings after the change began, and until then a healthy pack's R0 cannot follow:
the charge takes the fall instead, most where the OCV is steep (0.019 of SoC in 4 s on a ramp to x3.1 near
15 % charge, which put the cloud's landing under the floor for a flight that lands above it). So the
filter keeps its state at the change test's last zero, the CUSUM's estimate of the change point (Page
1954), with the readings since, and at the flag filters them again from there as a changing pack
(:meth:`BatteryFilter._refilter`).

A record that the pack contradicts, a worn pack on a new vehicle's record, is set aside for the flight once
the data weigh at least as much as it and lie ``record_conflict`` sds from it (record_conflict.py): the
filter then goes on from the data alone. A pack contradicts its record from the start, so the data's
capacity must hold to its first estimate: one that moves is a change of the pack, not the record's error
(on a held-out mission an r0 ramp too gentle for the change test moved it 4 sds from the record).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_model.airframe import BatteryParams

from .battery_change import BatteryChange, BatteryChangeConfig
from .record_conflict import conflict, without_prior
from .spkf import Innovation, SigmaPointFilter, scaled_by_nis


CHANGE_POINT_READINGS = 600  # readings kept since the change test's last zero: a minute at 10 Hz
RISING_SIGMAS = 3.0  # R0 is believed to rise while its rate's mean stands this many sds above nil
CAPACITY = 3  # the state c, whose prior is the health record's capacity (mean 1)
CHANGE_SIGMAS = 3.0  # the data's capacity moving this many sds from its first estimate is a change, not a conflict


@dataclass(frozen=True)
class BatteryNoise:
    voltage: float        # [V]
    current: float        # [A]
    r0_walk: float = 2e-5          # [ohm / sqrt(s)]
    capacity_walk: float = 1e-5    # [1 / sqrt(s)], relative
    r0_rate: float = 1e-6          # [ohm / s] the stationary sd of a healthy pack's rise rate


def ocv_inverse(pack: BatteryParams, voltage: float) -> float:
    """SoC whose open-circuit voltage is ``voltage`` (the OCV curve is monotone on [0, 1])."""
    soc = np.linspace(0.0, 1.0, 2001)
    return float(np.interp(voltage, pack.ocv(soc), soc))


class BatteryFilter:
    def __init__(self, pack: BatteryParams, soc: float, soc_std: float, capacity: float, capacity_std: float,
                 r0: float, r0_std: float, noise: BatteryNoise, change: BatteryChangeConfig = BatteryChangeConfig(),
                 record_conflict: float = 0.0):
        self.pack = pack
        self.change = BatteryChange(change)
        self.capacity = capacity  # the record's Q [A s]; the state's c scales it
        self.noise = noise
        self.spkf = SigmaPointFilter(np.array([soc, 0.0, r0, 1.0, 0.0]),
                                     np.diag([soc_std**2, 1.0, r0_std**2, (capacity_std / capacity) ** 2,
                                              noise.r0_rate**2]))
        self.decay_time = pack.rd * pack.cd
        self.rise_time = pack.r0_rise_time
        self._change_point: tuple[np.ndarray, np.ndarray, int] | None = None  # (x, P, rejections) at the last zero
        self._since_change_point: list[tuple[float, float, float]] = []  # (voltage, current, dt) read since then
        self.record_conflict = record_conflict  # [sds]; 0: the record is never set aside
        self._record_variance = (capacity_std / capacity) ** 2  # of c, whose prior mean is 1
        self.record_set_aside: float | None = None  # the conflict's z when the record was set aside
        self._first_data: tuple[float, float] | None = None  # the data's c and its variance, first weighed
        self._record_tested = False  # the test is over: the record set aside, or the pack seen to change

    @property
    def soc(self) -> float:
        return float(self.spkf.x[0])

    @property
    def capacity_estimate(self) -> tuple[float, float]:
        """Q and its standard deviation [A s]."""
        return float(self.capacity * self.spkf.x[3]), float(self.capacity * np.sqrt(self.spkf.P[3, 3]))

    @property
    def r0_estimate(self) -> tuple[float, float]:
        return float(self.spkf.x[2]), float(np.sqrt(self.spkf.P[2, 2]))

    @property
    def r0_rate_estimate(self) -> tuple[float, float]:
        """rho, the rate R0 rises at, and its standard deviation [ohm/s]."""
        return float(self.spkf.x[4]), float(np.sqrt(self.spkf.P[4, 4]))

    def _propagate(self, sigmas: np.ndarray, current: float, dt: float) -> np.ndarray:
        out = sigmas.copy()
        out[:, 0] -= current * dt / (self.capacity * sigmas[:, 3])
        out[:, 1] += (current - sigmas[:, 1]) * -np.expm1(-dt / self.decay_time)
        out[:, 2] += sigmas[:, 4] * self.rise_time * -np.expm1(-dt / self.rise_time)
        out[:, 4] *= np.exp(-dt / self.rise_time)
        return out

    def ocv(self, soc: np.ndarray) -> np.ndarray:
        """V_ocv continued linearly past 0 and 1: sigma points beyond the ends still see a slope, so a
        mean near full charge is not left unobservable where the pack's curve is clipped flat."""
        soc = np.asarray(soc, dtype=float)
        inside = np.clip(soc, 0.0, 1.0)
        return self.pack.ocv(inside) + self.pack.docv_dsoc(inside) * (soc - inside)

    def _voltage(self, sigmas: np.ndarray, current: float) -> np.ndarray:
        return (self.ocv(sigmas[:, 0]) - self.pack.rd * sigmas[:, 1] - sigmas[:, 2] * current)[:, None]

    def _reopen(self, p: np.ndarray, residual: np.ndarray, s: np.ndarray, current: float) -> np.ndarray:
        """After a change of the pack is flagged, the filter reopens R0 alone, by the change that explains the
        voltage residual at this current: a step of the resistance shows in one reading, and inflating the
        charge as well (spkf.scaled_by_nis) once moved the estimate 0.44 off the truth. Otherwise, every state."""
        if not self.change.flagged:
            return scaled_by_nis(p, residual, s)
        out = p.copy()
        out[2, 2] += (float(residual[0]) / max(abs(current), 1.0)) ** 2
        return out

    def step(self, voltage: float, current: float, dt: float) -> Innovation:
        """Predict over ``dt`` with the current held, then correct with the voltage measured at its end; on a
        change flagged, filter again from the change point (:meth:`_refilter`)."""
        innovation = self._filter(voltage, current, dt, self.change.flagged)
        self._check_record()
        was_flagged = self.change.flagged
        rate, rate_sd = self.r0_rate_estimate
        flagged = self.change.update(float(innovation.residual[0] / np.sqrt(innovation.covariance[0, 0])),
                                     rising=rate > RISING_SIGMAS * rate_sd)
        if flagged and not was_flagged:
            return self._refilter(voltage, current, dt) or innovation
        if max(self.change.sum, self.change.rise_sum) == 0.0:
            self._change_point = (self.spkf.x.copy(), self.spkf.P.copy(), self.spkf.rejections_in_a_row)
            self._since_change_point.clear()
        elif self._change_point is not None:
            self._since_change_point.append((voltage, current, dt))
            if len(self._since_change_point) >= CHANGE_POINT_READINGS:
                self._change_point = None
                self._since_change_point.clear()
        return innovation

    def data_against_record(self) -> tuple[np.ndarray, np.ndarray, float] | None:
        """The data's estimate with the record's capacity divided out, and the conflict's z between the two
        (record_conflict.py), once the data weigh at least as much as the record; None before, and once the
        test is over (the record set aside, or the pack seen to change)."""
        if self._record_tested:
            return None
        data = without_prior(self.spkf.x, self.spkf.P, CAPACITY, 1.0, self._record_variance)
        if data is None or data[1][CAPACITY, CAPACITY] > self._record_variance:
            return None
        return *data, conflict(*data, CAPACITY, 1.0, self._record_variance)

    def _check_record(self) -> None:
        """Set the record's capacity aside for this flight once the data contradict it by more than
        ``record_conflict`` sds (:meth:`data_against_record`), unless the data's capacity has moved since they
        first weighed as much as the record by more than CHANGE_SIGMAS sds of what they learnt since: a pack
        contradicts its record from the start, and a capacity that moves is a change of the pack (a fault the
        change test has not flagged), for which the record is not to blame, and the test ends. The state kept at
        the change point loses the record too, so that a refilter from there goes on without it."""
        data = self.data_against_record() if self.record_conflict > 0.0 else None
        if data is None:
            return
        x, p, z = data
        c, v = float(x[CAPACITY]), float(p[CAPACITY, CAPACITY])
        if self._first_data is None:
            self._first_data = (c, v)
        first, first_v = self._first_data
        if abs(c - first) > CHANGE_SIGMAS * np.sqrt(max(first_v - v, 1e-12)):
            self._record_tested = True
            return
        if abs(z) <= self.record_conflict:
            return
        self.spkf.x, self.spkf.P, self.record_set_aside, self._record_tested = x, p, z, True
        if self._change_point is not None:
            x, p, rejections = self._change_point
            earlier = without_prior(x, p, CAPACITY, 1.0, self._record_variance)
            self._change_point = None if earlier is None else (*earlier, rejections)
            if earlier is None:
                self._since_change_point.clear()

    def _refilter(self, voltage: float, current: float, dt: float) -> Innovation | None:
        """The readings since the change test's last zero filtered again, from the state there, as a pack that
        changes (module docstring); the last one's innovation, or None if the change point is too far back to
        have been kept."""
        if self._change_point is None:
            return None
        x, p, rejections = self._change_point
        self.spkf.x, self.spkf.P, self.spkf.rejections_in_a_row = x.copy(), p.copy(), rejections
        innovation = None
        for reading in (*self._since_change_point, (voltage, current, dt)):
            innovation = self._filter(*reading, True)
        self._change_point = None
        self._since_change_point.clear()
        return innovation

    def _filter(self, voltage: float, current: float, dt: float, changing: bool) -> Innovation:
        """One predict and correct; ``changing``: R0 walks at a changing pack's pace, and its rate may be one's."""
        n = self.noise
        if dt > 0.0:
            var_soc = (n.current * dt / self.capacity) ** 2
            var_id = (n.current * dt / self.decay_time) ** 2
            change = self.change.config
            r0_walk, rate = (change.fault_r0_walk, change.fault_r0_rate) if changing else (n.r0_walk, n.r0_rate)
            q = np.diag([var_soc, var_id, r0_walk**2 * dt, n.capacity_walk**2 * dt,
                         rate**2 * -np.expm1(-2.0 * dt / self.rise_time)])
            self.spkf.predict(self._propagate, q, current, dt)
        r = np.array([[n.voltage**2 + (self.spkf.x[2] * n.current) ** 2]])
        return self.spkf.update(np.array([voltage]), self._voltage, r, current, reopen=self._reopen)
