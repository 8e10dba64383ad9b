"""When a driver gives its device up: an active driver whose device has sent nothing for
`timeout_s` of simulated time (2 s by default) goes offline, as a real driver does when its
sensor stops answering.

Silence is counted from the last reading or from the activation, whichever is later, so a
driver just activated gives its device time to start; a driver activated before its simulated
clock started (sim time 0: no /clock yet) counts from the first time it reads. It must also
have lasted `min_wall_s`
of wall time: at a high real-time factor 2 s of simulated time pass in a fraction of a wall
second, and a delivery delay of the middleware (the simulator learning of the activation, a
loaded machine) must not look like a dead device. Until the first reading after an activation
the wall-time allowance is longer (`first_wall_s`): the simulator has to learn of the activation
first, and on a freshly started graph DDS discovery between the two processes can take seconds.
Pure: the node passes both clocks' times.
"""

from __future__ import annotations

from dataclasses import dataclass

DEVICE_TIMEOUT_S = 2.0
MIN_WALL_S = 0.5
FIRST_WALL_S = 5.0


@dataclass
class SilenceWatch:
    timeout_s: float = DEVICE_TIMEOUT_S
    min_wall_s: float = MIN_WALL_S
    first_wall_s: float = FIRST_WALL_S
    _watching: bool = False
    _heard: bool = False  # a reading arrived since the activation
    _since_sim_s: float | None = None  # None: the clock had not started when watching began
    _since_wall_s: float = 0.0

    def __post_init__(self) -> None:
        if not self.timeout_s > 0 or self.min_wall_s < 0:
            raise ValueError(f"a silence watch needs timeout_s > 0 and min_wall_s >= 0, "
                             f"got {self.timeout_s!r} and {self.min_wall_s!r}")

    def start(self, sim_s: float, wall_s: float) -> None:
        """Start watching (the driver was activated)."""
        self._watching, self._heard = True, False
        self._since_sim_s, self._since_wall_s = (sim_s if sim_s > 0 else None), wall_s

    def stop(self) -> None:
        """Stop watching (deactivated, or gone offline)."""
        self._watching = False

    def _from(self, sim_s: float, wall_s: float) -> float | None:
        if self._since_sim_s is None and sim_s > 0:
            self._since_sim_s, self._since_wall_s = sim_s, wall_s  # the clock has just started
        return self._since_sim_s

    def heard(self, sim_s: float, wall_s: float) -> None:
        """A reading arrived."""
        since = self._from(sim_s, wall_s)
        if self._watching and since is not None:
            self._since_sim_s, self._since_wall_s = max(since, sim_s), wall_s
            self._heard = True

    def silent_for(self, sim_s: float, wall_s: float) -> float | None:
        """The simulated seconds of silence when they amount to giving up, else None."""
        since = self._from(sim_s, wall_s)
        if not self._watching or since is None:
            return None
        quiet = sim_s - since
        allowance = self.min_wall_s if self._heard else max(self.min_wall_s, self.first_wall_s)
        if quiet >= self.timeout_s and wall_s - self._since_wall_s >= allowance:
            return quiet
        return None
