"""Process supervision for a run in separate processes: start the node processes, restart the ones that
die, inject kills.

Each process has a restart budget: the simulator's (the vehicle's world) is 0, so its death ends the run
with an error; the estimator and the cloud are restarted (they warm-start from the estimator's
checkpoint and from the latched plan, health and wind). ``kill_at`` SIGKILLs a process once at that sim
time, to show the recovery. In lock-step the vehicle waits for a restarted peer, so a restart costs wall
time, not sim time.
"""
from __future__ import annotations

import signal
import subprocess
import sys
from dataclasses import dataclass, field


@dataclass
class Supervised:
    name: str
    argv: list[str]
    restarts_allowed: int = 0
    kill_at: float | None = None        # SIGKILL it once at this sim time [s]
    killed_at: float | None = None      # sim time it was killed at
    restarts: int = 0
    exits: list[int] = field(default_factory=list)  # exit codes of the instances that died
    env: dict[str, str] | None = None   # its environment, when not the supervisor's
    _popen: subprocess.Popen | None = None

    def spawn(self, env: dict[str, str]) -> None:
        self._popen = subprocess.Popen(self.argv, env=self.env or env)

    @property
    def popen(self) -> subprocess.Popen:
        """Its running (or last) instance."""
        if self._popen is None:
            raise RuntimeError(f"the {self.name} process was never started")
        return self._popen


class Supervisor:
    def __init__(self, env: dict[str, str]):
        self.env = env
        self.processes: dict[str, Supervised] = {}

    def start(self, name: str, argv: list[str], restarts: int = 0, kill_at: float | None = None,
              env: dict[str, str] | None = None) -> None:
        p = Supervised(name, argv, restarts, kill_at, env=env)
        p.spawn(self.env)
        self.processes[name] = p

    def check(self, sim_time: float) -> None:
        """Inject the kills that are due and restart the processes that died (raises once a budget is spent)."""
        for p in self.processes.values():
            if p.kill_at is not None and p.killed_at is None and sim_time >= p.kill_at:
                p.popen.kill()
                p.killed_at = sim_time
            code = p.popen.poll()
            if code is None:
                continue
            p.exits.append(code)
            if p.restarts >= p.restarts_allowed:
                raise RuntimeError(f"the {p.name} process exited with {code}"
                                   + (f", restarted {p.restarts} times already" if p.restarts_allowed else ""))
            print(f"supervisor: the {p.name} process exited with {code} at sim time {sim_time:.2f} s; "
                  "restarting it", file=sys.stderr)
            p.spawn(self.env)
            p.restarts += 1

    def stop(self, timeout: float = 10.0) -> None:
        """SIGINT every process (each stops cleanly and reports), SIGKILL what is still up after ``timeout``."""
        running = [p.popen for p in self.processes.values() if p.popen.poll() is None]
        for c in running:
            c.send_signal(signal.SIGINT)
        for c in running:
            try:
                c.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                c.kill()
                c.wait()

    @property
    def instances(self) -> int:
        """How many processes were started, restarts included."""
        return sum(1 + p.restarts for p in self.processes.values())

    def report(self) -> dict[str, dict]:
        return {name: {"restarts": p.restarts, "killed_at": None if p.killed_at is None else round(p.killed_at, 6)}
                for name, p in self.processes.items()}
