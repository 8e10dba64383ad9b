"""Sensor health: the message rate of the architecture's sensor topics (`scan`, `depth`,
`image`, `markers`) over a sliding window of simulation time, judged `ok|silent` per sensor.

A topic is judged only while a component that produces it is active, and only once it has been
active for a whole window (a driver just enabled has had no time to publish); a sensor is silent
when any of its judged topics runs below `min_rate_hz`. Windows are in simulation time, so a
paused or slow simulation does not make a sensor look silent.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from probes.observation import SENSOR, CurrentObservations, Observation, seconds_to_ns

OK = "ok"
SILENT = "silent"

DEFAULT_WINDOW_S = 1.0
DEFAULT_MIN_RATE_HZ = 1.0


@dataclass(frozen=True)
class Stream:
    """`topic` as published by `producer`, carrying what `sensor` senses."""

    topic: str
    producer: str
    sensor: str


# After config/architecture/cp3_style.json (a unit test compares them): the kinect's depth also
# reaches `scan` through laserscan_nodelet, the camera's image reaches `markers` through
# marker_recognizer. The first stream of a sensor gives its observation's value.
STREAMS = (
    Stream("scan", "lidar", "lidar"),
    Stream("depth", "kinect", "kinect"),
    Stream("scan", "laserscan_nodelet", "kinect"),
    Stream("image", "camera", "camera"),
    Stream("markers", "marker_recognizer", "camera"),
)
TOPICS = tuple(dict.fromkeys(s.topic for s in STREAMS))
PRODUCERS = tuple(dict.fromkeys(s.producer for s in STREAMS))
SENSORS = tuple(dict.fromkeys(s.sensor for s in STREAMS))


class SensorHealthMonitor:
    def __init__(self, window_s: float = DEFAULT_WINDOW_S, min_rate_hz: float = DEFAULT_MIN_RATE_HZ) -> None:
        if not window_s > 0:
            raise ValueError(f"window_s: must be positive, got {window_s}")
        if not min_rate_hz > 0:
            raise ValueError(f"min_rate_hz: must be positive, got {min_rate_hz}")
        self.window_ns = seconds_to_ns(window_s)
        self.min_rate_hz = min_rate_hz
        self._received: dict[str, deque[int]] = {t: deque() for t in TOPICS}
        self._active_since: dict[str, int] = {}
        self._latest_ns = 0
        self._current = CurrentObservations()

    def on_message(self, topic: str, at_ns: int) -> None:
        """A message on `topic` arrived at simulation time `at_ns`."""
        self._see_time(at_ns)
        self._received[topic].append(at_ns)

    def set_active(self, producer: str, active: bool, at_ns: int) -> None:
        """The producer's lifecycle state changed (to active or away from it) at `at_ns`."""
        self._see_time(at_ns)
        if not active:
            self._active_since.pop(producer, None)
        elif producer not in self._active_since:
            self._active_since[producer] = at_ns

    def check(self, now_ns: int) -> list[Observation]:
        """Judge every sensor with a judged topic at simulation time `now_ns`."""
        self._see_time(now_ns)
        rates = {t: self._rate(t, now_ns) for t in TOPICS}
        news: list[Observation] = []
        for sensor in SENSORS:
            judged = [s.topic for s in STREAMS if s.sensor == sensor and self._judged(s.producer, now_ns)]
            if not judged:
                continue
            silent = tuple(sorted({t for t in judged if rates[t] < self.min_rate_hz}))
            detail = ", ".join(f"{t} {rates[t]:.1f} Hz" for t in dict.fromkeys(judged))
            news += self._current.update(Observation(SENSOR, sensor, SILENT if silent else OK, rates[judged[0]],
                                                     silent, detail, now_ns))
        return news

    def current(self) -> list[Observation]:
        return self._current.current()

    def _judged(self, producer: str, now_ns: int) -> bool:
        since = self._active_since.get(producer)
        return since is not None and now_ns - since >= self.window_ns

    def _rate(self, topic: str, now_ns: int) -> float:
        received = self._received[topic]
        while received and received[0] <= now_ns - self.window_ns:
            received.popleft()
        return len(received) / (self.window_ns / 1e9)

    def _see_time(self, at_ns: int) -> None:
        """Simulation time went back (the simulator restarted): what was counted is void."""
        if at_ns < self._latest_ns:
            for received in self._received.values():
                received.clear()
            self._active_since = dict.fromkeys(self._active_since, at_ns)
        self._latest_ns = at_ns
